#!/usr/bin/python3
"""Bar chart of the LAMMPS side-by-side benchmark (benchmarks/lammps_side_by_side.py).

usage: plot_throughput.py THROUGHPUT_BEST.csv [OUT.png]
Runs with Debian's python3 (python3-matplotlib).
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ModuleNotFoundError as e:
    sys.exit(f"plot_throughput.py: the Python module '{e.name}' is missing from {sys.executable}.\n"
             f"Run it with Debian's /usr/bin/python3 (apt-get install python3-matplotlib).")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.splitext(sys.argv[1])[0] + ".png"
    scenes = sorted({r["scene"] for r in rows})
    variants = sorted({(r["code"], r["variant"]) for r in rows}, key=lambda v: (v[0] != "lammps", v))
    fig, ax = plt.subplots(figsize=(8, 3.8))
    w = 0.8 / len(variants)
    for k, (code, var) in enumerate(variants):
        ys = []
        for s in scenes:
            m = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == s and r["code"] == code
                 and r["variant"] == var]
            ys.append(m[0] if m else 0.0)
        xs = [i + (k - (len(variants) - 1) / 2) * w for i in range(len(scenes))]
        bars = ax.bar(xs, ys, w, label=f"{code} ({var})" if code != "lammps" else "LAMMPS (serial)")
        for x, y, s in zip(xs, ys, scenes):
            ref = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == s and r["code"] == "lammps"]
            if y > 0 and ref:
                ax.text(x, y, f"{y / ref[0]:.2f}x", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes)
    ax.set_ylabel("particle-steps per second")
    ax.set_title("grainline vs LAMMPS, same scene and physics, one core (ratios above bars)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    print(out)


if __name__ == "__main__":
    main()
