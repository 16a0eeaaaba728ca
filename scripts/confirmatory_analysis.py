#!/usr/bin/python3
"""The registered analysis of docs/confirmatory.md, and nothing else.

  scripts/confirmatory_analysis.py [--data docs/data/confirmatory] [--markdown]
  scripts/confirmatory_analysis.py --data DIR --test-data       (tests: any n >= 2)

Reads the per-realization summaries (docs/data/confirmatory/README.md) of the study's
folders P1-n6000 .. P4-n6000 and S1-n4946 .. S3-n4946, takes in each the first n
realizations with status=ok in order of k (n = 96 piles, 32 silos; a failure is replaced
by the next index and counted), and prints for each finding F1-F6 its statistic, standard
error, Z, p, Holm step and verdict.

It refuses to run before every protocol has its n: the registration makes no interim
looks. `--test-data` lifts that for folders of other sizes (the driver's test runs, e.g.
P1-n200) and marks every line TEST DATA; it refuses the study's own folders.

Readings of the registration made here, before any of its data was analysed:
- profile of a pile: base stress of base grain i = load_i / (2 r_i); smoothed at each base
  grain by the mean over the base grains with |x_j - x_i| <= 3 d_p + 1e-6 d_p (the
  library's window, analysis/profiles.hpp), over T_W; its coordinate u_i = x_i - com_x.
  The ensemble's coordinates are the base grains' x of the first realization (the base is
  the same line in every pile; checked); at each, a pile contributes its smoothed value at
  the base grain whose u is nearest. sigma(0) is at the coordinate nearest 0.
- R_P of the ensemble: the mean of the `height` tables bin by bin (a pile has height 0
  beyond its outermost bin), then analysis::shape_from_profile: the first bin at or below
  1.25 d_p, linearly interpolated from the bin before.
- D's standard error: the jackknife over realizations of the whole statistic (R_P and
  the shoulder band recomputed without each pile).
- J of a silo: F(z) = mean_fn_over_TW against depth_over_dp; s0 the least-squares slope
  through the origin over the bins with 0 < z <= 2 W_s; F(8 W_s) linearly interpolated
  between the two bin centres around 8 W_s (160 d_p lies on a bin edge). W_s = 20 d_p.
- the smallest detectable effect of an undecided finding: (3.51 + 0.84) x SE, the
  strictest Holm threshold and 80 % power, as in the registration's sample-size line.
"""
import argparse
import glob
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pile_shape_rule import radius_at_level  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PILES = ("P1", "P2", "P3", "P4")
SILOS = ("S1", "S2", "S3")
REGISTERED_N = {"P1": 96, "P2": 96, "P3": 96, "P4": 96, "S1": 32, "S2": 32, "S3": 32}
REGISTERED_GRAINS = {"P": 6000, "S": 4946}
HALF_WINDOW, EDGE = 3.0, 1e-6   # d_p
SHOULDER_INNER = 7.0             # d_p
SILO_WIDTH = 20.0                # d_p
ALPHA = 0.0027                   # two-sided 3 sigma
NOT_REPRODUCED_BOUND = 0.03
Z_POWER = 3.51 + 0.8416

# (finding, what, kind, protocols, paper's sign)
FINDINGS = [
    ("F1", "central stress minimum, narrow source (a), DEM", "D", ("P1", "dem"), +1),
    ("F2", "the random walk predicts it, narrow source (a), RW", "D", ("P1", "rw"), +1),
    ("F3", "reduced-impact source (b) keeps it, DEM", "D", ("P2", "dem"), +1),
    ("F4", "narrow source against rain: D(P1) - D(P3), DEM", "D-D", ("P1", "P3"), +1),
    ("F5", "monodisperse narrow source: a maximum beneath the apex, DEM", "D", ("P4", "dem"), -1),
    ("F6", "Janssen screening, frictional against frictionless walls: J(S1) - J(S3)", "J-J", ("S1", "S3"), +1),
]


class SummaryError(Exception):
    pass


