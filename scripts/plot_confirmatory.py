#!/usr/bin/python3
"""Figures of the pre-registered confirmatory study (docs/confirmatory.md), from the
committed per-realization summaries alone (docs/data/confirmatory/README.md).

  scripts/plot_confirmatory.py [--data docs/data/confirmatory] [--out docs/confirmatory-figures]
  scripts/plot_confirmatory.py --data DIR --test-data --out DIR      (test pours, any n >= 2)

Writes and prints the paths of
  piles_base_stress.png  per pile protocol P1-P4: the ensemble-mean base stress sigma/T_W
                         against x relative to the centre of weight, DEM and exact RW, the
                         7 d_p running average (the registration's) over the unsmoothed mean,
                         +-1 SE bands over realizations, the shoulder band 7 d_p <= |x| <= R_P/3
                         and the centre marked, the left-right asymmetry with its SE in the panel;
  piles_shape.png        per pile protocol: the mean height profile (the mean free surface,
                         dashed) over the piles' own profiles, H_P and R_P marked;
  silos_depth.png        S1-S3 on one chart: mean normal force per contact / T_W against depth
                         below the free surface, DEM and RW, +-1 SE bands.

Everything the registration defines is taken from scripts/confirmatory_analysis.py (the
smoothing, the centre-of-weight coordinates, R_P, the shoulder band, the folders), never
re-implemented here. Like that script it refuses the study's folders until every protocol
has its registered n (no interim looks); --test-data reads only folders of other sizes
and stamps TEST DATA on every figure (and in the PNG's metadata).
"""
import argparse
import math
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ModuleNotFoundError as e:
    sys.exit("plot_confirmatory.py: the Python module '%s' is missing from %s.\n"
             "Run it with Debian's /usr/bin/python3 (apt-get install python3-matplotlib python3-numpy)."
             % (e.name, sys.executable))

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import confirmatory_analysis as ca  # noqa: E402 (the registered definitions)
import confirmatory_secondary as cs  # noqa: E402 (the asymmetry, the common depths)

ROOT = ca.ROOT
STUDY_FIGURES = os.path.join(ROOT, "docs", "confirmatory-figures")
TEST_STAMP = "TEST DATA (not the study)"
LOAD_STYLE = {"dem": ("k", "DEM"), "rw": ("tab:red", "exact RW")}
SILO_COLOURS = {"S1": "tab:blue", "S2": "tab:orange", "S3": "tab:green"}


# ---------------------------------------------------------------- the numbers drawn

def raw_profile(fields, tables):
    """What ca.smoothed_profile returns, without the running mean: (u_i, sigma_i / T_W, x_i)."""
    x, stresses, tw, com = ca.base_stresses(fields, tables)
    return [xi - com for xi in x], {k: [s / tw for s in v] for k, v in stresses.items()}, x


def mean_and_se(rows):
    """Column means of a realizations x points array and their standard errors (SD / sqrt n)."""
    a = np.asarray(rows, dtype=float)
    return a.mean(axis=0), a.std(axis=0, ddof=1) / math.sqrt(a.shape[0])


def pile_stress_data(piles):
    """Everything the base-stress panel of one protocol draws, without drawing it.

    coords: the ensemble coordinates x / d_p (relative to each pile's centre of weight);
    for "dem" and "rw": smoothed mean/se (the registration's sigma-bar, 7 d_p window) and
    raw mean (unsmoothed), asymmetry (mean, se); radius R_P, the shoulder band's indices,
    the centre's index, n and grains."""
    coords, smooth = ca.pile_profiles(piles)
    _, raw = ca.pile_profiles(piles, raw_profile)
    radius = ca.mean_radius(piles)
    out = dict(coords=np.asarray(coords), radius=radius, band=ca.shoulder_band(coords, radius),
               centre=ca.centre_index(coords), n=len(piles), grains=grains_of(piles),
               description=piles[0][0].get("protocol_description", ""))
    for load in ("dem", "rw"):
        m, se = mean_and_se(smooth[load])
        out[load] = dict(mean=m, se=se, raw=mean_and_se(raw[load])[0],
                         asymmetry=cs.asymmetry(coords, smooth[load], radius))
    return out


def pile_shape_data(piles):
    """The mean height profile (the analysis's mean of the `height` tables), its SE, the
    piles' own profiles, and H_P (its first bin, analysis::shape_from_profile) and R_P."""
    dist, mean = ca.mean_height(piles)
    rows = []
    for _, t in piles:  # a pile has height 0 beyond its outermost bin, as in ca.mean_height
        h = list(t["height"]["height_over_dp"][:len(dist)])
        rows.append(h + [0.0] * (len(dist) - len(h)))
    _, se = mean_and_se(rows)
    return dict(distance=np.asarray(dist), mean=np.asarray(mean), se=se, piles=rows, height=mean[0],
                radius=ca.mean_radius(piles), n=len(piles), grains=grains_of(piles),
                description=piles[0][0].get("protocol_description", ""))


