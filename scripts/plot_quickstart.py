#!/usr/bin/python3
"""Pictures of the quickstart example: contact lines over the first pile (coloured by
deposition order) and the base stress from DEM and from the random walk, ensemble mean
with standard errors (paper Figs 2a and 4a).

usage: plot_quickstart.py OUT_DIR     (writes OUT_DIR/contact_lines.png, OUT_DIR/base_stress.png)
Runs with Debian's python3 (python3-matplotlib).
"""
import csv
import os
import subprocess
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ModuleNotFoundError as e:
    sys.exit(f"plot_quickstart.py: the Python module '{e.name}' is missing from {sys.executable}.\n"
             f"Run it with Debian's /usr/bin/python3 (apt-get install python3-matplotlib).")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    summary = {r["quantity"]: float(r["value"]) for r in csv.DictReader(open(os.path.join(out, "summary.csv")))}
    R = summary["R_P_over_dp"]
    subprocess.run([sys.executable, os.path.join(here, "plot_contact_lines.py"), out, "--force-lines",
                    "--xlim", str(-1.1 * R), str(1.1 * R), "--ylim", "-1", str(1.3 * summary["H_P_over_dp"] + 2),
                    "--title", f"contact lines (black), force lines (blue): {int(summary['realizations'])} piles"],
                   check=True)
    rows = list(csv.DictReader(open(os.path.join(out, "base_stress.csv"))))
    x = [float(r["x_over_dp"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for key, label, colour in (("dem", "DEM", "k"), ("rw", "random walk", "tab:red")):
        m = [float(r[f"{key}_sigma_over_tw"]) for r in rows]
        e = [float(r[f"{key}_stderr"]) if r[f"{key}_stderr"] not in ("nan", "") else 0.0 for r in rows]
        ax.plot(x, m, color=colour, label=label)
        ax.fill_between(x, [a - b for a, b in zip(m, e)], [a + b for a, b in zip(m, e)], color=colour, alpha=0.2)
    ax.set_xlim(-1.1 * R, 1.1 * R)
    ax.set_xlabel("x / d_p")
    ax.set_ylabel("σ_yy d_p / T_W")
    ax.set_title(f"base stress; central dip DEM {summary['dip_dem']:.2f} ± {summary['dip_dem_stderr']:.2f}, "
                 f"RW {summary['dip_rw']:.2f} ± {summary['dip_rw_stderr']:.2f}", fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "base_stress.png"), dpi=150)
    print(os.path.join(out, "contact_lines.png"))
    print(os.path.join(out, "base_stress.png"))


if __name__ == "__main__":
    main()
