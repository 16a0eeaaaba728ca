#!/usr/bin/python3
"""Charts of the speed-against-accuracy studies (benchmarks/study_*.cpp, docs/speed-accuracy.md).

usage: plot_studies.py [DIR]   (default docs/speed-accuracy)
Reads DIR/{timestep,stability,stiffness,sleep,neighbor}.csv (those present) and writes one
PNG per study beside them. Runs with Debian's python3 (python3-matplotlib).
"""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
except ModuleNotFoundError as e:
    sys.exit(f"plot_studies.py: the Python module '{e.name}' is missing from {sys.executable}.\n"
             f"Run it with Debian's /usr/bin/python3 (apt-get install python3-matplotlib).")


def rows(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))


def num(r, k):
    try:
        return float(r[k])
    except (KeyError, ValueError):
        return math.nan


def comment(path):
    with open(path) as f:
        first = f.readline()
    return first[1:].strip() if first.startswith("#") else ""


def save(fig, out):
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    print(out)


def plot_timestep(d):
    path = os.path.join(d, "timestep.csv")
    rs = rows(path)
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    for integ, mk in (("velocity-verlet", "o-"), ("symplectic-euler", "s--")):
        sel = [r for r in rs if r["integrator"] == integ]
        n = [num(r, "N") for r in sel]
        ax[0, 0].loglog(n, [abs(num(r, "restitution_rel_error")) for r in sel], mk, label=f"{integ}: restitution")
        ax[0, 0].loglog(n, [abs(num(r, "contact_time_rel_error")) for r in sel], mk, alpha=0.5,
                        label=f"{integ}: contact time")
        ax[0, 1].loglog(n, [num(r, "drop_balance_error") for r in sel], mk, label=integ)
        wall = [num(r, "pile_wall_s_mean") for r in sel]
        ax[1, 0].semilogx(wall, [num(r, "profile_rel_l2_to_ref") for r in sel], mk, label=integ)
        for w, r in zip(wall, sel):
            ax[1, 0].annotate(f"N={int(num(r, 'N'))}", (w, num(r, "profile_rel_l2_to_ref")), fontsize=6)
        ax[1, 1].errorbar(n, [num(r, "phi_r_mean_deg") for r in sel], yerr=[num(r, "phi_r_sd_deg") for r in sel],
                          fmt=mk, capsize=3, label=integ)
    if rs:
        ax[1, 0].axhline(num(rs[0], "profile_noise_floor"), color="gray", ls=":", label="noise floor (ensemble vs ensemble)")
    ax[0, 0].set(xlabel="N (dt = t_c / N)", ylabel="|relative error|", title="head-on collision vs closed form")
    ax[0, 1].set(xlabel="N (dt = t_c / N)", ylabel="|E_mech + dissipated - E_0| / dissipated",
                 title="energy-ledger balance, settling drop")
    ax[1, 0].set(xlabel="wall time per pile (s)", ylabel="base-stress rel. L2 to finest-dt ensemble",
                 title="pile observable against cost")
    ax[1, 1].set(xscale="log", xlabel="N (dt = t_c / N)", ylabel="angle of repose (deg)", title="phi_r (mean +- sd)")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle("Study 1: time step x integrator - " + comment(path)[:150], fontsize=8)
    save(fig, os.path.join(d, "timestep.png"))


def plot_stability(d):
    path = os.path.join(d, "stability.csv")
    rs = rows(path)
    scenes = ["collision", "column", "pour"]
    combos = []
    for r in rs:
        k = (r["law"].split("/")[0], r["set"])
        if k not in combos:
            combos.append(k)
    integs = ["velocity-verlet", "symplectic-euler"]
    fig, ax = plt.subplots(1, len(scenes), figsize=(13, 4.2), sharey=True)
    w = 0.38
    for si, sc in enumerate(scenes):
        a = ax[si]
        for ii, integ in enumerate(integs):
            for ci, (law, st) in enumerate(combos):
                m = [r for r in rs if r["scene"] == sc and r["integrator"] == integ and r["law"].startswith(law)
                     and r["set"] == st]
                if not m:
                    continue
                r = m[0]
                x = ci + (ii - 0.5) * w
                kind = r["failure"]
                color = {"guard": "tab:green", "silent": "tab:red", "none": "tab:gray"}[kind]
                a.bar(x, num(r, "stable_max_tc"), w, color=color, hatch="//" if ii else None, edgecolor="k", lw=0.5)
                a.text(x, num(r, "stable_max_tc"), f"{num(r, 'stable_max_tc'):.2f}", ha="center", va="bottom",
                       fontsize=6)
                a.plot([ci - w, ci + w], [num(r, "guard_limit_tc")] * 2, "k-", lw=2)
                if not math.isnan(num(r, "one_contact_limit_tc")):
                    a.plot([ci - w, ci + w], [num(r, "one_contact_limit_tc")] * 2, "k:", lw=1.5)
        a.set_xticks(range(len(combos)))
        a.set_xticklabels([f"{l}\n{s}" for l, s in combos], fontsize=8)
        a.set_title(sc)
        a.grid(axis="y", alpha=0.3)
    ax[0].set_ylabel("largest stable dt / t_c")
    from matplotlib.patches import Patch
    from matplotlib.lines import Line2D
    ax[-1].legend(handles=[Patch(color="tab:green", label="beyond: run-time guard stops it"),
                           Patch(color="tab:red", label="beyond: silent (no error)"),
                           Patch(facecolor="white", edgecolor="k", label="velocity Verlet"),
                           Patch(facecolor="white", edgecolor="k", hatch="//", label="symplectic Euler"),
                           Line2D([], [], color="k", lw=2, label="construction check refuses above (default)"),
                           Line2D([], [], color="k", ls=":", lw=1.5, label="one-contact limit 2/omega")],
                  fontsize=7, loc="upper right")
    fig.suptitle("Study 2: stability map - " + comment(path)[:150], fontsize=8)
    save(fig, os.path.join(d, "stability.png"))


