#!/usr/bin/env python3
"""Paired statistics of the issue-19 studies (docs/speed-accuracy/paired/PROTOCOL.md).

    paired_stats.py DIR [--particles N] [--markdown] [--doc STUDY,...]

Reads DIR/runs_<N>/<setting>_s<seed>.csv (one pile each, benchmarks/study_paired.cpp) and
writes DIR/paired_<N>.csv: for every setting and observable, against its reference, the
paired mean difference, its SE, the unpaired SE, the correlation of the pairs, n, and the
verdict of the protocol (resolved / within tolerance / beyond tolerance / undecided).
Settings that should be exact (IDENTITY: the k-d tree, free flight off, the reference pile
poured again) are checked for equal pile observables instead and written to
DIR/paired_<N>_identity.csv with their cost; one that is not identical on every seed is
also judged with the criterion (PROTOCOL.md, amendment of 2026-12-17).
Prints the same as a table. Standard library only (plot_studies.py draws the charts).
"""
import csv
import glob
import math
import os
import re
import sys

SCALARS = [  # (column, tolerance, label)
    ("phi_r_deg", 0.5, "phi_r (deg)"),
    ("H_P_dp", 0.25, "H_P (d_p)"),
    ("R_P_dp", 1.0, "R_P (d_p)"),
    ("core_packing", 0.005, "core packing"),
    ("coordination", 0.05, "coordination"),
    ("coordination_nr", 0.05, "coordination (non-rattlers)"),
    ("fabric_anisotropy", 0.01, "fabric anisotropy"),
    ("fabric_angle_deg", 5.0, "fabric angle (deg)"),
    ("r_tilt_deg", 0.5, "R tilt (deg)"),
    ("rw_stranded_fraction", 0.005, "RW stranded weight"),
]
PROFILES = [("profile_dem", 0.05, "base stress, DEM"), ("profile_rw", 0.05, "base stress, exact RW")]
TIMESTEP_REF, STIFF_REF = "vv_N200", "vv_N50"
TIMESTEP = ["vv_N100", "vv_N50", "vv_N20", "vv_N10", "vv_N5", "euler_N50", "gear_N100", "gear_N50", "gear_N25",
            "gear_N20"]
STIFF = ["k1e4", "k1e6", "mu0.25", "mu0.75", "hertz1e6"]
# Sections 4-5 (amendment of 2026-12-17): against vv_N50 (primary; run before free flight
# existed, i.e. with the skin rule) and against sleep_off (today's defaults, same engine).
NOW_REF = "sleep_off"
SLEEP = ["sleep_off", "sleep_default", "sleep_loose", "sleep_vloose"]
NEIGHBOR = ["skin0.025", "skin0.05", "sleep_off", "skin0.2", "skin0.4", "sort0"]
# Hertz against linear (amendments of 14:25, 14:27 and 14:53): k_n = 2e6 and the paper's 1e6 with the
# overlap guard at 0.8 in the protocol's scene, and the paper's 1e6 with the source at 15 d_p
# against the linear default in that lowered scene; the drop height's effect as context.
HERTZ = ["hertz2e6", "hertz1e6_guard80", "hertz2e6_e", "hertz1e6_e_guard80"]
LOW_REF, HERTZ_LOW = "vv_N50_low", ["hertz1e6_low"]
# The chooser's input (amendment of 14:25, item 3): the linear sets against the stiffest.
STIFFEST = "k1e6"
LINEAR_SETS = [("hooke 1e4", "k1e4", 1e4, 864.0), ("hooke 1e5", STIFF_REF, 1e5, 2750.0),
               ("hooke 1e6", STIFFEST, 1e6, 8698.0)]
# (study, reference, settings): every measured comparison, in the order of the tables.
GROUPS = [("timestep", TIMESTEP_REF, TIMESTEP), ("stiffness", STIFF_REF, STIFF), ("hertz", STIFF_REF, HERTZ),
          ("hertz_low", LOW_REF, HERTZ_LOW), ("drop_height", STIFF_REF, [LOW_REF]),
          ("stiffness_vs_stiffest", STIFFEST, [STIFF_REF, "k1e4"]), ("sleep", STIFF_REF, SLEEP),
          ("neighbor", STIFF_REF, NEIGHBOR), ("sleep_vs_now", NOW_REF, SLEEP[1:]),
          ("neighbor_vs_now", NOW_REF, [x for x in NEIGHBOR if x != NOW_REF])]
