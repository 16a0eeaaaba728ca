#!/usr/bin/python3
"""Table and chart of benchmarks/n_sweep.sh: particle-steps per second of the settled 3D box
against N (best of the repeats, and every repeat), with the +-30 % band around the 1e4 box.
  scripts/plot_n_sweep.py docs/performance/n_sweep_DATE.csv [OUT.png]
  scripts/plot_n_sweep.py --table docs/performance/n_sweep_DATE.csv   (the table only)"""
import csv
import sys


def best_per_size(rows):
    """{(particles, variant): best particle-steps/s}; variant 'default' or 'no-prefetch'
    (n_sweep.sh with AB_PREFETCH=1 also times each size with the prefetch off)."""
    best = {}
    for r in rows:
        k = (int(r["particles"]), r.get("variant") or "default")
        best[k] = max(best.get(k, 0.0), float(r["particle_steps_per_s"]))
    return best


def reference(best):
    """The default run of the size nearest the 1e4 box: what the ratios are taken against."""
    sizes = [n for n, v in best if v == "default"]
    return best[(min(sizes, key=lambda n: abs(n - 1e4)), "default")]


def print_table(best):
    ref = reference(best)
    print(f"{'N':>9} {'particle-steps/s':>17} {'vs 1e4 box':>10} {'no prefetch':>12}")
    for n in sorted({n for n, v in best if v == "default"}):
        v = best[(n, "default")]
        off = best.get((n, "no-prefetch"))
        off_s = f"{off:12.3e}" if off else f"{'':>12}"
        print(f"{n:>9} {v:17.3e} {v / ref:10.2f} {off_s}")


def plot(every, best, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("plot_n_sweep.py: matplotlib missing: apt-get install python3-matplotlib, run with /usr/bin/python3")
    rows = [r for r in every if (r.get("variant") or "default") == "default"]
    ks = sorted(n for n, v in best if v == "default")
    ko = sorted(n for n, v in best if v == "no-prefetch")
    ref = reference(best)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter([int(r["particles"]) for r in rows], [float(r["particle_steps_per_s"]) for r in rows], s=10,
               color="0.6", label="every repeat")
    ax.plot(ks, [best[(k, "default")] for k in ks], "o-", color="tab:blue", label="best")
    if ko:
        ax.plot(ko, [best[(k, "no-prefetch")] for k in ko], "s--", color="tab:orange", label="best, prefetch off")
    ax.axhspan(0.7 * ref, 1.3 * ref, color="tab:green", alpha=0.15, label="1e4 box +-30 %")
    ax.set_xscale("log")
    ax.set_ylim(0, None)
    ax.set(xlabel="spheres", ylabel="particle-steps per second", title="settled 3D box, one thread: cost against N")
    spread = max(best[(k, "default")] for k in ks) / min(best[(k, "default")] for k in ks)
    ax.text(0.02, 0.04, f"best/worst = {spread:.2f} (asked: within 30 % of each other)", transform=ax.transAxes,
            fontsize=8)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


def main(argv):
    table_only = "--table" in argv
    args = [a for a in argv if a != "--table"]
    if not args:
        sys.exit(__doc__)
    every = list(csv.DictReader(open(args[0])))
    best = best_per_size(every)
    if table_only:
        print_table(best)
    else:
        plot(every, best, args[1] if len(args) > 1 else args[0].rsplit(".", 1)[0] + ".png")


if __name__ == "__main__":
    main(sys.argv[1:])
