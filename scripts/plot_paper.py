#!/usr/bin/python3
"""Pictures of the paper driver (examples/paper): turns the CSV that `paper <fig>` wrote
into PNG files and prints their paths.

usage: plot_paper.py FIG OUT_DIR
  FIG      fig2 | fig3 | fig4 | supp11 | evolution | all | table (markdown tables of the summaries)
  OUT_DIR  the driver's --out (one folder per case: pile2d_narrow, silo2d_rough, ...)

Writes OUT_DIR/fig2.png (contact lines of the piles over their layering), fig2f.png
(orientation of R in the core), fig3.png (silos), fig4_piles.png (base stress DEM vs
RW), fig4_silos.png (mean contact force against depth, DEM vs RW, Janssen fits),
fig4_dip_scaling.png (dip and its error against ensemble size), supp11.png (contact, RW
and force lines), evolution/frame_NNN.png (and evolution.mp4 if ffmpeg is installed).
Cases that were not run are left out. Runs with Debian's python3 (python3-matplotlib).
"""
import csv
import math
import os
import shutil
import subprocess
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection
except ModuleNotFoundError as e:
    sys.exit(f"plot_paper.py: the Python module '{e.name}' is missing from {sys.executable}.\n"
             f"Run it with Debian's /usr/bin/python3 (apt-get install python3-matplotlib).")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dip_ring import ring_dips  # noqa: E402 (the centre-against-ring dip, scripts/dip_ring.py)

DP = 0.01  # d_p in m: the unit of every axis
PILES = [("pile2d_narrow", "2D narrow source, polydisperse"),
         ("pile2d_narrow_b", "2D narrow source (b), 10 x 10 d_p, area fraction 0.4"), ("pile2d_rained", "2D rained"),
         ("pile2d_mono", "2D narrow source, monodisperse"), ("pile3d_narrow", "3D narrow source (r, z)"),
         ("pile3d_rained", "3D rained (r, z)")]
SILOS = [("silo2d_rough", "rough frictional"), ("silo2d_smooth", "smooth frictional"),
         ("silo2d_frictionless", "smooth frictionless"), ("silo3d_rough", "3D rough (x, z)")]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def summary(d):
    return {r["quantity"]: r["value"] for r in read_csv(os.path.join(d, "summary.csv"))}


def lines(path):
    rows = read_csv(path)
    if not rows:
        return []
    ax = list(rows[0].keys())[2:4]
    out = {}
    for r in rows:
        out.setdefault(int(r["line"]), ([], []))
        out[int(r["line"])][0].append(float(r[ax[0]]) / DP)
        out[int(r["line"])][1].append(float(r[ax[1]]) / DP)
    return [out[k] for k in sorted(out)]


def field(path, value):
    """Cell edges (d_p) and a 2D list of value(row) per cell (NaN where empty)."""
    rows = read_csv(path)
    names = list(rows[0].keys())
    xk, yk = names[2], names[3]
    xs = sorted({float(r[xk]) for r in rows})
    ys = sorted({float(r[yk]) for r in rows})
    xi = {x: i for i, x in enumerate(xs)}
    yi = {y: j for j, y in enumerate(ys)}
    g = [[math.nan] * len(xs) for _ in ys]
    for r in rows:
        if int(r["count"]) > 0:
            g[yi[float(r[yk])]][xi[float(r[xk])]] = value(r)
    hx = xs[1] - xs[0] if len(xs) > 1 else DP
    hy = ys[1] - ys[0] if len(ys) > 1 else DP
    ex = [(x - hx / 2) / DP for x in xs] + [(xs[-1] + hx / 2) / DP]
    ey = [(y - hy / 2) / DP for y in ys] + [(ys[-1] + hy / 2) / DP]
    return ex, ey, g


