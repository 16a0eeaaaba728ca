#!/usr/bin/python3
"""Chart of benchmarks/bench_analysis's tracer study: error against cost, log-log.

usage: plot_bench_analysis.py bench_streamline.csv [--out chart.png] [--x time|evals]
One series per scheme and mode (fixed step / adaptive); each point is labelled with its
step (in cells) or tolerance. Runs with Debian's python3 (python3-matplotlib).
"""
import argparse
import csv
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ModuleNotFoundError as e:  # another python3 may come first on PATH
    sys.exit(
        f"plot_bench_analysis.py: the Python module '{e.name}' is missing from "
        f"{sys.executable}.\nRun the script with Debian's /usr/bin/python3 "
        f"(apt-get install python3-matplotlib): /usr/bin/python3 {' '.join(sys.argv)}"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", help="bench_streamline.csv")
    ap.add_argument("--out", default="bench_streamline.png")
    ap.add_argument("--x", choices=["time", "evals"], default="time",
                    help="cost axis: wall time per 1000 lines (default) or field evaluations per line")
    ap.add_argument("--title", default="Streamline tracer: one revolution of the unit-speed circle")
    a = ap.parse_args()
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    series = {}
    for r in rows:
        series.setdefault((r["scheme"], r["mode"]), []).append(r)
    colours = {"euler": "tab:red", "rk2": "tab:orange", "rk4": "tab:blue"}
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=150)
    for (scheme, mode), rs in series.items():
        xs = [float(r["ms_per_1000_lines"] if a.x == "time" else r["evals_per_line"]) for r in rs]
        ys = [float(r["rel_error"]) for r in rs]
        ax.plot(xs, ys, marker="o" if mode == "fixed" else "s",
                ls="-" if mode == "fixed" else "--", color=colours.get(scheme, "k"),
                label=f"{scheme} {mode}", ms=4)
        for x, y, r in zip(xs, ys, rs):
            label = f"h={float(r['param']):g}" if mode == "fixed" else f"tol={float(r['param']):g}"
            ax.annotate(label, (x, y), fontsize=5, xytext=(3, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per 1000 lines (ms)" if a.x == "time" else "field evaluations per line")
    ax.set_ylabel("closure error / radius after one revolution")
    ax.set_title(a.title, fontsize=10)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