def read_summary(path):
    """key=value fields and the tables of one summary file (format 1)."""
    fields, tables = {}, {}
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        i += 1
        if not line:
            continue
        if line.startswith("table="):
            head = dict(part.split("=", 1) for part in line.split())
            name, rows = head["table"], int(head["rows"])
            if i + rows >= len(lines):  # the header at lines[i], the rows after it
                raise SummaryError("%s: table %s is cut short" % (path, name))
            cols = lines[i].split(",")
            data = []
            for r in lines[i + 1:i + 1 + rows]:
                vals = r.split(",")
                if len(vals) != len(cols):
                    raise SummaryError("%s: table %s: a row of %d values under %d columns" % (path, name, len(vals),
                                                                                               len(cols)))
                data.append([float(v) for v in vals])
            tables[name] = {c: [row[k] for row in data] for k, c in enumerate(cols)}
            i += 1 + rows
            continue
        if "=" not in line:
            raise SummaryError("%s: line %d is neither key=value nor a table: %r" % (path, i, line))
        k, v = line.split("=", 1)
        fields[k] = v
    if fields.get("end") != "1":
        raise SummaryError("%s: no end=1 line (a partial file?)" % path)
    if fields.get("format") != "1":
        raise SummaryError("%s: format %r, this script reads format 1" % (path, fields.get("format")))
    return fields, tables


def realizations(folder, n_wanted, test):
    """The first n_wanted ok summaries in order of k, and the failures among the indices used."""
    files = sorted(glob.glob(os.path.join(folder, "k*.txt")))
    ok, failed, used = [], [], 0
    for path in files:
        if len(ok) == n_wanted:
            break
        fields, tables = read_summary(path)
        k = int(fields["k"])
        if k != used:
            raise SummaryError("%s: realization %d is missing before k = %d (indices are used in order)" %
                               (folder, used, k))
        used += 1
        if fields["status"] == "ok":
            ok.append((fields, tables))
        else:
            failed.append((k, fields.get("failure_reason", "?")))
    if len(ok) < n_wanted and not test:
        raise SummaryError("%s: %d of the %d registered realizations are there: the registration makes no "
                           "interim looks (run the analysis once every protocol has its n)" %
                           (folder, len(ok), n_wanted))
    return ok, failed


# ---------------------------------------------------------------- piles: the dip D

def base_stresses(fields, tables):
    """x_i sorted, the unsmoothed base stresses load_i / (2 r_i) in that order ({"dem", "rw"}),
    T_W and com_x of one pile."""
    base = tables["base"]
    tw = float(fields["T_W_N"])
    if not tw > 0:
        raise SummaryError("realization k = %s: T_W = %s" % (fields["k"], fields["T_W_N"]))
    com = float(fields["com_x_over_dp"])
    x = base["x_over_dp"]
    stress = [l / (2 * r) for l, r in zip(base["dem_load_N"], base["radius_over_dp"])]
    stress_rw = [l / (2 * r) for l, r in zip(base["rw_load_N"], base["radius_over_dp"])]
    order = sorted(range(len(x)), key=lambda i: x[i])
    x = [x[i] for i in order]
    return x, {"dem": [stress[i] for i in order], "rw": [stress_rw[i] for i in order]}, tw, com


def smoothed_profile(fields, tables):
    """(u_i, smoothed sigma_i / T_W) at every base grain, sorted by u."""
    x, stresses, tw, com = base_stresses(fields, tables)
    out = {}
    for name in ("dem", "rw"):
        s = stresses[name]
        sm = []
        lo = 0
        for i, xi in enumerate(x):
            while x[lo] < xi - HALF_WINDOW - EDGE:
                lo += 1
            tot, cnt, j = 0.0, 0, lo
            while j < len(x) and x[j] <= xi + HALF_WINDOW + EDGE:
                tot += s[j]
                cnt += 1
                j += 1
            sm.append(tot / cnt / tw)
        out[name] = sm
    return [xi - com for xi in x], out, x