def draw_particles(ax, d):
    parts = read_csv(os.path.join(d, "particles.csv"))
    if "z" in parts[0]:
        return None
    bulk = [p for p in parts if p["role"] == "bulk"]
    fixed = [p for p in parts if p["role"] != "bulk"]
    mappable = None
    for group, colour in ((fixed, "0.6"), (bulk, None)):
        if not group:
            continue
        dia = [2 * float(p["radius"]) / DP for p in group]
        xy = [(float(p["x"]) / DP, float(p["y"]) / DP) for p in group]
        c = EllipseCollection(dia, dia, [0] * len(dia), units="xy", offsets=xy, offset_transform=ax.transData,
                              linewidths=0)
        if colour is None:
            c.set_array([float(p["layering"]) for p in group])
            c.set_cmap("viridis")
            c.set_clim(0, 1)
            mappable = c
        else:
            c.set_facecolor(colour)
        ax.add_collection(c)
    return mappable


def draw_case(ax, d, title, which=("contact",), background="particles"):
    """Lines of one case over its packing (2D: first realization's particles by layering;
    3D: the ensemble layering field)."""
    m = None
    if background == "particles":
        m = draw_particles(ax, d)
    if m is None and background != "none":
        ex, ey, g = field(os.path.join(d, "layering_field.csv"), lambda r: float(r["mean"]))
        m = ax.pcolormesh(ex, ey, g, cmap="viridis", vmin=0, vmax=1, shading="flat")
    style = {"contact": ("black", "contact lines"), "rw": ("tab:red", "RW lines"), "force": ("tab:blue", "force lines")}
    for w in which:
        colour, label = style[w]
        for i, (x, y) in enumerate(lines(os.path.join(d, f"{w}_lines.csv"))):
            ax.plot(x, y, color=colour, lw=0.7, label=label if i == 0 else None)
    s = summary(d)
    ax.set_title(f"{title}: {s['realizations']} x {s['particles_poured']} grains", fontsize=9)
    ax.set_aspect("equal")
    return m


def present(out, cases):
    """The cases poured under out, each followed by its ensembles from other source heights
    (the driver's --source-bottom H writes them to <case>_bottomH)."""
    found = []
    names = sorted(os.listdir(out)) if os.path.isdir(out) else []
    for n, t in cases:
        if os.path.exists(os.path.join(out, n, "summary.csv")):
            found.append((n, t))
        for m in names:
            h = m[len(n) + len("_bottom"):]
            if m.startswith(n + "_bottom") and h.replace(".", "", 1).isdigit() and \
                    os.path.exists(os.path.join(out, m, "summary.csv")):
                found.append((m, f"{t}, source's lower edge at {h} $d_p$"))
    return found


def save(fig, path, printed):
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    printed.append(path)


def fig2(out, printed):
    cases = present(out, PILES)
    if not cases:
        return
    fig, axes = plt.subplots(len(cases), 1, figsize=(10, 2.6 * len(cases)), squeeze=False)
    for ax, (n, t) in zip(axes[:, 0], cases):
        d = os.path.join(out, n)
        m = draw_case(ax, d, t)
        s = summary(d)
        R, H = float(s["R_P_over_dp"]), float(s["H_P_over_dp"])
        ax.set_xlim(0 if n.startswith("pile3d") else -1.1 * R, 1.1 * R)
        ax.set_ylim(-1, 1.5 * H + 3)
        ax.set_ylabel("height / $d_p$")
        # The ensemble's mean free surface, dashed (as the paper draws it).
        hp = os.path.join(d, "height_profile.csv")
        if os.path.exists(hp):
            rows = read_csv(hp)
            r = [float(q["r_over_dp"]) for q in rows]
            h = [float(q["height_over_dp"]) for q in rows]
            ax.plot(r, h, "m--", lw=1.2, label="mean free surface")
            if not n.startswith("pile3d"):
                ax.plot([-v for v in r], h, "m--", lw=1.2)
            ax.legend(fontsize=7, loc="upper right")
        if m is not None:
            fig.colorbar(m, ax=ax, fraction=0.02, pad=0.01, label="layering")
    axes[-1, 0].set_xlabel("x (or r) / $d_p$")
    save(fig, os.path.join(out, "fig2.png"), printed)
    # Fig. 2f: orientation density of R in the core (r < 0.3 R_P, right half).
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for n, t in cases:
        rows = read_csv(os.path.join(out, n, "orientation.csv"))
        ax.plot([float(r["angle_deg"]) for r in rows], [float(r["density"]) for r in rows], label=t)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.set_xlabel("angle of R from the downward vertical (deg, + = outwards)")
    ax.set_ylabel("density (1/deg)")
    ax.set_title("orientation of R in the core, r < 0.3 $R_P$, right half", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, os.path.join(out, "fig2f.png"), printed)