def silo_depth_data(silos):
    """Mean normal force per contact / T_W against depth, DEM and RW, with SEs. Only the
    depths where every silo of the ensemble has a finite value (the common depth range,
    cs.depth_rows), so the mean never changes its members along the curve."""
    common, rows = cs.depth_rows(silos)
    out = dict(depth=np.asarray(common), n=len(silos), grains=grains_of(silos),
               description=silos[0][0].get("protocol_description", ""))
    for k, r in rows.items():
        m, se = mean_and_se(r)
        out[k] = dict(mean=m, se=se)
    return out


def grains_of(ensemble):
    return int(float(ensemble[0][0].get("particles_requested", "nan")))


# ---------------------------------------------------------------- drawing

def band(ax, x, mean, se, colour, label, **kw):
    """A curve and its +-1 SE band."""
    ax.plot(x, mean, color=colour, label=label, **kw)
    ax.fill_between(x, mean - se, mean + se, color=colour, alpha=0.2, linewidth=0)


def title(proto, d, what):
    return "%s %s: %s, n = %d × %d grains" % (proto, d["description"], what, d["n"], d["grains"])


def draw_pile_stress(ax, proto, d):
    u = d["coords"]
    for load in ("dem", "rw"):
        colour, label = LOAD_STYLE[load]
        ax.plot(u, d[load]["raw"], ".", color=colour, ms=2, alpha=0.35, label=label + ", unsmoothed mean")
        band(ax, u, d[load]["mean"], d[load]["se"], colour, label + ", 7 $d_p$ running average ± 1 SE")
    r3 = d["radius"] / 3.0
    for sign in (-1, 1):  # the registration's shoulder band, both sides
        ax.axvspan(sign * ca.SHOULDER_INNER, sign * r3, color="tab:blue", alpha=0.08, linewidth=0,
                   label="shoulder band 7 $d_p$ ≤ |x| ≤ $R_P$/3" if sign > 0 else None)
    ax.axvline(u[d["centre"]], color="tab:blue", lw=0.8, ls=":", label="centre (σ̄(0))")
    ax.set_xlim(-1.1 * d["radius"], 1.1 * d["radius"])
    top = max(np.nanmax(d[k]["mean"] + d[k]["se"]) for k in ("dem", "rw"))
    ax.set_ylim(0, 1.45 * top)  # room above the curves for the legend and the asymmetry
    text = "left–right asymmetry ⟨σ̄(x) − σ̄(−x)⟩ over the shoulder band:\n" + "\n".join(
        "%s %s" % (LOAD_STYLE[k][1], fmt_pm(*d[k]["asymmetry"])) for k in ("dem", "rw"))
    ax.text(0.01, 0.97, text, transform=ax.transAxes, va="top", fontsize=6,
            bbox=dict(facecolor="white", alpha=0.8, linewidth=0))
    ax.set_title(title(proto, d, "base stress, $R_P$ = %.1f $d_p$" % d["radius"]), fontsize=8)
    ax.set_ylabel("σ $d_p$ / $T_W$")
    ax.legend(fontsize=5.5, loc="upper right")


def draw_pile_shape(ax, proto, d):
    r, m, se = d["distance"], d["mean"], d["se"]
    both = lambda v: np.concatenate([v[::-1], v])  # the table is |x|: draw both sides
    x = np.concatenate([-r[::-1], r])
    for i, h in enumerate(d["piles"]):
        ax.plot(x, both(np.asarray(h)), color="0.75", lw=0.5, label="each pile" if i == 0 else None)
    ax.fill_between(x, both(m - se), both(m + se), color="k", alpha=0.15, linewidth=0)
    ax.plot(x, both(m), "k--", lw=1.2, label="mean free surface ± 1 SE")
    ax.plot([0, 0], [0, d["height"]], color="tab:red", lw=1)
    ax.annotate("$H_P$ = %.1f $d_p$" % d["height"], (0, d["height"]), xytext=(-4, 3), textcoords="offset points",
                ha="right", color="tab:red", fontsize=7)
    for sign in (-1, 1):
        ax.plot(sign * d["radius"], 1.0, "|", color="tab:red", ms=10, mew=1.5)
    ax.annotate("$R_P$ = %.1f $d_p$\n(mean height 1 $d_p$ ± 1/4)" % d["radius"], (d["radius"], 1.0),
                xytext=(5, 6), textcoords="offset points", ha="left", color="tab:red", fontsize=6)
    ax.set_xlim(-1.15 * r[-1], 1.15 * r[-1])
    ax.set_ylim(0, shape_top(d))
    ax.set_aspect("equal")  # a pile as it stands: no vertical exaggeration
    ax.set_ylabel("height / $d_p$")
    ax.set_title(title(proto, d, "pile shape"), fontsize=8)
    ax.legend(fontsize=6, loc="upper left")


def shape_top(d):
    return 1.3 * max(d["height"], 1.0) + 1.0