def mean_height(piles):
    """The mean of the `height` tables bin by bin (0 beyond a pile's outermost bin): distance, height."""
    longest = max(piles, key=lambda p: len(p[1]["height"]["distance_over_dp"]))
    dist = longest[1]["height"]["distance_over_dp"]
    mean = [0.0] * len(dist)
    for _, t in piles:
        h = t["height"]["height_over_dp"]
        for k in range(min(len(h), len(mean))):
            mean[k] += h[k]
    mean = [m / len(piles) for m in mean]
    return dist, mean


def mean_radius(piles):
    """R_P of the mean height profile (analysis::shape_from_profile), d_p."""
    dist, mean = mean_height(piles)
    return radius_at_level(dist, mean, 1.25)


def pile_profiles(piles, profile=None):
    """Per pile, for each ensemble coordinate, the smoothed value at the nearest base grain
    (`profile`: another function returning what smoothed_profile does, for the figures)."""
    profile = profile or smoothed_profile
    coords = None
    prof = {"dem": [], "rw": []}
    for fields, tables in piles:
        u, sm, x = profile(fields, tables)
        if coords is None:
            coords = x
        elif len(x) != len(coords) or max(abs(a - b) for a, b in zip(x, coords)) > 1e-6:
            raise SummaryError("realization k = %s: its base is not the first realization's" % fields["k"])
        for name in prof:
            row = []
            j = 0
            for c in coords:  # u is sorted, coords sorted: walk to the nearest
                while j + 1 < len(u) and abs(u[j + 1] - c) <= abs(u[j] - c):
                    j += 1
                row.append(sm[name][j])
            prof[name].append(row)
    return coords, prof


def centre_index(coords):
    """The ensemble coordinate nearest the axis: sigma(0)."""
    return min(range(len(coords)), key=lambda k: abs(coords[k]))


def shoulder_band(coords, radius):
    """Indices of the coordinates with 7 d_p <= |c| <= R_P / 3, both sides."""
    return [k for k, c in enumerate(coords) if SHOULDER_INNER <= abs(c) <= radius / 3.0]


def dip(coords, rows, radius):
    """D = 1 - sigma(0) / sigma_sh of the mean of `rows`."""
    n = len(rows)
    mean = [sum(r[k] for r in rows) / n for k in range(len(coords))]
    centre = centre_index(coords)
    band = shoulder_band(coords, radius)
    if not band:
        raise SummaryError("no base grain with %g d_p <= |x| <= R_P/3 = %.3g d_p" % (SHOULDER_INNER, radius / 3))
    shoulder = sum(mean[k] for k in band) / len(band)
    return 1.0 - mean[centre] / shoulder


def jackknife(n, stat):
    """stat(all n indices) and its jackknife standard error over the leave-one-out index
    lists (nan for n < 2)."""
    full = stat(list(range(n)))
    if n < 2:
        return full, float("nan")
    loo = [stat([j for j in range(n) if j != i]) for i in range(n)]
    m = sum(loo) / n
    return full, math.sqrt((n - 1) / n * sum((v - m) ** 2 for v in loo))


def dip_statistic(piles, load):
    """D of an ensemble and its jackknife standard error (R_P recomputed without each pile)."""
    coords, prof = pile_profiles(piles)
    rows = prof[load]
    return jackknife(len(rows), lambda idx: dip(coords, [rows[i] for i in idx],
                                                mean_radius([piles[i] for i in idx])))


# ---------------------------------------------------------------- silos: screening J

def screening(tables):
    t = tables["depth"]
    z, F = t["depth_over_dp"], t["mean_fn_over_TW"]
    pts = [(zi, fi) for zi, fi in zip(z, F) if 0 < zi <= 2 * SILO_WIDTH and math.isfinite(fi)]
    if not pts:
        raise SummaryError("a silo without depth bins in 0 < z <= 2 W_s")
    s0 = sum(zi * fi for zi, fi in pts) / sum(zi * zi for zi, _ in pts)
    target = 8 * SILO_WIDTH
    for k in range(1, len(z)):
        if z[k - 1] <= target <= z[k]:
            if not (math.isfinite(F[k - 1]) and math.isfinite(F[k])):
                break
            f = F[k - 1] + (target - z[k - 1]) / (z[k] - z[k - 1]) * (F[k] - F[k - 1])
            return 1.0 - f / (target * s0)
    raise SummaryError("a silo whose depth profile does not reach 8 W_s = %g d_p" % target)