def fig3(out, printed, which=("contact",), name="fig3.png"):
    cases = present(out, SILOS)
    if not cases:
        return
    fig, axes = plt.subplots(1, len(cases), figsize=(2.6 * len(cases) + 1, 9), squeeze=False)
    m = None
    for ax, (n, t) in zip(axes[0], cases):
        m = draw_case(ax, os.path.join(out, n), t, which, background="field") or m
        s = summary(os.path.join(out, n))
        ax.set_ylim(-1, float(s["fill_height_over_dp"]) + 3)
        ax.set_xlabel("x / $d_p$")
        ax.axhline(float(s["fill_height_over_dp"]), color="m", ls="--", lw=1.2, label="mean free surface")
        ax.title.set_fontsize(8)
    axes[0, 0].set_ylabel("height / $d_p$")
    if len(which) > 1:
        axes[0, 0].legend(fontsize=7, loc="lower left")
    if m is not None:
        fig.colorbar(m, ax=axes[0, -1], fraction=0.25, pad=0.08, label="layering (id / max id)")
    save(fig, os.path.join(out, name), printed)


def band(ax, x, m, e, colour, label):
    e = [0.0 if math.isnan(v) else v for v in e]
    ax.plot(x, m, color=colour, label=label)
    ax.fill_between(x, [a - b for a, b in zip(m, e)], [a + b for a, b in zip(m, e)], color=colour, alpha=0.2,
                    linewidth=0)


def ring_dip_text(d):
    """'DEM a ± b, RW c ± e' of the centre-against-ring dip (dip_ring.py's defaults), or None
    for ensembles written before the per-realization profiles were."""
    p = os.path.join(d, "base_stress_realizations.csv")
    if not os.path.exists(p):
        return None
    r = ring_dips(p)
    return ", ".join(f"{m.upper()} {r[m][0]:.3f} ± {r[m][1]:.3f}" for m in ("dem", "rw") if m in r)


