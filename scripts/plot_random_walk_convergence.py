#!/usr/bin/python3
"""Chart of benchmarks/random_walk_convergence output (paper Fig. 5, done properly).

Left: error of the Monte Carlo RW base-stress profile against the exact sweep versus wall
time, one point per RW^i, with the exact sweep's time marked. Right: the base-stress
profiles themselves (exact, MC at RW^i = 1, 25, 1000, and the continuum limit).

    /usr/bin/python3 scripts/plot_random_walk_convergence.py DIR [OUT.png]

DIR holds random_walk_convergence.csv, random_walk_profiles.csv and (optional)
random_walk_continuum.csv. Needs matplotlib (Debian: python3-matplotlib); run it with
Debian's /usr/bin/python3 if another python3 comes first on PATH.
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # name the missing module and the fix
    sys.stderr.write(
        f"plot_random_walk_convergence.py: missing Python module '{e.name}'. "
        f"This interpreter ({sys.executable}) lacks it; run the script with "
        "/usr/bin/python3 (Debian's, which has python3-matplotlib) or install "
        "python3-matplotlib.\n"
    )
    sys.exit(2)


def read_rows(path):
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    src = argv[1]
    out = argv[2] if len(argv) > 2 else os.path.join(src, "random-walk-convergence.png")
    conv = read_rows(os.path.join(src, "random_walk_convergence.csv"))
    mc = [r for r in conv if int(r["walks_per_source"]) > 0]
    exact = [r for r in conv if int(r["walks_per_source"]) == 0]
    prof = read_rows(os.path.join(src, "random_walk_profiles.csv"))
    cont_path = os.path.join(src, "random_walk_continuum.csv")
    cont = read_rows(cont_path) if os.path.exists(cont_path) else []

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    t = [float(r["time_mean_s"]) for r in mc]
    e = [float(r["profile_rel_l2_mean"]) for r in mc]
    sd = [float(r["profile_rel_l2_sd"]) for r in mc]
    ax.errorbar(t, e, yerr=sd, fmt="o-", color="C0", capsize=3, label="Monte Carlo")
    for r, ti, ei in zip(mc, t, e):
        ax.annotate(r["walks_per_source"], (ti, ei), textcoords="offset points", xytext=(5, 4), fontsize=8)
    # Reference slope: error ~ time^(-1/2), through RW^i = 25.
    k = next((i for i, r in enumerate(mc) if r["walks_per_source"] == "25"), len(mc) // 2)
    ts = [min(t), max(t)]
    ax.plot(ts, [e[k] * (x / t[k]) ** -0.5 for x in ts], "k:", lw=1, label=r"$\propto t^{-1/2}$")
    if exact:
        te = float(exact[0]["time_mean_s"])
        ax.axvline(te, color="C3", ls="--", label=f"exact sweep ({te * 1e3:.3f} ms, error 0)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s] (1 thread)")
    ax.set_ylabel(r"relative $L_2$ error of $\sigma/T_W$ vs exact sweep")
    ax.set_title(r"RW Monte Carlo: error vs cost (labels: RW$^i$)")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)

    x = [float(r["x_dp"]) for r in prof]
    labels = {"exact": "exact sweep", "mc_rw1": "MC RW$^i$=1", "mc_rw25": "MC RW$^i$=25", "mc_rw1000": "MC RW$^i$=1000"}
    styles = {"exact": ("k", 2.0), "mc_rw1": ("C1", 0.8), "mc_rw25": ("C0", 0.8), "mc_rw1000": ("C2", 0.8)}
    for key, lab in labels.items():
        if key in prof[0]:
            c, lw = styles[key]
            bx.plot(x, [float(r[key]) for r in prof], color=c, lw=lw, label=lab)
    if cont:
        bx.plot([float(r["x_dp"]) for r in cont], [float(r["continuum"]) for r in cont], "C3--", lw=1.2,
                label="continuum (drift-diffusion)")
    nz = [xi for xi, r in zip(x, prof) if float(r["exact"]) > 0]
    if nz:
        bx.set_xlim(min(nz) - 5, max(nz) + 5)
    bx.set_xlabel(r"$x / d_p$")
    bx.set_ylabel(r"$\sigma_{yy} / T_W$  [1/m]")
    bx.set_title("base stress, one pile")
    bx.legend(fontsize=8)
    bx.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