def shape_panel_height(d, width=7.0):
    """Inches of a shape panel at equal aspect in a figure `width` wide (+ title and axis)."""
    return max(0.4, width * shape_top(d) / (2.3 * d["distance"][-1])) + 0.9


def draw_silos(ax, silo_data):
    for proto, d in silo_data.items():
        colour = SILO_COLOURS.get(proto, None)
        who = "%s %s (n = %d × %d)" % (proto, d["description"], d["n"], d["grains"])
        band(ax, d["depth"], d["dem"]["mean"], d["dem"]["se"], colour, who + ": DEM")
        if "rw" in d:
            band(ax, d["depth"], d["rw"]["mean"], d["rw"]["se"], colour, who + ": exact RW", ls="--")
    deepest = max(d["depth"][-1] for d in silo_data.values() if len(d["depth"]))
    for z, what in ((2 * ca.SILO_WIDTH, "2 $W_s$"), (8 * ca.SILO_WIDTH, "8 $W_s$")):  # J's fit range and point
        if z > deepest:
            continue
        ax.axvline(z, color="0.6", lw=0.7, ls=":")
        ax.text(z, 1.0, " " + what, transform=ax.get_xaxis_transform(), va="top", fontsize=7, color="0.4")
    ax.set_xlim(left=0)
    ax.set_xlabel("depth below the free surface / $d_p$ (5 $d_p$ bins)")
    ax.set_ylabel("mean normal force per contact / $T_W$")
    ax.set_title("silos, $W_s$ = %g $d_p$: mean contact force against depth, ± 1 SE" % ca.SILO_WIDTH, fontsize=8)
    ax.legend(fontsize=6)


def fmt_pm(value, se):
    return "n/a (empty band)" if not math.isfinite(value) else "%+.4f ± %.4f" % (value, se)


def save(fig, path, test, printed):
    """Write a PNG; test figures carry a visible stamp and the same words in the metadata."""
    if test:
        fig.text(0.5, 0.5, "TEST DATA", fontsize=60, color="red", alpha=0.18, rotation=25, ha="center",
                 va="center", zorder=100)
        fig.suptitle(TEST_STAMP, color="red", fontsize=9)
    fig.tight_layout()
    meta = {"Description": TEST_STAMP if test else "confirmatory study, docs/confirmatory.md"}
    fig.savefig(path, dpi=150, metadata=meta)
    plt.close(fig)
    printed.append(path)


def figures(ensembles, out, test):
    """Draw every figure whose protocols are in `ensembles`; return the paths written."""
    os.makedirs(out, exist_ok=True)
    printed = []
    piles = [p for p in ca.PILES if p in ensembles]
    if piles:
        data = {p: pile_stress_data(ensembles[p]) for p in piles}
        fig, axes = plt.subplots(len(piles), 1, figsize=(8, 3.2 * len(piles)), squeeze=False)
        for ax, p in zip(axes[:, 0], piles):
            draw_pile_stress(ax, p, data[p])
        axes[-1, 0].set_xlabel("x − $x_{cw}$ / $d_p$ (relative to the centre of weight)")
        save(fig, os.path.join(out, "piles_base_stress.png"), test, printed)
        shapes = {p: pile_shape_data(ensembles[p]) for p in piles}
        heights = [shape_panel_height(shapes[p]) for p in piles]
        fig, axes = plt.subplots(len(piles), 1, figsize=(8, sum(heights) + 0.6), squeeze=False,
                                 gridspec_kw=dict(height_ratios=heights))
        for ax, p in zip(axes[:, 0], piles):
            draw_pile_shape(ax, p, shapes[p])
        axes[-1, 0].set_xlabel("x / $d_p$ (the height table's distance from x = 0, both sides)")
        save(fig, os.path.join(out, "piles_shape.png"), test, printed)
    silos = [s for s in ca.SILOS if s in ensembles]
    if silos:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        draw_silos(ax, {s: silo_depth_data(ensembles[s]) for s in silos})
        save(fig, os.path.join(out, "silos_depth.png"), test, printed)
    return printed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(ROOT, "docs", "data", "confirmatory"))
    ap.add_argument("--out", default=None, help="folder for the PNGs (default docs/confirmatory-figures; "
                                                "required with --test-data)")
    ap.add_argument("--test-data", action="store_true", help="test pours of other sizes, any n >= 2, stamped")
    a = ap.parse_args()
    if a.test_data and (a.out is None or os.path.abspath(a.out) == os.path.abspath(STUDY_FIGURES)):
        sys.exit("plot_confirmatory.py: --test-data needs its own --out (never docs/confirmatory-figures)")
    try:
        ensembles = ca.load_ensembles(a.data, a.test_data)
        printed = figures(ensembles, a.out or STUDY_FIGURES, a.test_data)
    except (ca.SummaryError, KeyError, ValueError, OSError) as e:
        sys.exit("plot_confirmatory.py: %s" % e)
    for p in printed:
        print(p)


if __name__ == "__main__":
    main()