def fig4(out, printed):
    cases = present(out, PILES)
    if cases:
        fig, axes = plt.subplots(len(cases), 1, figsize=(7, 2.6 * len(cases)), squeeze=False)
        for ax, (n, t) in zip(axes[:, 0], cases):
            d = os.path.join(out, n)
            s = summary(d)
            rows = read_csv(os.path.join(d, "base_stress.csv"))
            x = [num(r["x_over_dp"]) for r in rows]
            band(ax, x, [num(r["dem_sigma_over_tw"]) for r in rows], [num(r["dem_stderr"]) for r in rows], "k", "DEM")
            band(ax, x, [num(r["rw_sigma_over_tw"]) for r in rows], [num(r["rw_stderr"]) for r in rows], "tab:red",
                 "random walk")
            R = float(s["R_P_over_dp"])
            ax.set_xlim(0 if n.startswith("pile3d") else -1.1 * R, 1.1 * R)
            ax.set_ylabel("σ $d_p^{%s}$ / $T_W$" % ("2" if n.startswith("pile3d") else ""))
            rd = ring_dip_text(d)
            title = f"{t} ({s['realizations']} piles)"
            if "window_dip_dem" in s:
                title += f": window dip DEM {float(s['window_dip_dem']):.3f} ± {float(s['window_dip_dem_stderr']):.3f}"
            else:
                title += f": dip DEM {float(s['dip_dem']):.3f} ± {float(s['dip_dem_stderr']):.3f}"
            if rd:
                title += f"\ncentre |x| ≤ 3 against the 8–18 $d_p$ ring: {rd}"
            ax.set_title(title, fontsize=7)
            ax.legend(fontsize=7)
        axes[-1, 0].set_xlabel("x (or r) / $d_p$")
        save(fig, os.path.join(out, "fig4_piles.png"), printed)
        fig, ax = plt.subplots(figsize=(6, 4))
        for n, t in [c for c in cases if c[0] in ("pile2d_narrow", "pile2d_rained")]:
            rows = read_csv(os.path.join(out, n, "dip_scaling.csv"))
            if len(rows) < 2:
                continue
            ns = [int(r["n"]) for r in rows]
            line, = ax.loglog(ns, [num(r["dip_dem_stderr"]) for r in rows], "o-", label=f"{t}: max dip, DEM")
            ax.loglog(ns, [num(r["dip_rw_stderr"]) for r in rows], "s--", color=line.get_color(),
                      label=f"{t}: max dip, RW")
            if "wdip_dem_stderr" in rows[0]:
                ax.loglog(ns, [num(r["wdip_dem_stderr"]) for r in rows], "^:", color=line.get_color(),
                          label=f"{t}: window dip, DEM")
        if ax.lines:
            n0 = ax.lines[0].get_xdata()
            y0 = ax.lines[0].get_ydata()
            ax.loglog(n0, [y0[0] * math.sqrt(n0[0] / n) for n in n0], color="0.6", lw=3, alpha=0.4,
                      label="$1/\\sqrt{n}$")
        ax.set_xlabel("realizations n")
        ax.set_ylabel("jackknife standard error of the dip")
        ax.legend(fontsize=6)
        save(fig, os.path.join(out, "fig4_dip_scaling.png"), printed)
    silos = present(out, SILOS)
    if silos:
        fig, axes = plt.subplots(1, len(silos), figsize=(3.3 * len(silos), 4), squeeze=False)
        for ax, (n, t) in zip(axes[0], silos):
            d = os.path.join(out, n)
            s = summary(d)
            rows = [r for r in read_csv(os.path.join(d, "depth_profiles.csv")) if not math.isnan(num(r["fn_dem"]))]
            z = [num(r["depth_over_dp"]) for r in rows]
            band(ax, z, [num(r["fn_dem"]) for r in rows], [num(r["fn_dem_stderr"]) for r in rows], "k", "DEM $F_n$")
            band(ax, z, [num(r["fn_rw"]) for r in rows], [num(r["fn_rw_stderr"]) for r in rows], "tab:red",
                 "RW $F^{RW}$")
            for key, colour in (("dem", "k"), ("rw", "tab:red")):
                lam, sinf = num(s[f"janssen_{key}_lambda_over_dp"]), num(s[f"janssen_{key}_sigma_inf"])
                zmax = num(s[f"janssen_{key}_max_depth_over_dp"])
                if math.isfinite(lam) and math.isfinite(sinf):
                    zz = [zmax * k / 100 for k in range(101)]
                    ax.plot(zz, [sinf * (1 - math.exp(-q / lam)) for q in zz], color=colour, ls=":", lw=1,
                            label=f"Janssen {key.upper()}: λ = {lam:.0f} $d_p$")
            ax.set_xlabel("depth below the free surface / $d_p$")
            ax.set_title(f"{t} ({s['realizations']} silos, fill {float(s['fill_height_over_dp']):.0f} $d_p$)",
                         fontsize=8)
            ax.legend(fontsize=6)
        axes[0, 0].set_ylabel("mean normal contact force / $T_W$")
        save(fig, os.path.join(out, "fig4_silos.png"), printed)


def supp11(out, printed):
    n, t = "pile2d_narrow", "2D narrow source"
    if os.path.exists(os.path.join(out, n, "summary.csv")):
        fig, ax = plt.subplots(figsize=(10, 3.5))
        d = os.path.join(out, n)
        draw_case(ax, d, t, ("contact", "rw", "force"), background="none")
        s = summary(d)
        R, H = float(s["R_P_over_dp"]), float(s["H_P_over_dp"])
        ax.set_xlim(-1.1 * R, 1.1 * R)
        ax.set_ylim(-1, 1.5 * H + 3)
        ax.legend(fontsize=7)
        save(fig, os.path.join(out, "supp11_pile.png"), printed)
    fig3(out, printed, ("contact", "rw", "force"), "supp11_silos.png")


