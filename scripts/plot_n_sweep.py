#!/usr/bin/python3
"""Table and chart of benchmarks/n_sweep.sh: particle-steps per second of the settled 3D box
against N (best of the repeats, and every repeat), with the +-30 % band around the 1e4 box;
where the CSV has LAMMPS rows (n_sweep.sh with LAMMPS=1), LAMMPS on the same boxes beside
it, and a second panel with each code against its own 1e4 box.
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


def reference(best, variant="default"):
    """The run of the size nearest the 1e4 box: what the ratios are taken against."""
    sizes = [n for n, v in best if v == variant]
    return best[(min(sizes, key=lambda n: abs(n - 1e4)), variant)]


def print_table(best):
    ref = reference(best)
    lmp = any(v == "lammps" for _, v in best)
    lref = reference(best, "lammps") if lmp else None
    head = f"{'N':>9} {'particle-steps/s':>17} {'vs 1e4 box':>10} {'no prefetch':>12}"
    if lmp:
        head += f" {'LAMMPS':>10} {'vs its 1e4':>10} {'grainline/LAMMPS':>16}"
    print(head)
    for n in sorted({n for n, v in best if v == "default"}):
        v = best[(n, "default")]
        off = best.get((n, "no-prefetch"))
        line = f"{n:>9} {v:17.3e} {v / ref:10.2f} " + (f"{off:12.3e}" if off else f"{'':>12}")
        if lmp:
            l = best.get((n, "lammps"))
            line += f" {l:10.3e} {l / lref:10.2f} {v / l:16.2f}" if l else ""
        print(line)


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
    kl = sorted(n for n, v in best if v == "lammps")
    if kl:
        fig, (ax, axr) = plt.subplots(1, 2, figsize=(11, 4))
    else:
        fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter([int(r["particles"]) for r in rows], [float(r["particle_steps_per_s"]) for r in rows], s=10,
               color="0.6", label="every repeat")
    ax.plot(ks, [best[(k, "default")] for k in ks], "o-", color="tab:blue", label="best")
    if ko:
        ax.plot(ko, [best[(k, "no-prefetch")] for k in ko], "s--", color="tab:orange", label="best, prefetch off")
    if kl:
        ax.plot(kl, [best[(k, "lammps")] for k in kl], "^-", color="tab:red", label="LAMMPS, best")
    ax.axhspan(0.7 * ref, 1.3 * ref, color="tab:green", alpha=0.15, label="1e4 box +-30 %")
    ax.set_xscale("log")
    ax.set_ylim(0, None)
    ax.set(xlabel="spheres", ylabel="particle-steps per second", title="settled 3D box, one thread: cost against N")
    spread = max(best[(k, "default")] for k in ks) / min(best[(k, "default")] for k in ks)
    ax.text(0.02, 0.04, f"best/worst = {spread:.2f} (asked: within 30 % of each other)", transform=ax.transAxes,
            fontsize=8)
    ax.legend(fontsize=8, loc="upper right" if kl else "lower right")
    if kl:
        lref = reference(best, "lammps")
        axr.plot(ks, [best[(k, "default")] / ref for k in ks], "o-", color="tab:blue", label="grainline")
        axr.plot(kl, [best[(k, "lammps")] / lref for k in kl], "^-", color="tab:red", label="LAMMPS")
        axr.axhspan(0.7, 1.3, color="tab:green", alpha=0.15, label="+-30 %")
        axr.set_xscale("log")
        axr.set_ylim(0, 1.4)
        axr.set(xlabel="spheres", ylabel="particle-steps/s over the same code's 1e4 box",
                title="each code against its own 1e4 box")
        axr.legend(fontsize=8, loc="lower left")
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