def plot_stiffness(d):
    path = os.path.join(d, "stiffness.csv")
    rs = rows(path)
    names = [r["set"] for r in rs]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    x = range(len(rs))
    ax[0].bar(x, [num(r, "wall_s_mean") for r in rs], color="tab:blue")
    for i, r in enumerate(rs):
        label = "failed" if num(r, "piles_ok") == 0 else ("not at rest" if num(r, "piles_settled") == 0 else "")
        ax[0].text(i, num(r, "wall_s_mean") if label != "failed" else 0, label, ha="center", va="bottom", fontsize=7,
                   color="red")
    ax[0].set_xticks(list(x))
    ax[0].set_xticklabels(names, fontsize=8)
    ax[0].set_ylabel("wall time per pile (s)")
    ax[0].set_title("cost of one pile (dt = t_c/50 of each set)", fontsize=9)
    w = 0.38
    ax[1].bar([i - w / 2 for i in x], [num(r, "field_rel_l2") for r in rs], w, label="contact-line field")
    ax[1].bar([i + w / 2 for i in x], [num(r, "profile_rel_l2") for r in rs], w, label="base-stress profile")
    if rs:
        ax[1].axhline(num(rs[0], "field_noise_floor"), color="tab:blue", ls=":", label="noise floor (field)")
        ax[1].axhline(num(rs[0], "profile_noise_floor"), color="tab:orange", ls=":", label="noise floor (profile)")
    ax[1].set_xticks(list(x))
    ax[1].set_xticklabels(names, fontsize=8)
    ax[1].set_ylabel("rel. L2 to the hooke 1e6 ensemble")
    ax[1].set_title("how far the observables move", fontsize=9)
    ax[1].legend(fontsize=7)
    for a in ax:
        a.grid(axis="y", alpha=0.3)
    fig.suptitle("Study 3: stiffness - " + comment(path)[:150], fontsize=8)
    save(fig, os.path.join(d, "stiffness.png"))


def plot_sleep(d):
    path = os.path.join(d, "sleep.csv")
    rs = rows(path)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for r in rs:
        x = num(r, "profile_rel_l2_mean")
        ax[0].plot(x, num(r, "speedup"), "o", color="tab:blue")
        ax[0].plot(x, num(r, "rest_speedup"), "^", color="tab:green")
        ax[0].annotate(r["variant"], (x, num(r, "speedup")), fontsize=6)
        ax[1].plot(num(r, "dphi_r_abs_mean_deg"), num(r, "speedup"), "o", color="tab:blue")
        ax[1].plot(num(r, "dphi_r_abs_mean_deg"), num(r, "rest_speedup"), "^", color="tab:green")
        ax[1].annotate(f"{r['variant'].split(' (')[0]} ({100 * num(r, 'asleep_fraction'):.0f} % asleep)",
                       (num(r, "dphi_r_abs_mean_deg"), num(r, "rest_speedup")), fontsize=6)
    ax[0].plot([], [], "o", color="tab:blue", label="pour and settle")
    ax[0].plot([], [], "^", color="tab:green", label="0.2 s more at rest")
    ax[0].set(xlabel="base-stress rel. L2 to the same pile without sleep", ylabel="speed-up (wall, off / variant)")
    ax[1].set(xlabel="|change of phi_r| (deg) against the same pile without sleep", ylabel="speed-up")
    ax[0].legend(fontsize=7)
    for a in ax:
        a.axhline(1, color="gray", ls=":")
        a.grid(alpha=0.3)
    fig.suptitle("Study 4: skipping settled work - " + comment(path)[:150], fontsize=8)
    save(fig, os.path.join(d, "sleep.png"))