def evolution(out, printed):
    d = os.path.join(out, "evolution")
    if not os.path.exists(os.path.join(d, "frames.csv")):
        return
    frames = read_csv(os.path.join(d, "frames.csv"))
    lim = None
    for f in frames:
        k = int(f["frame"])
        p = os.path.join(d, f"frame_{k:03d}_")
        fig, axes = plt.subplots(2, 1, figsize=(9, 6))
        ex, ey, g_layer = field(p + "layering_field.csv", lambda r: float(r["mean"]))
        m0 = axes[0].pcolormesh(ex, ey, g_layer, cmap="viridis", vmin=0, vmax=1, shading="flat")
        for x, y in lines(p + "contact_lines.csv"):
            axes[0].plot(x, y, color="k", lw=0.6)
        fig.colorbar(m0, ax=axes[0], fraction=0.02, label="layering")

        def colour(r):
            s = math.hypot(float(r["mean_x"]), float(r["mean_y"])) / DP
            return math.log10(min(max(s, 0.01), 100)) if s >= 0.01 else math.nan

        ex, ey, g = field(p + "displacement_field.csv", colour)
        m1 = axes[1].pcolormesh(ex, ey, g, cmap="inferno", vmin=-2, vmax=2, shading="flat")
        for x, y in lines(p + "displacement_lines.csv"):
            axes[1].plot(x, y, color="c", lw=0.7)
        fig.colorbar(m1, ax=axes[1], fraction=0.02, label="log10 |S| / $d_p$")
        # A settled pile moves less than the drawing threshold everywhere: say so rather than
        # leave the panel looking empty.
        layered = sum(1 for row in g_layer for v in row if math.isfinite(v))
        moving = sum(1 for row in g for v in row if math.isfinite(v))
        if layered and moving < 0.05 * layered:
            axes[1].text(0.5, 0.5, f"at rest: |S| < 0.01 $d_p$ over Δt in all but {moving} of the pile's "
                         f"{layered} cells", transform=axes[1].transAxes, ha="center", va="center", fontsize=9)
        if lim is None:
            lim = (ex[0], ex[-1], ey[0], ey[-1])
        for ax in axes:
            ax.set_xlim(lim[0], lim[1])
            ax.set_ylim(lim[2], lim[3])
            ax.set_aspect("equal")
            ax.set_ylabel("height / $d_p$")
        axes[1].set_xlabel("x / $d_p$")
        axes[0].set_title(f"t = {float(f['time']):.2f} s: contact lines over layering ({f['realizations']} pile{'s' if int(f['realizations']) != 1 else ''})",
                          fontsize=9)
        axes[1].set_title("displacement S over the next Δt: streamlines (cyan, seeded every 4 $d_p$) over log10 |S|", fontsize=9)
        save(fig, os.path.join(d, f"frame_{k:03d}.png"), printed)
    if shutil.which("ffmpeg"):
        mp4 = os.path.join(d, "evolution.mp4")
        subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", "4", "-i",
                        os.path.join(d, "frame_%03d.png"), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                        "-pix_fmt", "yuv420p", mp4], check=True)
        printed.append(mp4)
    else:
        print("ffmpeg not found (apt-get install ffmpeg): PNG frames only", file=sys.stderr)


PAPER_PILES = {  # Supp. Table 1: H_P, R_P (d_p), phi_r (deg)
    "pile2d_narrow": (42, 144.5, 16.20), "pile2d_narrow_b": (45, 143, 17.47), "pile2d_rained": (42, 125, 18.57), "pile3d_narrow": (34, 94, 19.89),
    "pile3d_rained": (28, 90, 17.28)}


def fmt(v, nd=3):
    x = num(v)
    return "—" if not math.isfinite(x) else f"{x:.{nd}f}"


def mean_angle(d):
    """Mean angle of R from the downward vertical in the core (positive = outwards)."""
    rows = read_csv(os.path.join(d, "orientation.csv"))
    a = [float(r["angle_deg"]) for r in rows]
    w = [float(r["density"]) for r in rows]
    return sum(x * y for x, y in zip(a, w)) / sum(w) if sum(w) > 0 else math.nan