def screening_statistic(silos):
    js = [screening(t) for _, t in silos]
    n = len(js)
    m = sum(js) / n
    sd = math.sqrt(sum((j - m) ** 2 for j in js) / (n - 1)) if n > 1 else float("nan")
    return m, sd / math.sqrt(n)


# ---------------------------------------------------------------- tests and verdicts

def p_two_sided(z):
    return math.erfc(abs(z) / math.sqrt(2.0))


def holm(pvalues, alpha=ALPHA):
    """Holm step-down: for each finding (by input order) whether it passes and its threshold."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    passes, threshold = [False] * m, [0.0] * m
    still = True
    for step, i in enumerate(order):
        threshold[i] = alpha / (m - step)
        still = still and pvalues[i] <= threshold[i]
        passes[i] = still
    return passes, threshold


def verdict(stat, se, sign, passed):
    if passed:
        return "reproduced" if stat * sign > 0 else "not reproduced"
    if sign * stat + 3.0 * se < NOT_REPRODUCED_BOUND:
        return "not reproduced"
    return "undecided"


def study_folder(data, proto):
    """The study's own folder of a protocol: <data>/<proto>-n<registered grains>."""
    return os.path.join(data, "%s-n%d" % (proto, REGISTERED_GRAINS[proto[0]]))


def test_folders(data, proto):
    """The folders of a protocol at other sizes than the study's (test pours); never the study's."""
    grains = REGISTERED_GRAINS[proto[0]]
    return [f for f in glob.glob(os.path.join(data, proto + "-n*")) if not f.endswith("-n%d" % grains)]


# ---------------------------------------------------------------- which data: the refusal (shared with
# plot_confirmatory.py and confirmatory_secondary.py)

def refuse_before_registered_n(data, protocols):
    """Stop unless every study folder has its registered n of files. Counted, not opened:
    an incomplete folder is refused before a single summary of it is read."""
    short = []
    for proto in protocols:
        folder = study_folder(data, proto)
        have = len(glob.glob(os.path.join(folder, "k*.txt")))
        if have < REGISTERED_N[proto]:
            short.append("%s %d of %d" % (os.path.basename(folder), have, REGISTERED_N[proto]))
    if short:
        raise SummaryError(
            "refusing the study's folders before every protocol has its registered n (%s): the registration "
            "makes no interim looks (docs/confirmatory.md, 'How it is run and analysed'); progress is tracked by "
            "counts only. Use --test-data on test pours of other sizes." % "; ".join(short))


def load_ensembles(data, test):
    """{protocol: ok realizations} for every protocol drawn.

    The study: all seven protocols, each with its registered n (the analysis's check and
    constants). --test-data: the one folder of each protocol at a size other than the
    study's (a protocol without one is left out), never the study's own folders."""
    protocols = PILES + SILOS
    if not test:
        refuse_before_registered_n(data, protocols)
    ensembles = {}
    for proto in protocols:
        if test:
            folders = test_folders(data, proto)
            if not folders:
                continue
            if len(folders) > 1:
                raise SummaryError("--test-data: more than one %s test folder in %s: %s" %
                                   (proto, data, ", ".join(sorted(os.path.basename(f) for f in folders))))
            folder = folders[0]
        else:
            folder = study_folder(data, proto)
        # The analysis's own reading: the first n ok in order of k, failures skipped; it
        # refuses again (outside --test-data) if failures leave fewer than n.
        ok, _ = realizations(folder, REGISTERED_N[proto], test)
        if len(ok) < 2:
            raise SummaryError("%s: %d ok realizations; a standard error needs 2" % (folder, len(ok)))
        ensembles[proto] = ok
    if not ensembles:
        raise SummaryError("--test-data: no folder other than the study's (e.g. P1-n300) in %s" % data)
    return ensembles