def plot_neighbor(d):
    path = os.path.join(d, "neighbor.csv")
    rs = rows(path)
    fig, ax = plt.subplots(1, 4, figsize=(15, 3.8))
    for dim, mk in (("2", "o"), ("3", "s")):
        for meth, ls in (("cell-list", "-"), ("kd-tree", "--")):
            sel = [r for r in rs if r["part"] == "scaling" and r["dim"] == dim and r["method"] == meth]
            ax[0].semilogx([num(r, "particles") for r in sel], [num(r, "ns_per_particle_step") for r in sel],
                           mk + ls, label=f"{dim}D {meth}")
            sel = [r for r in rs if r["part"] == "skin" and r["dim"] == dim and r["method"] == meth]
            ax[1].semilogx([num(r, "skin_dp") for r in sel], [num(r, "ns_per_particle_step") for r in sel], mk + ls,
                           label=f"{dim}D {meth}")
        sel = [r for r in rs if r["part"] == "sort" and r["dim"] == dim]
        ax[2].plot(range(len(sel)), [num(r, "ns_per_particle_step") for r in sel], mk + "-", label=f"{dim}D")
        ax[2].set_xticks(range(len(sel)))
        ax[2].set_xticklabels([r["sort_every"] for r in sel])
    ax[0].set(xlabel="particles", ylabel="ns per particle-step", title="O(N): flat is linear", ylim=(0, None))
    ax[1].set(xlabel="skin (d_p)", ylabel="ns per particle-step", title="skin (rebuilds vs pairs)", ylim=(0, None))
    ax[2].set(xlabel="sort every ... rebuilds (0 = never)", ylabel="ns per particle-step",
              title="spatial sort (shuffled insertion)", ylim=(0, None))
    labels, vals = [], []
    for dim in ("2", "3"):
        for part, thr, lab in (("threads", "1", "1 run, 1 thread"), ("threads", "2", "1 run, 2 threads"),
                               ("ensemble-serial", "1", "2 runs, one after other"),
                               ("ensemble-parallel", "1", "2 runs, side by side")):
            m = [r for r in rs if r["part"] == part and r["dim"] == dim and r["threads"] == thr]
            if m:
                labels.append(f"{dim}D: {lab}")
                vals.append(num(m[0], "particle_steps_per_s"))
    ax[3].barh(range(len(vals)), vals, color="tab:purple")
    ax[3].set_yticks(range(len(vals)))
    ax[3].set_yticklabels(labels, fontsize=7)
    ax[3].set(xlabel="particle-steps per second (all runs)", title="threads vs ensemble")
    for a in ax[:3]:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle("Studies 5-6: neighbour search and threads - " + comment(path)[:150], fontsize=8)
    save(fig, os.path.join(d, "neighbor.png"))


# ---- issue 19: paired studies (benchmarks/study_paired.cpp, scripts/paired_stats.py)
PAIRED_OBS = [("phi_r_deg", "phi_r (deg)"), ("H_P_dp", "H_P (d_p)"), ("core_packing", "core packing fraction"),
              ("coordination", "coordination"), ("fabric_anisotropy", "fabric anisotropy"),
              ("r_tilt_deg", "outward tilt of R (deg)"), ("rw_stranded_fraction", "RW stranded weight"),
              ("profile_dem", "base stress, DEM"), ("profile_rw", "base stress, exact RW")]


def paired_verdict(sel, setting):
    """One line: for `setting`, how many observables are within / beyond tolerance, undecided."""
    rs = [r for r in sel if r["setting"] == setting]
    if not rs:
        return f"{setting}: no pairs"
    n = rs[0]["n"]
    short = lambda o: o.replace("_deg", "").replace("_dp", "").replace("rw_stranded_fraction", "RW stranded")
    within = [short(r["observable"]) for r in rs if "within" in r["verdict"]]
    beyond = [short(r["observable"]) for r in rs if "beyond" in r["verdict"]]
    und = [r for r in rs if "undecided" in r["verdict"]]
    res = [short(r["observable"]) for r in rs if "resolved" in r["verdict"]]
    out = f"{setting} (n = {n} pairs): within tolerance {len(within)}/{len(rs)}"
    if within:
        out += " (" + ", ".join(within) + ")"
    if beyond:
        out += "; BEYOND: " + ", ".join(beyond)
    out += f"; undecided {len(und)}"
    if res:
        out += "; resolved at >= 3 SE: " + ", ".join(res)
    return out