def table(out, printed):
    """Markdown tables of every case's summary (for docs/results.md)."""
    rows = present(out, PILES)
    if rows:
        print("| case | grains | ensemble | H_P (paper) | R_P (paper) | φ_r deg (paper) | dip DEM ± se | dip RW ± se |"
              " window dip DEM ± se | window dip RW ± se | centre vs 8–18 d_p ring, DEM, RW | RW–DEM distance | stranded | mean angle of R in core (deg) |"
              " CPU s / pile | wall s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for n, t in rows:
            s = summary(os.path.join(out, n))
            p = PAPER_PILES.get(n, (None, None, None))
            ref = lambda v, q: f"{fmt(v, 1)} ({q})" if q is not None else fmt(v, 1)
            print(f"| {t} | {s['particles_poured']} | {s['realizations']} | {ref(s['H_P_over_dp'], p[0])} | "
                  f"{ref(s['R_P_over_dp'], p[1])} | {ref(s['angle_of_repose_deg'], p[2])} | "
                  f"{fmt(s['dip_dem'])} ± {fmt(s['dip_dem_stderr'])} | {fmt(s['dip_rw'])} ± {fmt(s['dip_rw_stderr'])} | "
                  f"{fmt(s.get('window_dip_dem', 'nan'))} ± {fmt(s.get('window_dip_dem_stderr', 'nan'))} | "
                  f"{fmt(s.get('window_dip_rw', 'nan'))} ± {fmt(s.get('window_dip_rw_stderr', 'nan'))} | "
                  f"{ring_dip_text(os.path.join(out, n)) or '—'} | "
                  f"{fmt(s['rw_dem_profile_distance'])} | {fmt(s['stranded_weight_fraction'])} | "
                  f"{mean_angle(os.path.join(out, n)):.1f} | "
                  f"{fmt(s['cpu_seconds_per_realization'], 0)} | {fmt(s['wall_seconds_ensemble'], 0)} |")
    rows = present(out, SILOS)
    if rows:
        print()
        print("| silo | W_s | grains | ensemble | fill (d_p) | λ DEM (d_p) | σ∞ DEM | λ RW (d_p) | σ∞ RW | λ/fill DEM, RW |"
              " saturation DEM, RW | RW–DEM distance | CPU s / silo | wall s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for n, t in rows:
            s = summary(os.path.join(out, n))
            print(f"| {t} | {fmt(s['width_over_dp'], 0)} | {s['particles_poured']} | {s['realizations']} | "
                  f"{fmt(s['fill_height_over_dp'], 1)} | {fmt(s['janssen_dem_lambda_over_dp'], 1)} ± "
                  f"{fmt(s['janssen_dem_lambda_err_over_dp'], 1)} | {fmt(s['janssen_dem_sigma_inf'])} | "
                  f"{fmt(s['janssen_rw_lambda_over_dp'], 1)} ± {fmt(s['janssen_rw_lambda_err_over_dp'], 1)} | "
                  f"{fmt(s['janssen_rw_sigma_inf'])} | {fmt(s['janssen_dem_lambda_over_fill'], 2)}, "
                  f"{fmt(s['janssen_rw_lambda_over_fill'], 2)} | {s['janssen_dem_saturation']}, "
                  f"{s['janssen_rw_saturation']} | {fmt(s['rw_dem_profile_distance'])} | "
                  f"{fmt(s['cpu_seconds_per_realization'], 0)} | {fmt(s['wall_seconds_ensemble'], 0)} |")


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("fig2", "fig3", "fig4", "supp11", "evolution", "all", "table"):
        sys.exit(__doc__)
    fig, out = sys.argv[1], sys.argv[2]
    printed = []
    for name, f in (("fig2", fig2), ("fig3", fig3), ("fig4", fig4), ("supp11", supp11), ("evolution", evolution)):
        if fig in (name, "all"):
            f(out, printed)
    if fig == "table":
        table(out, printed)
        return
    if not printed:
        sys.exit(f"plot_paper.py: no results for {fig} under {out} (run the driver first)")
    for p in printed:
        print(p)


if __name__ == "__main__":
    main()