# (study, setting, the run it should equal bit for bit): compared column by column.
IDENTITY = [("neighbor", "kd0.1", STIFF_REF), ("neighbor", "ffoff0.1", STIFF_REF), ("neighbor", "kd0.1", "ffoff0.1"),
            ("neighbor", "kd0.1_sort0", "sort0"), ("neighbor", "ffoff0.1_sort0", "sort0"),
            ("sleep", "sleep_off", STIFF_REF)]
IDENTITY.append(("analysis", "analysis_pile", NOW_REF))
IDENTITY.append(("walks", "walks_pile", NOW_REF))
# Walks per particle of the Monte Carlo RW (amendment of 14:33): one file per seed, a row per
# RW^i, each the MC error against the exact RW on the same network. (column, tolerance, label)
WALKS_FILE = re.compile(r"walks_s\d+\.csv")
WALKS_OBS = [("profile_err", 0.05, "base-stress profile vs exact RW"), ("stranded_err", 0.005, "stranded weight vs exact")]
# The analysis knobs (amendment of 11:58): one file per seed, a row per setting, all on the
# same pile. (column, tolerance, label); settings against their reference.
ANALYSIS_FILE = re.compile(r"analysis_s\d+\.csv")
ANALYSIS_OBS = [("tilt_deg", 0.5, "contact-line tilt (deg)"), ("drift_dp", 0.25, "outward drift of the end (d_p)"),
                ("length_dp", 0.5, "line length (d_p)"), ("reach_fraction", 0.05, "lines reaching the base")]
ANALYSIS_GROUPS = [("analysis_step", "rk4_h0.05", ["rk4_h0.1", "rk4_h0.2", "rk4_h0.5", "rk4_h1", "rk2_h0.2",
                                                  "euler_h0.2"]),
                   ("analysis_cell", "cell1", ["cell0.5", "cell2", "cell3.5"])]
# Columns that may differ between identical piles: the name, the cost and the rebuild count
# (free flight and the skin rule rebuild at different steps).
NOT_COMPARED = {"setting", "cpu_s", "rebuilds", "rest_cpu_s", "asleep"}


def load(dirname):
    runs = {}
    for path in glob.glob(os.path.join(dirname, "*_s*.csv")):
        if ANALYSIS_FILE.fullmatch(os.path.basename(path)) or WALKS_FILE.fullmatch(os.path.basename(path)):
            continue  # the analysis and walks studies' rows (load_analysis, walks_stats)
        with open(path) as f:
            rows = list(csv.DictReader(f))
        if not rows:
            continue
        r = rows[0]
        runs.setdefault(r["setting"], {})[int(r["seed"])] = r
    return runs


def ok(r):
    return r is not None and r["ok"] == "1"


def mean(xs):
    return sum(xs) / len(xs)


