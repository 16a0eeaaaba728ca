#!/usr/bin/env python3
"""Central dip of the base stress against a ring around it, per realization.

usage: dip_ring.py [--inner A] [--ring B C] BASE_STRESS_REALIZATIONS.csv ...

For each file written by the paper driver (CASE/base_stress_realizations.csv: one row per
realization and method, one column per base position x / d_p) and each method (dem, rw),
prints the mean over realizations of 1 - <sigma>(|x| <= A) / <sigma>(B <= |x| <= C) and
its standard error. Defaults A = 3, B..C = 8..18 d_p: the centre within the +-3 d_p
smoothing window against the ring where the narrow-source piles of ~3000 grains peak.
(The driver's own 'window dip' compares |x| <= 0.05 R_P with 0.15..0.45 R_P, which reaches
far down the flanks.) Standard library only.
"""
import argparse
import csv
import math


def ring_dip(xs, vals, inner=3.0, ring=(8.0, 18.0)):
    """1 - <sigma>(|x| <= inner) / <sigma>(ring[0] <= |x| <= ring[1]) of one realization's
    profile (vals at positions xs, relative to the axis); ValueError if either set is empty."""
    c = [v for x, v in zip(xs, vals) if abs(x) <= inner]
    s = [v for x, v in zip(xs, vals) if ring[0] <= abs(x) <= ring[1]]
    if not c or not s or sum(s) == 0:
        raise ValueError("no base positions in the centre |x| <= %g or the ring %g..%g d_p" % (inner, *ring))
    return 1 - (sum(c) / len(c)) / (sum(s) / len(s))


def ring_dips(path, inner=3.0, ring=(8.0, 18.0)):
    """{method: (mean dip, standard error, realizations)} for one base_stress_realizations.csv."""
    with open(path) as f:
        rows = list(csv.reader(f))
    xs = [float(v) for v in rows[0][2:]]
    per = {}
    for r in rows[1:]:
        try:
            d = ring_dip(xs, [float(v) for v in r[2:]], inner, ring)
        except ValueError as e:
            raise SystemExit(f"{path}: {e}")
        per.setdefault(r[1], []).append(d)
    out = {}
    for method, d in per.items():
        n = len(d)
        mu = sum(d) / n
        se = math.sqrt(sum((v - mu) ** 2 for v in d) / (n - 1) / n) if n > 1 else float("nan")
        out[method] = (mu, se, n)
    return out


def dips(path, inner, ring):
    for method, (mu, se, n) in ring_dips(path, inner, ring).items():
        print(f"{path}: {method}: centre |x| <= {inner:g} against {ring[0]:g}..{ring[1]:g} d_p: "
              f"dip {mu:+.3f} +- {se:.3f} ({mu / se:.1f} sigma, {n} realizations)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--inner", type=float, default=3)
    ap.add_argument("--ring", type=float, nargs=2, default=(8, 18))
    a = ap.parse_args()
    for p in a.files:
        dips(p, a.inner, a.ring)


if __name__ == "__main__":
    main()
