#!/usr/bin/python3
"""Chart of benchmarks/n_sweep.sh: particle-steps per second of the settled 3D box against N
(best of the repeats, and every repeat), with the +-30 % band around the 1e4 box.
  scripts/plot_n_sweep.py docs/performance/n_sweep_DATE.csv [OUT.png]"""
import csv
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("plot_n_sweep.py: matplotlib missing: apt-get install python3-matplotlib, run with /usr/bin/python3")

path = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else path.rsplit(".", 1)[0] + ".png"
# The default runs; n_sweep.sh with AB_PREFETCH=1 also writes runs with the prefetch off,
# drawn as their own line.
every = list(csv.DictReader(open(path)))
rows = [r for r in every if r.get("variant", "default") == "default"]
off = {}
for r in every:
    if r.get("variant") == "no-prefetch":
        k = int(r["particles"])
        off[k] = max(off.get(k, 0), float(r["particle_steps_per_s"]))
n = [int(r["particles"]) for r in rows]
ps = [float(r["particle_steps_per_s"]) for r in rows]
best = {}
for k, v in zip(n, ps):
    best[k] = max(best.get(k, 0), v)
ks = sorted(best)
ref = best[min(ks, key=lambda k: abs(k - 1e4))]
fig, ax = plt.subplots(figsize=(6, 4))
ax.scatter(n, ps, s=10, color="0.6", label="every repeat")
ax.plot(ks, [best[k] for k in ks], "o-", color="tab:blue", label="best")
if off:
    ko = sorted(off)
    ax.plot(ko, [off[k] for k in ko], "s--", color="tab:orange", label="best, prefetch off")
ax.axhspan(0.7 * ref, 1.3 * ref, color="tab:green", alpha=0.15, label="1e4 box +-30 %")
ax.set_xscale("log")
ax.set_ylim(0, None)
ax.set(xlabel="spheres", ylabel="particle-steps per second",
       title="settled 3D box, one thread: cost against N")
spread = max(best.values()) / min(best.values())
ax.text(0.02, 0.04, f"best/worst = {spread:.2f} (asked: within 30 % of each other)", transform=ax.transAxes, fontsize=8)
ax.legend(fontsize=8, loc="lower right")
fig.tight_layout()
fig.savefig(out, dpi=120)
print("wrote", out)