def analyse(data, test):
    if not test:
        refuse_before_registered_n(data, PILES + SILOS)  # counted before any file is opened
    ensembles, failures = {}, {}
    for proto in PILES + SILOS:
        if test:
            folders = test_folders(data, proto)
            if len(folders) != 1:
                raise SummaryError("--test-data: expected one %s-n<grains> folder other than the study's in %s, "
                                   "found %d" % (proto, data, len(folders)))
            folder = folders[0]
        else:
            folder = study_folder(data, proto)
        ok, failed = realizations(folder, REGISTERED_N[proto], test)
        ensembles[proto], failures[proto] = ok, failed

    dips = {}  # D(P1, DEM) enters F1 and F4: each (protocol, load) is computed once

    def dip_of(proto, load):
        if (proto, load) not in dips:
            dips[proto, load] = dip_statistic(ensembles[proto], load)
        return dips[proto, load]

    rows = []
    for fid, what, kind, args, sign in FINDINGS:
        if kind == "D":
            stat, se = dip_of(args[0], args[1])
            n = "%d" % len(ensembles[args[0]])
        elif kind == "D-D":
            a, sa = dip_of(args[0], "dem")
            b, sb = dip_of(args[1], "dem")
            stat, se = a - b, math.hypot(sa, sb)
            n = "%d + %d" % (len(ensembles[args[0]]), len(ensembles[args[1]]))
        else:
            a, sa = screening_statistic(ensembles[args[0]])
            b, sb = screening_statistic(ensembles[args[1]])
            stat, se = a - b, math.hypot(sa, sb)
            n = "%d + %d" % (len(ensembles[args[0]]), len(ensembles[args[1]]))
        z = stat / se if se > 0 else math.copysign(math.inf, stat)
        rows.append(dict(id=fid, what=what, stat=stat, se=se, z=z, p=p_two_sided(z), n=n, sign=sign))
    passes, thresholds = holm([r["p"] for r in rows])
    for r, ok, th in zip(rows, passes, thresholds):
        r["threshold"] = th
        r["verdict"] = verdict(r["stat"], r["se"], r["sign"], ok)
        r["detectable"] = Z_POWER * r["se"]
    return rows, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(ROOT, "docs", "data", "confirmatory"))
    ap.add_argument("--test-data", action="store_true", help="folders of other sizes, any n >= 2 (tests)")
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    try:
        rows, failures = analyse(a.data, a.test_data)
    except (SummaryError, KeyError, ValueError, OSError) as e:
        sys.exit("confirmatory_analysis: %s" % e)
    tag = "TEST DATA (not the study) " if a.test_data else ""
    for proto, f in failures.items():
        if f:
            print("%s%s: %d failed realizations replaced: %s" % (tag, proto, len(f),
                                                                  "; ".join("k=%d %s" % x for x in f)))
    if a.markdown:
        print("| finding | statistic | SE | Z | p | Holm threshold | n | verdict |")
        print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        extra = " (smallest detectable effect at 80 %% power: %.3f)" % r["detectable"] if r["verdict"] == "undecided" else ""
        if a.markdown:
            print("| %s %s | %.4f | %.4f | %.2f | %.2g | %.2g | %s | %s%s |" % (
                r["id"], r["what"], r["stat"], r["se"], r["z"], r["p"], r["threshold"], r["n"], r["verdict"], extra))
        else:
            print("%s%s  %-70s  %+.4f +- %.4f  Z = %+.2f  p = %.2g  Holm %.2g  n = %s  -> %s%s" % (
                tag, r["id"], r["what"], r["stat"], r["se"], r["z"], r["p"], r["threshold"], r["n"], r["verdict"],
                extra))


if __name__ == "__main__":
    main()