def sd(xs):
    if len(xs) < 2:
        return float("nan")
    m = mean(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def corr(a, b):
    if len(a) < 3:
        return float("nan")
    ma, mb = mean(a), mean(b)
    sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    saa = sum((x - ma) ** 2 for x in a)
    sbb = sum((y - mb) ** 2 for y in b)
    return sab / math.sqrt(saa * sbb) if saa > 0 and sbb > 0 else float("nan")


MIN_PAIRS = 6  # below this the SE itself is too uncertain for a verdict (protocol amendment)


def verdict(delta, se, tol, n=MIN_PAIRS):
    if not math.isfinite(se) or n < MIN_PAIRS:
        return "undecided"
    v = []
    if abs(delta) >= 3 * se and se > 0:
        v.append("resolved")
    if abs(delta) + 2 * se <= tol:
        v.append("within")
    elif abs(delta) - 2 * se > tol:
        v.append("beyond")
    if not any(x in v for x in ("within", "beyond")):
        v.append("undecided")
    return "+".join(v)


def seeds_needed(n, delta, se, tol):
    if abs(delta) >= tol or not math.isfinite(se) or n < 2:
        return float("nan")
    return n * (2 * se / (tol - abs(delta))) ** 2


def vec(r, col):
    return [float(x) for x in r[col].split()]


def profile_distance(pairs, col):
    """Relative L2 norm of the mean paired difference profile |mean(d)| / |mean p_R| (biased up
    by the noise: a conservative estimate), its jackknife SE, the noise-only expectation
    sqrt(sum var(d)/n) / |mean p_R| (the "floor"), and the debiased distance."""
    A = [vec(a, col) for a, _ in pairs]
    R = [vec(b, col) for _, b in pairs]
    n = len(pairs)
    nan = float("nan")
    if n < 2:
        return nan, nan, nan, nan
    K = min(min(len(x) for x in A), min(len(x) for x in R))

    def dist(idx):
        m = len(idx)
        num = noise = den = 0.0
        for k in range(K):
            ds = [A[i][k] - R[i][k] for i in idx]
            rs = [R[i][k] for i in idx]
            if any(not math.isfinite(x) for x in ds + rs):
                continue
            md = sum(ds) / m
            var = sum((x - md) ** 2 for x in ds) / (m - 1) if m > 1 else 0.0
            num += md * md
            noise += var / m
            den += (sum(rs) / m) ** 2
        if den <= 0:
            return nan, nan, nan
        return math.sqrt(num / den), math.sqrt(noise / den), math.sqrt(max(0.0, num - noise) / den)

    raw, floor, debiased = dist(list(range(n)))
    if n < 3:
        return raw, nan, floor, debiased
    jk = [dist([j for j in range(n) if j != i])[0] for i in range(n)]
    mj = mean(jk)
    se = math.sqrt((n - 1) / n * sum((x - mj) ** 2 for x in jk))
    return raw, se, floor, debiased


def load_analysis(dirname):
    """{setting: {seed: row}} from DIR/analysis_s<seed>.csv."""
    out = {}
    for path in glob.glob(os.path.join(dirname, "analysis_s*.csv")):
        if not ANALYSIS_FILE.fullmatch(os.path.basename(path)):
            continue
        with open(path) as f:
            for r in csv.DictReader(f):
                out.setdefault(r["setting"], {})[int(r["seed"])] = r
    return out


def compare_analysis(an, study, setting, ref):
    A, R = an.get(setting, {}), an.get(ref, {})
    seeds = sorted(s for s in A if s in R)
    cpu = [fnum(A[s], "cpu_s") for s in seeds]
    cpu_r = [fnum(R[s], "cpu_s") for s in seeds]
    out = []
    for col, tol, label in ANALYSIS_OBS:
        keep = [(fnum(A[s], col), fnum(R[s], col)) for s in seeds]
        keep = [(x, y) for x, y in keep if math.isfinite(x) and math.isfinite(y)]
        d = [x - y for x, y in keep]
        n = len(d)
        delta = mean(d) if n else float("nan")
        se = sd(d) / math.sqrt(n) if n > 1 else float("nan")
        out.append(dict(study=study, setting=setting, reference=ref, observable=col, label=label, n=n,
                        seeds=len(seeds), cpu_s=mean(cpu) if cpu else float("nan"),
                        cpu_s_ref=mean(cpu_r) if cpu_r else float("nan"),
                        lines=mean_of([A[s] for s in seeds], "lines"), used=mean_of([A[s] for s in seeds], "used"),
                        tolerance=tol, ref_mean=mean([y for _, y in keep]) if n else float("nan"), delta=delta, se=se,
                        verdict=verdict(delta, se, tol, n), seeds_needed=seeds_needed(n, delta, se, tol)))
    return out


def fnum(r, col):
    try:
        return float(r.get(col) or "nan")
    except ValueError:
        return float("nan")


def mean_of(rs, col):
    xs = [fnum(r, col) for r in rs]
    xs = [x for x in xs if math.isfinite(x)]
    return mean(xs) if xs else float("nan")


def cpu_ratio(runs, setting, against=None, col="cpu_s"):
    """Paired cost: mean over seeds of CPU(setting) / CPU(against) (default: today's defaults,
    run in the same session), and its SE."""
    A, B = runs.get(setting, {}), runs.get(against or NOW_REF, {})
    q = [fnum(A[s], col) / fnum(B[s], col) for s in sorted(A) if s in B and ok(A[s]) and ok(B[s])]
    q = [x for x in q if math.isfinite(x)]
    return (mean(q) if q else float("nan")), (sd(q) / math.sqrt(len(q)) if len(q) > 1 else float("nan"))


def identity(runs, setting, other):
    """Seeds where `setting` and `other` both ran, and on how many every pile column is equal."""
    A, B = runs.get(setting, {}), runs.get(other, {})
    seeds = sorted(s for s in A if s in B)
    same, first_diff = 0, ""
    for s in seeds:
        a, b = A[s], B[s]
        diff = [k for k in b if k in a and k not in NOT_COMPARED and a[k] != b[k]]
        if not diff:
            same += 1
        elif not first_diff:
            first_diff = "seed %d: %s" % (s, " ".join(diff[:4]))
    ratio, ratio_se = cpu_ratio(runs, setting)
    return dict(setting=setting, against=other, seeds=len(seeds), identical=same, first_difference=first_diff,
                cpu_ratio_now=ratio, cpu_ratio_now_se=ratio_se,
                cpu_s=mean_of([A[s] for s in seeds], "cpu_s"), cpu_s_against=mean_of([B[s] for s in seeds], "cpu_s"),
                rebuilds=mean_of([A[s] for s in seeds], "rebuilds"),
                rebuilds_against=mean_of([B[s] for s in seeds], "rebuilds"))


def compare(runs, setting, ref, study=""):
    A, R = runs.get(setting, {}), runs.get(ref, {})
    seeds = sorted(s for s in A if s in R)
    pairs = [(A[s], R[s]) for s in seeds if ok(A[s]) and ok(R[s])]
    failed = sum(1 for s in seeds if not ok(A[s]))
    first_error = next((A[s]["error"] for s in seeds if not ok(A[s])), "")
    same_seq = sum(1 for a, b in pairs if a["radius_fingerprint"] == b["radius_fingerprint"])
    out = []
    cpu_a = [float(A[s]["cpu_s"]) for s in seeds if ok(A[s])]
    cpu_r = [float(R[s]["cpu_s"]) for s in seeds if ok(R[s])]
    ok_a = [A[s] for s in seeds if ok(A[s])]
    now = runs.get(NOW_REF, {})
    ratio, ratio_se = cpu_ratio(runs, setting) if NOW_REF in runs else (float("nan"), float("nan"))
    rest, rest_se = cpu_ratio(runs, setting, col="rest_cpu_s") if NOW_REF in runs else (float("nan"), float("nan"))
    base = dict(study=study, setting=setting, cpu_ratio_now=ratio, cpu_ratio_now_se=ratio_se,
                rest_ratio_now=rest, rest_ratio_now_se=rest_se, reference=ref, n=len(pairs), failed=failed, same_sequence=same_seq,
                cpu_s=mean(cpu_a) if cpu_a else float("nan"), cpu_s_ref=mean(cpu_r) if cpu_r else float("nan"),
                rebuilds=mean_of(ok_a, "rebuilds"), rest_cpu_s=mean_of(ok_a, "rest_cpu_s"),
                rest_cpu_s_off=mean_of([now[s] for s in seeds if s in now and ok(now[s])], "rest_cpu_s"),
                asleep_fraction=mean_of(ok_a, "asleep") / mean_of(ok_a, "particles") if ok_a else float("nan"),
                first_error=first_error[:200])
    def value(r, col):
        v = float(r[col]) if r[col] != "" else float("nan")
        if col == "fabric_angle_deg":  # principal direction, as its tilt from the vertical in [-90, 90)
            v = (v % 180.0) - 90.0
        return v

    for col, tol, label in SCALARS:
        a = [value(x, col) for x, _ in pairs]
        b = [value(y, col) for _, y in pairs]
        keep = [(x, y) for x, y in zip(a, b) if math.isfinite(x) and math.isfinite(y)]
        a = [x for x, _ in keep]
        b = [y for _, y in keep]
        d = [x - y for x, y in keep]
        n = len(d)
        delta = mean(d) if n else float("nan")
        se = sd(d) / math.sqrt(n) if n > 1 else float("nan")
        se_unpaired = math.sqrt(sd(a) ** 2 + sd(b) ** 2) / math.sqrt(n) if n > 1 else float("nan")
        out.append(dict(base, observable=col, label=label, tolerance=tol, ref_mean=mean(b) if n else float("nan"),
                        delta=delta, se=se, se_unpaired=se_unpaired, correlation=corr(a, b),
                        verdict=verdict(delta, se, tol, n), seeds_needed=seeds_needed(n, delta, se, tol)))
    for col, tol, label in PROFILES:
        raw, se, floor, debiased = profile_distance(pairs, col)
        n = len(pairs)
        if n < MIN_PAIRS or not math.isfinite(se):
            v = "undecided"
        else:
            v = []
            if raw >= 3 * floor:
                v.append("resolved")
            if raw + 2 * se <= tol:
                v.append("within")
            elif debiased - 2 * se > tol:
                v.append("beyond")
            else:
                v.append("undecided")
            v = "+".join(v)
        out.append(dict(base, observable=col, label=label + " (floor %.3g)" % floor, tolerance=tol,
                        ref_mean=float("nan"), delta=raw, se=se, se_unpaired=floor, correlation=float("nan"),
                        verdict=v, seeds_needed=seeds_needed(n, raw, se, tol)))
    return out


def walks_stats(dirname, path):
    """Per RW^i: the mean MC error over the piles +- SE, the criterion, the CPU (PROTOCOL.md,
    amendment of 14:33). Written to `path`; returns the rows."""
    by = {}
    for p in glob.glob(os.path.join(dirname, "walks_s*.csv")):
        if not WALKS_FILE.fullmatch(os.path.basename(p)):
            continue
        with open(p) as f:
            for r in csv.DictReader(f):
                by.setdefault(int(r["walks_per_source"]), []).append(r)
    out = []
    for w in sorted(by):
        rs = by[w]
        for col, tol, label in WALKS_OBS:
            xs = [fnum(r, col) for r in rs]
            xs = [x for x in xs if math.isfinite(x)]
            n = len(xs)
            m = mean(xs) if n else float("nan")
            se = sd(xs) / math.sqrt(n) if n > 1 else float("nan")
            out.append(dict(setting="mc_w%d" % w, walks_per_source=w, observable=col, label=label, n=n,
                            cpu_s=mean_of(rs, "cpu_s"), exact_cpu_s=mean_of(rs, "exact_cpu_s"), tolerance=tol,
                            delta=m, se=se, verdict=verdict(m, se, tol, n), seeds_needed=seeds_needed(n, m, se, tol)))
    cols = ["setting", "walks_per_source", "observable", "n", "cpu_s", "exact_cpu_s", "tolerance", "delta", "se", "verdict",
            "seeds_needed"]
    with open(path, "w", newline="") as f:
        w_ = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w_.writeheader()
        for r in out:
            w_.writerow(r)
    for r in out:
        print("  [walks] RW^i %4d  %-34s n %2d  mean %+10.4g  SE %9.3g  tol %-6g %-18s MC %.3g ms (exact %.3g ms)" % (
            r["walks_per_source"], r["label"], r["n"], r["delta"], r["se"], r["tolerance"], r["verdict"],
            1e3 * r["cpu_s"], 1e3 * r["exact_cpu_s"]))
    print("wrote", path)
    return out


def paired_bound(r):
    """(|delta| + 2 SE) / tol: the ~97.5 % bound on the deviation in units of its tolerance
    (<= 1: within tolerance). Profiles: delta is the raw distance, as the criterion's "within"."""
    return (abs(r["delta"]) + 2 * r["se"]) / r["tolerance"]


def stiffness_deviation(rows, runs, path):
    """The deviation fed to contact::choose_stiffness (PROTOCOL.md, amendment of 14:25, item 3):
    per linear set, the largest paired bound over the criterion's observables against the
    stiffest set (0 for the stiffest itself). A set with a failed pile or < 6 pairs is no
    candidate. Written to `path`; benchmarks/study_stiffness --paired reads it."""
    out = []
    for name, setting, kn, gamma_n in LINEAR_SETS:
        if setting == STIFFEST:
            n = sum(1 for r in runs.get(setting, {}).values() if ok(r))
            failed = sum(1 for r in runs.get(setting, {}).values() if not ok(r))
            out.append(dict(set=name, setting=setting, kn=kn, gamma_n=gamma_n, reference=STIFFEST, n=n,
                            failed=failed, candidate=int(failed == 0 and n >= MIN_PAIRS), deviation=0.0,
                            worst_observable="(reference)", worst_delta=0.0, worst_se=0.0, worst_tolerance=float("nan")))
            continue
        sel = [r for r in rows if r["study"] == "stiffness_vs_stiffest" and r["setting"] == setting]
        if not sel:
            continue
        good = [r for r in sel if math.isfinite(r["delta"]) and math.isfinite(r["se"])]
        worst = max(good, key=paired_bound) if good else None
        n, failed = sel[0]["n"], sel[0]["failed"]
        out.append(dict(set=name, setting=setting, kn=kn, gamma_n=gamma_n, reference=STIFFEST, n=n, failed=failed,
                        candidate=int(failed == 0 and n >= MIN_PAIRS and worst is not None),
                        deviation=paired_bound(worst) if worst else float("nan"),
                        worst_observable=worst["observable"] if worst else "", worst_delta=worst["delta"] if worst else float("nan"),
                        worst_se=worst["se"] if worst else float("nan"),
                        worst_tolerance=worst["tolerance"] if worst else float("nan")))
    cols = ["set", "setting", "kn", "gamma_n", "reference", "n", "failed", "candidate", "deviation", "worst_observable",
            "worst_delta", "worst_se", "worst_tolerance"]
    with open(path, "w", newline="") as f:
        f.write("# deviation = max over the criterion's observables of (|paired delta| + 2 SE) / tolerance against %s "
                "(scripts/paired_stats.py; PROTOCOL.md amendment of 2026-12-17 14:25, item 3)\n" % STIFFEST)
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in out:
            w.writerow(r)
    print("\n== deviation fed to contact::choose_stiffness (bound in tolerance units, against %s):" % STIFFEST)
    for r in out:
        print("  %-10s n %2d (failed %d) deviation %6.3g  worst %s (%+.3g +- %.3g, tol %g)" % (
            r["set"], r["n"], r["failed"], r["deviation"], r["worst_observable"], r["worst_delta"], r["worst_se"],
            r["worst_tolerance"]))
    print("wrote", path)


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    d = args[0]
    particles = args[args.index("--particles") + 1] if "--particles" in args else "600"
    runs = load(os.path.join(d, "runs_" + particles))
    rows = []
    ident = [dict(identity(runs, a, b), study=st) for st, a, b in IDENTITY if a in runs and b in runs]
    for study, ref, settings in GROUPS:
        for s in settings:
            if s in runs and ref in runs:
                rows += compare(runs, s, ref, study)
    # An identity setting that is not identical on every seed is judged like any other.
    judged = {(r["setting"], r["reference"]) for r in rows}
    for r in ident:
        key = (r["setting"], r["against"])
        if r["identical"] < r["seeds"] and key not in judged and r["against"] in (STIFF_REF, NOW_REF):
            judged.add(key)
            rows += compare(runs, r["setting"], r["against"], r["study"])
    an = load_analysis(os.path.join(d, "runs_" + particles))
    if an:
        arows = []
        for study, ref, settings in ANALYSIS_GROUPS:
            for s in settings:
                if s in an and ref in an:
                    arows += compare_analysis(an, study, s, ref)
        apath = os.path.join(d, "paired_%s_analysis.csv" % particles)
        acols = ["study", "setting", "reference", "observable", "label", "n", "seeds", "cpu_s", "cpu_s_ref", "lines", "used",
                 "tolerance", "ref_mean", "delta", "se", "verdict", "seeds_needed"]
        with open(apath, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=acols, extrasaction="ignore")
            w.writeheader()
            for r in arows:
                w.writerow(r)
        last = None
        for r in arows:
            if r["setting"] != last:
                last = r["setting"]
                print("\n== [%s] %s vs %s: %d piles, analysis CPU %.3g ms/pile (ref %.3g), %.0f lines (%.0f used)" % (
                    r["study"], r["setting"], r["reference"], r["seeds"], 1e3 * r["cpu_s"], 1e3 * r["cpu_s_ref"],
                    r["lines"], r["used"]))
            print("  %-32s n %2d  delta %+10.4g  SE %9.3g  tol %-5g %s" % (r["label"], r["n"], r["delta"], r["se"],
                                                                          r["tolerance"], r["verdict"]))
        print("wrote", apath)
    cols = ["study", "setting", "reference", "observable", "n", "failed", "same_sequence", "cpu_s", "cpu_s_ref",
            "cpu_ratio_now", "cpu_ratio_now_se", "rebuilds", "rest_cpu_s", "rest_cpu_s_off", "rest_ratio_now",
            "rest_ratio_now_se", "asleep_fraction", "tolerance", "ref_mean", "delta", "se",
            "se_unpaired", "correlation", "verdict", "seeds_needed", "first_error"]
    path = os.path.join(d, "paired_%s.csv" % particles)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    if ident:
        ipath = os.path.join(d, "paired_%s_identity.csv" % particles)
        icols = ["study", "setting", "against", "seeds", "identical", "cpu_s", "cpu_s_against", "cpu_ratio_now",
                 "cpu_ratio_now_se", "rebuilds",
                 "rebuilds_against", "first_difference"]
        with open(ipath, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=icols, extrasaction="ignore")
            w.writeheader()
            for r in ident:
                w.writerow(r)
        print("== identity checks (every pile column but the name, CPU and rebuilds):")
        for r in ident:
            print("  %-15s = %-9s identical on %2d of %2d seeds; CPU %.2f s/pile (%.2f; %.3f +- %.3f x %s), "
                  "rebuilds %.0f (%.0f)%s" % (
                r["setting"], r["against"], r["identical"], r["seeds"], r["cpu_s"], r["cpu_s_against"],
                r["cpu_ratio_now"], r["cpu_ratio_now_se"], NOW_REF, r["rebuilds"],
                r["rebuilds_against"], ("; first difference " + r["first_difference"]) if r["first_difference"] else ""))
        print("wrote", ipath)
    last = None
    for r in rows:
        if (r["study"], r["setting"]) != last:
            last = (r["study"], r["setting"])
            extra = ""
            if math.isfinite(r["cpu_ratio_now"]) and r["setting"] != NOW_REF:
                extra += ", CPU %.3f +- %.3f x %s" % (r["cpu_ratio_now"], r["cpu_ratio_now_se"], NOW_REF)
            if math.isfinite(r["rebuilds"]):
                extra += ", rebuilds %.0f" % r["rebuilds"]
            if math.isfinite(r["rest_cpu_s"]):
                extra += ", rest phase %.2f CPU s (sleep off %.2f; %.3f +- %.3f x), %.0f %% asleep" % (
                    r["rest_cpu_s"], r["rest_cpu_s_off"], r["rest_ratio_now"], r["rest_ratio_now_se"],
                    100 * r["asleep_fraction"])
            print("\n== [%s] %s vs %s: n = %d pairs (%d failed), same sequence %d, CPU %.2f s/pile (ref %.2f)%s%s" % (
                r["study"], r["setting"], r["reference"], r["n"], r["failed"], r["same_sequence"], r["cpu_s"],
                r["cpu_s_ref"], extra,
                ("; first failure: " + r["first_error"][:120]) if r["failed"] else ""))
        print("  %-28s delta %+10.4g  SE %9.3g  (unpaired %9.3g)  rho %5.2f  tol %-6g %s" % (
            r["label"], r["delta"], r["se"], r["se_unpaired"], r["correlation"], r["tolerance"], r["verdict"]))
    print("\nwrote", path)
    if STIFFEST in runs:
        stiffness_deviation(rows, runs, os.path.join(d, "stiffness_deviation.csv"))
    if glob.glob(os.path.join(d, "runs_" + particles, "walks_s*.csv")):
        print("\n== walks per particle of the Monte Carlo RW (error against the exact RW, same networks):")
        walks_stats(os.path.join(d, "runs_" + particles), os.path.join(d, "paired_%s_walks.csv" % particles))
    if "--markdown" in args:
        markdown(rows, os.path.join(d, "paired_%s.md" % particles))
    if "--doc" in args:  # the docs' table of these studies (comma-separated), e.g. --doc stiffness,hertz
        print()
        doc_table(rows, args[args.index("--doc") + 1].split(","))


DOC_OBS = ["phi_r_deg", "H_P_dp", "core_packing", "coordination", "fabric_anisotropy", "r_tilt_deg",
           "rw_stranded_fraction", "profile_dem", "profile_rw"]


def doc_table(rows, studies):
    """The table of docs/speed-accuracy.md for `studies`: a row per setting, Δ ± SE and the
    verdict (✓ within, ✗ beyond, ? undecided, R resolved at >= 3 SE)."""
    sym = {"within": "✓", "beyond": "✗", "undecided": "?", "resolved": "R"}
    print("| setting | against | n (failed) | CPU s/pile | " + " | ".join(DOC_OBS) + " |")
    print("|---" * (len(DOC_OBS) + 4) + "|")
    seen = []
    for r in rows:
        if r["study"] in studies and (r["study"], r["setting"]) not in seen:
            seen.append((r["study"], r["setting"]))
    for st, setting in seen:
        sel = {r["observable"]: r for r in rows if r["study"] == st and r["setting"] == setting}
        h = sel["phi_r_deg"]
        cells = []
        for o in DOC_OBS:
            r = sel.get(o)
            if r is None or r["n"] == 0 or not math.isfinite(r["delta"]):
                cells.append("—")
                continue
            v = r["verdict"].split("+")
            mark = "".join(sym[x] for x in v if x != "resolved") + ("R" if "resolved" in v else "")
            cells.append("%s ± %s %s" % (fmt(r["delta"], 2), fmt(r["se"], 2), mark))
        print("| %s | %s | %d (%d) | %s | %s |" % (setting, h["reference"], h["n"], h["failed"], fmt(h["cpu_s"]),
                                                 " | ".join(cells)))
    scal = [o for o in DOC_OBS if not o.startswith("profile")]
    print("\n| setting (ρ of the pairs) | " + " | ".join(scal) + " |")
    print("|---" * (len(scal) + 1) + "|")
    for st, setting in seen:
        sel = {r["observable"]: r for r in rows if r["study"] == st and r["setting"] == setting}
        print("| %s | %s |" % (setting, " | ".join(fmt(sel[o]["correlation"], 2) for o in scal)))


def fmt(x, digits=3):
    return "—" if not math.isfinite(x) else ("%.*g" % (digits, x))


def markdown(rows, path):
    """One table per reference: a column per setting, a row per observable (delta +- SE, rho, verdict)."""
    short = {"resolved": "R", "within": "ok", "beyond": "**X**", "undecided": "?"}
    with open(path, "w") as f:
        for study, ref, _ in GROUPS:
            sel = [r for r in rows if r["study"] == study]
            if not sel:
                continue
            settings = []
            for r in sel:
                if r["setting"] not in settings:
                    settings.append(r["setting"])
            f.write("\n### %s\n\nAgainst `%s`. Cell: paired Δ ± SE (ρ), verdict (ok = within tolerance, **X** = beyond it, "
                    "? = undecided, R = resolved at ≥ 3 SE).\n\n" % (study, ref))
            f.write("| observable (tolerance) | " + " | ".join(settings) + " |\n")
            f.write("|---" * (len(settings) + 1) + "|\n")
            head = {r["setting"]: r for r in sel if r["observable"] == "phi_r_deg"}
            f.write("| pairs n (failed) | " + " | ".join(
                "%d (%d)" % (head[s]["n"], head[s]["failed"]) for s in settings) + " |\n")
            f.write("| CPU s per pile (reference) | " + " | ".join(
                "%s (%s)" % (fmt(head[s]["cpu_s"]), fmt(head[s]["cpu_s_ref"])) for s in settings) + " |\n")
            obs = []
            for r in sel:
                if r["observable"] not in obs:
                    obs.append(r["observable"])
            for o in obs:
                cells = []
                tol = None
                for s in settings:
                    r = next((x for x in sel if x["setting"] == s and x["observable"] == o), None)
                    if r is None or r["n"] == 0:
                        cells.append("—")
                        continue
                    tol = r["tolerance"]
                    v = "+".join(short[x] for x in r["verdict"].split("+"))
                    rho = "" if not math.isfinite(r["correlation"]) else " (%.2f)" % r["correlation"]
                    cells.append("%s ± %s%s %s" % (fmt(r["delta"], 2), fmt(r["se"], 2), rho, v))
                label = next(x["label"] for x in sel if x["observable"] == o) if False else o
                f.write("| %s (%s) | " % (o, fmt(tol) if tol is not None else "") + " | ".join(cells) + " |\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