def plot_paired_panel(ax, sel, obs, label, default, xscale="log", off_scale=()):
    """off_scale: settings drawn at the panel's edge with their value written beside them
    when they lie far outside the others' range (the Hertz piles that spread flat)."""
    rs = [r for r in sel if r["observable"] == obs and num(r, "n") > 0]
    tol = num(rs[0], "tolerance") if rs else math.nan
    if math.isfinite(tol):
        ax.axhspan(-tol, tol, color="0.9", zorder=0, label=f"tolerance +-{tol:g}")
    ax.axhline(0, color="0.5", lw=0.8)
    inside = [r for r in rs if r["setting"] not in off_scale and math.isfinite(num(r, "delta"))]
    span = max([abs(num(r, "delta")) + 2 * (num(r, "se") if math.isfinite(num(r, "se")) else 0) for r in inside] +
               ([tol] if math.isfinite(tol) else []) + [1e-12]) * 1.3
    clipped = False
    for r in rs:
        x, y, se = num(r, "cpu_s"), num(r, "delta"), num(r, "se")
        if not math.isfinite(y):
            continue
        st = r["setting"]
        if st in off_scale:
            clipped = True  # the panel keeps the others' range; this point's band may run off it
            if abs(y) > span:
                yc = math.copysign(0.93 * span, y)
                ax.plot([x], [yc], "v" if y < 0 else "^", color="C4", ms=7)
                ax.annotate(f"{PAIRED_LABELS.get(st, st)}: {y:+.3g} +- {2 * se:.2g}", (x, yc), fontsize=6,
                            xytext=(-4, -9 if y < 0 else 4), textcoords="offset points", ha="right", color="C4")
                clipped = True
                continue
        mk = "*" if st == default else ("s" if st.startswith("gear") else ("D" if st.startswith("euler") else "o"))
        col = "C3" if st == default else ("C2" if st.startswith("gear") else ("C1" if st.startswith("euler") else "C0"))
        if st.startswith("hertz"):
            mk, col = "^", "C4"
        ax.errorbar([x], [y], yerr=[2 * se if math.isfinite(se) else 0], fmt=mk, color=col, ms=10 if st == default else 5,
                    capsize=2)
        ax.annotate(PAIRED_LABELS.get(st, st.replace("vv_", "").replace("_N", " N")), (x, y), fontsize=6, xytext=(3, 3),
                    textcoords="offset points")
        if obs.startswith("profile") and math.isfinite(num(r, "se_unpaired")):
            ax.plot([x], [num(r, "se_unpaired")], "_", color="0.3", ms=12)  # the noise-only expectation
    if clipped:
        ax.set_ylim(-span, span)
    ax.set_xscale(xscale)
    if xscale == "log":
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("CPU s per pile", fontsize=7)
    if obs.startswith("profile"):
        ax.set_title(label + ": distance +- 2 SE (bar: noise floor)", fontsize=8)
    else:
        ax.set_title(label + " (paired diff. +- 2 SE)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)


def plot_paired(d):
    pdir = os.path.join(d, "paired")
    path = os.path.join(pdir, "paired_600.csv")
    if not os.path.exists(path):
        return
    rs = rows(path)
    contact = rows(os.path.join(pdir, "contact.csv")) if os.path.exists(os.path.join(pdir, "contact.csv")) else []
    for study, ref, default, title in (
            ("timestep", "vv_N200", "vv_N50", "time step and integrator, paired against velocity Verlet at t_c/200"),
            ("stiffness", "vv_N50", None, "stiffness, friction, Hertz, paired against the default (k_n = 1e5, mu = 0.5)")):
        studies = (study, "hertz") if study == "stiffness" else (study,)
        sel = [r for r in rs if r.get("study", study) in studies and r["reference"] == ref]
        if not sel:
            continue
        fig, axes = plt.subplots(2, 5, figsize=(17, 7.5))
        axes = axes.ravel()
        if study == "timestep" and contact:
            a = axes[0]
            for integ, mk in (("velocity-verlet", "o-"), ("symplectic-euler", "s--"), ("gear-pc5", "^-")):
                c = [r for r in contact if r["integrator"] == integ and math.isfinite(num(r, "restitution_rel_error"))]
                n = [num(r, "N") for r in c]
                a.loglog(n, [abs(num(r, "restitution_rel_error")) for r in c], mk, label=f"{integ}: |e error|")
                a.loglog(n, [num(r, "drop_ledger_balance") for r in c], mk, alpha=0.4, label=f"{integ}: ledger")
            a.axvline(50, color="C3", lw=0.8)
            a.set_xlabel("N = t_c / dt", fontsize=7)
            a.set_title("contact level (deterministic)", fontsize=8)
            a.legend(fontsize=5)
            a.grid(alpha=0.3)
            a.tick_params(labelsize=7)
            obs = PAIRED_OBS
        else:
            axes[0].axis("off")
            obs = PAIRED_OBS
            ref_cpu = [num(r, "cpu_s_ref") for r in sel if r["observable"] == "phi_r_deg"]
            for a in axes[1:]:
                if ref_cpu:
                    a.plot([ref_cpu[0]], [0], "*", color="C3", ms=11, zorder=5)
        for a, (o, label) in zip(axes[1:], obs):
            plot_paired_panel(a, sel, o, label, default, off_scale=("hertz1e6_guard80",))
        settings = []
        for r in sel:
            if r["setting"] not in settings:
                settings.append(r["setting"])
        failed = [f"{r['setting']} failed {r['failed']}x: {r['first_error'][:90]}" for r in sel
                  if r["observable"] == "phi_r_deg" and num(r, "failed") > 0]
        if study == "timestep":
            n50 = next((int(num(r, "n")) for r in sel if r["setting"] == "vv_N50" and r["observable"] == "phi_r_deg"), 0)
            lines = ["VERDICT: nothing resolved (|delta| < 3 SE everywhere); "
                     f"at t_c/50 ({n50} pairs) phi_r, H_P, R_P, coordination, DEM profile bounded within tolerance; "
                     "t_c/50 kept for the contact level (0.39 % e, 1.8 % ledger); Gear ~2x CPU, unseen, unstable",
                     paired_verdict(sel, "vv_N50"), paired_verdict(sel, "vv_N20"), paired_verdict(sel, "gear_N50")]
        else:
            lines = ["VERDICT: k_n 1e4 and mu: beyond tolerance (rejected); 1e6 vs 1e5: only coordination resolved "
                     "(undecided); Hertz vs linear rejected: paper's damping (e 0.98) makes no heap, at the linear e (0.6 "
                     "at 3 m/s) flatter piles"] + \
                    [paired_verdict(sel, s) for s in settings if s in ("k1e4", "k1e6", "mu0.25", "mu0.75", "hertz2e6_e",
                                                                       "hertz1e6_e_guard80")]
        fig.suptitle(f"Paired study: {title}; 2D narrow-source (b) piles of 600 grains; star = library default",
                     fontsize=9)
        fig.tight_layout(rect=(0, 0.03 * (len(lines) + len(failed)) + 0.02, 1, 0.96))
        y = 0.01
        for t in reversed(lines + failed):
            fig.text(0.01, y, t[:230], fontsize=7)
            y += 0.03
        fig.savefig(os.path.join(d, f"paired_{study}.png"), dpi=120)
        plt.close(fig)
        print(os.path.join(d, f"paired_{study}.png"))
    ident_path = os.path.join(pdir, "paired_600_identity.csv")
    ident = rows(ident_path) if os.path.exists(ident_path) else []
    for study in ("sleep", "neighbor"):
        if any(r.get("study") == study for r in rs):
            plot_paired_knob(d, study, rs, ident)
    w_path = os.path.join(pdir, "paired_600_walks.csv")
    if os.path.exists(w_path):
        plot_paired_walks(d, rows(w_path), [r for r in ident if r.get("study") == "walks"])
    an_path = os.path.join(pdir, "paired_600_analysis.csv")
    if os.path.exists(an_path):
        plot_paired_analysis(d, rows(an_path), [r for r in ident if r.get("study") == "analysis"])


def plot_paired_walks(d, rs, ident):
    """Walks per particle of the Monte Carlo RW: its error against the exact RW on the same
    networks against its CPU per pile (PROTOCOL.md, amendment of 14:33)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    default = 25
    for a, (obs, label) in zip(axes, (("profile_err", "base-stress profile: |MC - exact| / |exact|"),
                                      ("stranded_err", "stranded weight: MC - exact (fraction)"))):
        sel = [r for r in rs if r["observable"] == obs and num(r, "n") > 0]
        if not sel:
            continue
        tol = num(sel[0], "tolerance")
        a.axhspan(-tol if obs == "stranded_err" else 0, tol, color="0.9", zorder=0, label=f"tolerance {tol:g}")
        a.axhline(0, color="0.5", lw=0.8)
        xs = [1e3 * num(r, "cpu_s") for r in sel]
        ys = [num(r, "delta") for r in sel]
        es = [2 * num(r, "se") for r in sel]
        a.errorbar(xs, ys, yerr=es, fmt="o-", color="C0", capsize=2, label="Monte Carlo, mean over piles +- 2 SE")
        for r, x, y in zip(sel, xs, ys):
            w = int(num(r, "walks_per_source"))
            if w == default:
                a.plot([x], [y], "*", color="C3", ms=13, zorder=5, label=f"default RW^i = {default}")
            a.annotate(f"RW^i {w}", (x, y), fontsize=7, xytext=(3, 4), textcoords="offset points")
        ex = 1e3 * num(sel[0], "exact_cpu_s")
        a.axvline(ex, color="C2", ls="--", lw=1, label=f"exact RW: {ex:.2g} ms, error 0")
        a.set_xscale("log")
        a.set_xlabel("CPU ms per pile (one 600-grain network)", fontsize=8)
        a.set_title(label, fontsize=9)
        a.grid(alpha=0.3)
        a.legend(fontsize=6)
        a.tick_params(labelsize=7)
    n = max([int(num(r, "n")) for r in rs] + [0])
    status = []
    for w in sorted({int(num(r, "walks_per_source")) for r in rs}):
        vs = [r["verdict"] for r in rs if int(num(r, "walks_per_source")) == w]
        status.append(f"{w}: " + ("within" if all("within" in v for v in vs) else
                                  ("BEYOND" if any("beyond" in v for v in vs) else "undecided")))
    same = [f"{r['setting']} = {r['against']} on {r['identical']} of {r['seeds']} piles" for r in ident]
    ex = [num(r, "exact_cpu_s") for r in rs]
    w1 = [num(r, "cpu_s") for r in rs if int(num(r, "walks_per_source")) == min(int(num(x, "walks_per_source")) for x in rs)]
    cheaper = f"{w1[0] / ex[0]:.1f}x cheaper than the fewest walks" if ex and w1 and ex[0] > 0 else ""
    lines = [f"VERDICT ({n} networks; within = mean error + 2 SE <= tolerance in both observables): " + "; ".join(status),
             f"The exact RW (the RW^i -> infinity limit) is {cheaper}: use it where the network is known. " + "; ".join(same)]
    fig.suptitle("Paired study: walks per particle of the Monte Carlo random walk, against the exact RW on the same "
                 "600-grain networks; star = library default", fontsize=9)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    y = 0.01
    for t in reversed(lines):
        fig.text(0.01, y, t[:200], fontsize=7)
        y += 0.04
    out = os.path.join(d, "paired_walks.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(out)


def plot_paired_analysis(d, rs, ident):
    """The analysis knobs on one pile per seed: streamline step/scheme against RK4 at 0.05 cell, and
    the field cell size against 1 d_p, on the analysis CPU per pile."""
    obs = []
    for r in rs:
        if r["observable"] not in [o for o, _ in obs]:
            obs.append((r["observable"], r["label"]))
    fig, axes = plt.subplots(1, len(obs), figsize=(4.2 * len(obs), 4.6))
    for a, (o, label) in zip(axes, obs):
        sel = [r for r in rs if r["observable"] == o]
        tol = num(sel[0], "tolerance")
        a.axhspan(-tol, tol, color="0.9", zorder=0)
        a.axhline(0, color="0.5", lw=0.8)
        for r in sel:
            x, y, se = 1e3 * num(r, "cpu_s"), num(r, "delta"), num(r, "se")
            if not math.isfinite(y):
                a.annotate(f"{r['setting']}: no lines used", (0.02, 0.02 + 0.06 * ("cell" in r["setting"])),
                           xycoords="axes fraction", fontsize=6, color="C3")
                continue
            step = r["study"] == "analysis_step"
            default = r["setting"] == "rk4_h0.2"
            a.errorbar([x], [y], yerr=[2 * se if math.isfinite(se) else 0], fmt="*" if default else ("o" if step else "s"),
                       color="C3" if default else ("C0" if step else "C1"), ms=10 if default else 5, capsize=2)
            a.annotate(r["setting"], (x, y), fontsize=6, xytext=(3, 3), textcoords="offset points")
        for ref, col in (("rk4_h0.05", "C0"), ("cell1", "C1")):
            m = [r for r in sel if r["reference"] == ref]
            if m:
                a.plot([1e3 * num(m[0], "cpu_s_ref")], [0], "D", color=col, mfc="none", ms=7)
        a.set_xscale("log")
        a.set_xlabel("analysis CPU ms per pile (bin + trace)", fontsize=7)
        a.set_title(label + " (paired diff. +- 2 SE)", fontsize=8)
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
    settings = []
    for r in rs:
        if r["setting"] not in settings:
            settings.append(r["setting"])
    lines = []
    for s_ in settings:
        sel = [r for r in rs if r["setting"] == s_]
        beyond = [r["observable"] for r in sel if "beyond" in r["verdict"]]
        within = [r["observable"] for r in sel if "within" in r["verdict"]]
        res = [r["observable"] for r in sel if "resolved" in r["verdict"]]
        st = "REJECTED" if beyond else ("accepted" if len(within) == len(sel) else "undecided")
        lines.append(f"{s_} vs {sel[0]['reference']} (n = {sel[0]['n']}, {1e3 * num(sel[0], 'cpu_s'):.2f} ms): {st}; "
                     f"within: {', '.join(within) or '-'}; beyond: {', '.join(beyond) or '-'}; "
                     f"resolved: {', '.join(res) or '-'}")
    text = ["VERDICT per setting:"] + lines + [
        f"the analysed pile = {r['against']} on {r['identical']}/{r['seeds']} seeds (all pile columns)" for r in ident]
    fig.suptitle("Paired study: analysis knobs on the same 600-grain piles (contact lines of one pile): step/scheme "
                 "against RK4 at 0.05 cell (blue), cell size against 1 d_p (orange); star = library default", fontsize=9)
    fig.tight_layout(rect=(0, 0.028 * len(text) + 0.02, 1, 0.94))
    y = 0.01
    for t in reversed(text):
        fig.text(0.01, y, t[:260], fontsize=6.5)
        y += 0.028
    out = os.path.join(d, "paired_analysis.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(out)


NOW_DEFAULT = "sleep_off"  # today's defaults (free flight on), poured again in the sleep study
PAIRED_LABELS = {"sleep_off": "defaults now (sleep_off)", "sleep_default": "sleep, default thr.", "sleep_loose": "sleep, loose",
                 "sleep_vloose": "sleep, very loose", "sort0": "sort never", "hertz1e6_guard80": "Hertz 1e6, guard 0.8",
                 "hertz2e6": "Hertz 2e6", "hertz2e6_e": "Hertz 2e6, e 0.6", "hertz1e6_e_guard80": "Hertz 1e6, e 0.6"}


def knob_status(sel, setting):
    """accepted (every observable within tolerance), rejected (one beyond) or undecided, from the rows."""
    rs = [r for r in sel if r["setting"] == setting]
    if not rs or num(rs[0], "n") == 0:
        return "no pairs"
    beyond = [r["observable"] for r in rs if "beyond" in r["verdict"]]
    within = [r for r in rs if "within" in r["verdict"]]
    res = [r["observable"] for r in rs if "resolved" in r["verdict"]]
    if beyond:
        out = "REJECTED (beyond: " + ", ".join(beyond) + ")"
    elif len(within) == len(rs):
        out = "accepted (all within)"
    else:
        out = f"undecided ({len(within)}/{len(rs)} within)"
    return out + ("; resolved: " + ", ".join(res) if res else "; nothing resolved")


def plot_paired_knob(d, study, rs, ident):
    """Sections 4-5: each setting against vv_N50 (primary reference) on the CPU-cost axis; the
    first panel shows the cost side (sleep: the rest phase; neighbour: rebuilds) and the
    settings that are bit-identical to another run."""
    sel = [r for r in rs if r.get("study") == study]
    now = [r for r in rs if r.get("study") == study + "_vs_now"]
    settings = []
    for r in sel:
        if r["setting"] not in settings:
            settings.append(r["setting"])
    head = {r["setting"]: r for r in sel if r["observable"] == "phi_r_deg"}
    fig, axes = plt.subplots(2, 5, figsize=(17, 7.5))
    axes = axes.ravel()
    a = axes[0]
    if study == "sleep":
        xs = list(range(len(settings)))
        a.bar(xs, [num(head[s_], "rest_cpu_s") for s_ in settings], 0.6, color=["C3" if s_ == NOW_DEFAULT else "C0"
                                                                              for s_ in settings])
        for x, s_ in zip(xs, settings):
            a.annotate(f"{100 * num(head[s_], 'asleep_fraction'):.0f} % asleep", (x, num(head[s_], "rest_cpu_s")),
                       fontsize=6, ha="center", va="bottom")
        a.set_xticks(xs)
        a.set_xticklabels([PAIRED_LABELS.get(s_, s_) for s_ in settings], fontsize=6, rotation=20)
        a.set_ylabel("CPU s per pile", fontsize=7)
        a.set_title("cost of 0.2 s more at rest (pour: x axes)", fontsize=8)
    else:
        for r in sel:
            if r["observable"] != "phi_r_deg":
                continue
            a.plot(num(r, "cpu_s"), num(r, "rebuilds"), "*" if r["setting"] == NOW_DEFAULT else "o",
                   color="C3" if r["setting"] == NOW_DEFAULT else "C0")
            a.annotate(PAIRED_LABELS.get(r["setting"], r["setting"]), (num(r, "cpu_s"), num(r, "rebuilds")), fontsize=6)
        done = set()
        for k, r in enumerate(r_ for r_ in ident if r_.get("study") == study and r_["setting"] != NOW_DEFAULT):
            if r["setting"] in done:
                continue
            done.add(r["setting"])
            a.plot(num(r, "cpu_s"), num(r, "rebuilds"), "s", color="C2", mfc="none")
            a.annotate(r["setting"], (num(r, "cpu_s"), num(r, "rebuilds")), fontsize=5, color="C2",
                       xytext=(2, 4 - 7 * (len(done) % 2)), textcoords="offset points")
        a.set_yscale("log")
        a.set_xlabel("CPU s per pile", fontsize=7)
        a.set_ylabel("neighbour rebuilds per pile", fontsize=7)
        a.set_title("cost: rebuilds (green: bit-identical, seeds)", fontsize=8)
    a.grid(alpha=0.3)
    a.tick_params(labelsize=7)
    for a, (o, label) in zip(axes[1:], PAIRED_OBS):
        plot_paired_panel(a, sel, o, label, NOW_DEFAULT, xscale="linear")
        # Settings bit-identical to the reference on every seed: difference 0 exactly, at their cost.
        for r in ident:
            if r.get("study") == study and r["against"] == "vv_N50" and 0 < int(r["seeds"]) == int(r["identical"]):
                a.plot([num(r, "cpu_s")], [0], "s", color="C2", mfc="none", ms=7)
                a.annotate(r["setting"] + " (bits)", (num(r, "cpu_s"), 0), fontsize=5, color="C2", xytext=(2, -8),
                           textcoords="offset points")
    others = [s_ for s_ in settings if s_ != NOW_DEFAULT]
    verdicts = [f"{s_} {num(head[s_], 'cpu_ratio_now'):.2f} +- {num(head[s_], 'cpu_ratio_now_se'):.2f}x CPU: "
                f"{knob_status(sel, s_).split(' (')[0]} | "
                f"{knob_status(now, s_).split(' (')[0]}" for s_ in others]
    half = (len(verdicts) + 1) // 2
    lines = ["VERDICT (against vv_N50 | against today's defaults; CPU paired against today's defaults): " +
             "; ".join(verdicts[:half]), "   " + "; ".join(verdicts[half:])]
    lines += [paired_verdict(sel, s_) for s_ in settings]
    if study == "neighbor":
        idl = [f"{r['setting']} = {r['against']} on {r['identical']}/{r['seeds']} seeds ({num(r, 'cpu_s'):.2f} s, "
               f"{num(r, 'cpu_ratio_now'):.2f} +- {num(r, 'cpu_ratio_now_se'):.2f}x defaults)" for r in ident
               if r.get("study") == study and r["setting"] != NOW_DEFAULT]
        lines.append("bit-identical (all pile columns): " + "; ".join(idl[:3]))
        lines.append("   " + "; ".join(idl[3:]))
    else:
        lines.append("rest phase (0.2 s): " + "; ".join(
            f"{s_} {num(head[s_], 'rest_cpu_s'):.2f} CPU s = {num(head[s_], 'rest_ratio_now'):.2f} +- "
            f"{num(head[s_], 'rest_ratio_now_se'):.2f}x ({100 * num(head[s_], 'asleep_fraction'):.0f} % asleep)"
            for s_ in settings))
        lines.append("bit-identical (all pile columns): " + "; ".join(
            f"{r['setting']} = {r['against']} on {r['identical']}/{r['seeds']} seeds" for r in ident
            if r.get("study") == study) + " (the vv_N50 runs predate free flight: the cell sort fires at other steps)")
    title = {"sleep": "skipping settled work (SleepOptions)", "neighbor": "neighbour search: skin, cell sort, "
             "k-d tree, free flight"}[study]
    fig.suptitle(f"Paired study: {title}, against vv_N50 (defaults, run before free flight); 2D narrow-source (b) "
                 f"piles of 600 grains; star = today's defaults", fontsize=9)
    fig.tight_layout(rect=(0, 0.03 * len(lines) + 0.02, 1, 0.96))
    y = 0.01
    for t in reversed(lines):
        fig.text(0.01, y, t[:240], fontsize=6.5)
        y += 0.03
    out = os.path.join(d, f"paired_{study}.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(out)


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "docs/speed-accuracy"
    done = 0
    for name, f in (("timestep", plot_timestep), ("stability", plot_stability), ("stiffness", plot_stiffness),
                    ("sleep", plot_sleep), ("neighbor", plot_neighbor)):
        if os.path.exists(os.path.join(d, name + ".csv")):
            f(d)
            done += 1
    if os.path.exists(os.path.join(d, "paired", "paired_600.csv")):
        plot_paired(d)
        done += 1
    if not done:
        sys.exit(f"plot_studies.py: no study CSV in {d}; run benchmarks/run_studies.sh first")


if __name__ == "__main__":
    main()
