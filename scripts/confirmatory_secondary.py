#!/usr/bin/python3
"""Secondary measures of the confirmatory study (docs/confirmatory.md, "Secondary measures"):
reported and labelled as such; they decide nothing.

  scripts/confirmatory_secondary.py [--data docs/data/confirmatory] [--markdown]
  scripts/confirmatory_secondary.py --data DIR --test-data      (test pours, any n >= 2)

Reads the realizations scripts/confirmatory_analysis.py reads (its reading of the files, its
smoothing, coordinates, R_P and shoulder band, and its refusal of the study's folders before
every protocol has its registered n) and prints, standard library only:

piles, each of P1-P4
  D_DEM, D_RW, D_RW - D_DEM  the registration's D by each load, and their difference on the
                             same piles; jackknife over piles (R_P recomputed each time)
  peak over centre (DEM, RW) the earlier measure (analysis::central_dip): 1 - sigma(0) / the
                             maximum of the mean smoothed profile; jackknife
  centre vs ring (DEM, RW)   the earlier measure (scripts/dip_ring.py's defaults): per pile
                             1 - <sigma>(|x| <= 3 d_p) / <sigma>(8 <= |x| <= 18 d_p) of its
                             smoothed profile; mean and SE over piles
  asymmetry (DEM, RW)        the mean of sigma(x) - sigma(-x) over the shoulder band's x > 0,
                             per pile; mean and SE over piles: a noise estimate that costs nothing
  H_P, R_P of the mean       the mean height profile's first bin and its R_P (no error)
  per-pile numbers           H_P, R_P, angle of repose, core packing, coordination (all, and
                             non-rattlers), the RW's stranded fraction: mean and SE over piles
silos, each of S1-S3
  J                          the registration's screening (as F6 computes it); mean and SE
  Janssen lambda, sigma_inf  of the ensemble-mean F(z) (DEM and RW): analysis::fit_janssen's
                             least squares, weighted by the bins' SEs, over the depths every
                             silo has and that lie above the base in every silo (as
                             SiloEnsemble::summary cuts them: mean fill - 2 SD - one bin);
                             errors: jackknife over silos (the fit's own covariance errors,
                             which take the bins as independent, in brackets)
  fill height                mean and SE over silos
every protocol
  cost                       grains poured, CPU s (and core-hours in all), simulated s and
                             steps to rest per realization; the commits that poured them

The contact-angle distribution, listed among the secondary measures, is not in the summaries
(format 1 records no contacts), so this study cannot report it.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import confirmatory_analysis as ca  # noqa: E402 (the registered definitions)
from dip_ring import ring_dip  # noqa: E402 (the centre-against-ring dip)

LOADS = ("dem", "rw")
PILE_FIELDS = (("H_P_over_dp", "H_P / d_p, per pile"), ("R_P_over_dp", "R_P / d_p, per pile"),
               ("angle_of_repose_deg", "angle of repose / deg"), ("core_packing", "core packing fraction"),
               ("coordination", "coordination"), ("coordination_non_rattlers", "coordination, non-rattlers"),
               ("rw_stranded_fraction", "RW stranded fraction"))
DEPTH_COLUMNS = {"dem": "mean_fn_over_TW", "rw": "mean_rw_over_TW"}


# ---------------------------------------------------------------- small statistics

def mean_se(values):
    """Mean and standard error (SD / sqrt n) of the finite values, and their number."""
    v = [x for x in values if math.isfinite(x)]
    n = len(v)
    if n == 0:
        return math.nan, math.nan, 0
    m = sum(v) / n
    se = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1) / n) if n > 1 else math.nan
    return m, se, n


def column_means(rows):
    return [sum(col) / len(rows) for col in zip(*rows)]


# ---------------------------------------------------------------- piles

def peak_over_centre(coords, mean):
    """analysis::central_dip's dip of one mean profile: (peak - centre) / peak."""
    peak = max(mean)
    return (peak - mean[ca.centre_index(coords)]) / peak


def asymmetry(coords, rows, radius):
    """Left-right asymmetry of smoothed profiles: per realization the mean of sigma(x) - sigma(-x)
    over the shoulder band's x > 0 (-x: the coordinate nearest it); the mean over
    realizations and its SE (nan, nan for an empty band)."""
    right = [k for k in ca.shoulder_band(coords, radius) if coords[k] > 0]
    if not right:
        return math.nan, math.nan
    mirror = [min(range(len(coords)), key=lambda j, k=k: abs(coords[j] + coords[k])) for k in right]
    per_pile = [sum(r[k] - r[m] for k, m in zip(right, mirror)) / len(right) for r in rows]
    m, se, _ = mean_se(per_pile)
    return m, se


def pile_measures(piles):
    """[(measure, value, se, n)] of one pile protocol."""
    coords, prof = ca.pile_profiles(piles)
    n = len(piles)
    radius = ca.mean_radius(piles)
    radii = {}

    def radius_of(idx):  # R_P of a leave-one-out ensemble, shared by both loads' D
        key = tuple(idx)
        if key not in radii:
            radii[key] = ca.mean_radius([piles[i] for i in idx])
        return radii[key]

    def dip_of(load):
        return lambda idx: ca.dip(coords, [prof[load][i] for i in idx], radius_of(idx))

    out = []
    for load in LOADS:  # the registration's D, as F1-F5 compute it
        out.append(("D, %s" % load.upper(),) + ca.dip_statistic(piles, load) + (n,))
    out.append(("D_RW - D_DEM (same piles)",) + ca.jackknife(n, lambda idx: dip_of("rw")(idx) - dip_of("dem")(idx))
               + (n,))
    for load in LOADS:
        stat = lambda idx, load=load: peak_over_centre(coords, column_means([prof[load][i] for i in idx]))
        out.append(("peak over centre, %s" % load.upper(),) + ca.jackknife(n, stat) + (n,))
    for load in LOADS:
        out.append(("centre (within 3 d_p of the axis) vs ring 8-18 d_p, %s" % load.upper(),) +
                   mean_se([ring_dip(coords, row) for row in prof[load]]))
    for load in LOADS:
        out.append(("left-right asymmetry, %s (sigma d_p / T_W)" % load.upper(),) +
                   asymmetry(coords, prof[load], radius) + (n,))
    _, height = ca.mean_height(piles)
    out.append(("H_P / d_p of the mean height profile", height[0], math.nan, n))
    out.append(("R_P / d_p of the mean height profile", radius, math.nan, n))
    for field, what in PILE_FIELDS:
        out.append((what,) + mean_se([float(f.get(field, "nan")) for f, _ in piles]))
    return out


# ---------------------------------------------------------------- silos

def depth_rows(silos):
    """The depths (d_p) where every silo has a finite DEM and RW value, in the first silo's
    order, and per load the silos' values there ({"dem": rows, "rw": rows}; a load whose
    column a summary lacks is left out)."""
    per_silo = []
    for _, t in silos:
        d = t["depth"]
        per_silo.append({round(z, 6): {k: d[c][i] for k, c in DEPTH_COLUMNS.items() if c in d}
                         for i, z in enumerate(d["depth_over_dp"])})
    common = sorted(z for z in per_silo[0]
                    if all(z in s and all(math.isfinite(v) for v in s[z].values()) for s in per_silo))
    rows = {}
    if common:
        for k in DEPTH_COLUMNS:
            if all(k in s[common[0]] for s in per_silo):
                rows[k] = [[s[z][k] for z in common] for s in per_silo]
    return common, rows


def fit_janssen(z, y, err=None):
    """analysis::fit_janssen (analysis/janssen.hpp) in Python: sigma(z) = s_inf (1 - exp(-z/lam)),
    s_inf closed-form at each lam, lam from a scan of log lam over [1e-3, 1e3] x max depth
    then golden section; errors from the covariance scaled by the residual per degree of
    freedom. Returns a dict (lam, s_inf, lam_err, s_inf_err, at_bound, points)."""
    pts = [(zi, yi, 1.0 if err is None else 1.0 / (e * e))
           for zi, yi, e in zip(z, y, err if err is not None else [1.0] * len(z))]
    pts = [p for p in pts if all(math.isfinite(v) for v in p) and p[0] >= 0]
    if len(pts) < 3:
        raise ca.SummaryError("a Janssen fit needs at least 3 finite depth bins, got %d" % len(pts))
    deepest = max(p[0] for p in pts)
    if not deepest > 0:
        raise ca.SummaryError("a Janssen fit with every depth 0")

    def at(lam):
        a = b = c = 0.0
        for zi, yi, w in pts:
            f = -math.expm1(-zi / lam)
            a += w * f * f
            b += w * f * yi
            c += w * yi * yi
        return (b / a, c - b * b / a) if a > 0 else (0.0, c)

    lo, hi, scan = math.log(1e-3 * deepest), math.log(1e3 * deepest), 400
    res = [at(math.exp(lo + (hi - lo) * k / scan))[1] for k in range(scan + 1)]
    best = min(range(scan + 1), key=lambda k: res[k])
    a = lo + (hi - lo) * max(0, best - 1) / scan
    b = lo + (hi - lo) * min(scan, best + 1) / scan
    r = (math.sqrt(5.0) - 1) / 2
    x1, x2 = b - r * (b - a), a + r * (b - a)
    f1, f2 = at(math.exp(x1))[1], at(math.exp(x2))[1]
    for _ in range(100):
        if b - a <= 1e-12:
            break
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - r * (b - a)
            f1 = at(math.exp(x1))[1]
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + r * (b - a)
            f2 = at(math.exp(x2))[1]
    lam = math.exp(0.5 * (a + b))
    s_inf, s = at(lam)
    n11 = n12 = n22 = 0.0
    for zi, _, w in pts:
        j1 = -math.expm1(-zi / lam)
        j2 = -s_inf * zi / (lam * lam) * math.exp(-zi / lam)
        n11 += w * j1 * j1
        n12 += w * j1 * j2
        n22 += w * j2 * j2
    s2 = max(s, 0.0) / (len(pts) - 2)
    det = n11 * n22 - n12 * n12
    lam_err = math.sqrt(s2 * n11 / det) if det > 0 else math.nan
    s_inf_err = math.sqrt(s2 * n22 / det) if det > 0 else math.nan
    return dict(lam=lam, s_inf=s_inf, lam_err=lam_err, s_inf_err=s_inf_err, at_bound=best == scan, points=len(pts))


def janssen_fits(silos):
    """{load: (fit of the ensemble mean, jackknife SE of lam, of s_inf)} over the depths
    above the base in every silo."""
    depths, rows = depth_rows(silos)
    fills = [float(f["fill_height_over_dp"]) for f, _ in silos]
    fill, fill_se, n = mean_se(fills)
    fill_sd = fill_se * math.sqrt(n) if n > 1 else 0.0
    deepest = fill - 2 * fill_sd - float(silos[0][0]["depth_bin_over_dp"])
    keep = [k for k, z in enumerate(depths) if z <= deepest]
    z = [depths[k] for k in keep]
    out = {}
    for load, r in rows.items():
        def fit(idx, r=r):
            sub = [[r[i][k] for k in keep] for i in idx]
            m, se, _ = zip(*(mean_se(c) for c in zip(*sub)))
            weighted = all(math.isfinite(e) and e > 0 for e in se)  # as SiloEnsemble::summary
            return fit_janssen(z, m, se if weighted else None)
        fits = {}  # each leave-one-out fit once, for both of its numbers

        def fitted(idx, what):
            key = tuple(idx)
            if key not in fits:
                fits[key] = fit(idx)
            return fits[key][what]
        lam_se = ca.jackknife(len(silos), lambda idx: fitted(idx, "lam"))[1]
        s_inf_se = ca.jackknife(len(silos), lambda idx: fitted(idx, "s_inf"))[1]
        out[load] = (fits[tuple(range(len(silos)))], lam_se, s_inf_se)
    return out, z


def silo_measures(silos):
    n = len(silos)
    m, se = ca.screening_statistic(silos)
    out = [("J (the registration's screening)", m, se, n)]
    fits, z = janssen_fits(silos)
    for load, (f, lam_se, s_inf_se) in fits.items():
        span = "%d bins to %.1f d_p%s" % (f["points"], z[-1], ", at the search bound" if f["at_bound"] else "")
        out.append(("Janssen lambda / d_p, %s" % load.upper(), f["lam"], lam_se, n,
                    "fit's own SE %.3g; %s" % (f["lam_err"], span)))
        out.append(("Janssen sigma_inf (mean F_n / T_W), %s" % load.upper(), f["s_inf"], s_inf_se, n,
                    "fit's own SE %.3g" % f["s_inf_err"]))
    out.append(("fill height / d_p",) + mean_se([float(f["fill_height_over_dp"]) for f, _ in silos]))
    return out


# ---------------------------------------------------------------- cost and provenance

def cost_measures(ensemble):
    """What a realization of the protocol cost and which engine poured it (the results'
    'size, cost' columns): grains, CPU s, simulated time and steps to rest, the commits."""
    f = [fields for fields, _ in ensemble]
    num = lambda key: [float(x.get(key, "nan")) for x in f]  # noqa: E731
    cpu = mean_se(num("cpu_s"))
    commits = {}
    for x in f:
        c = x.get("grainline_commit", "unknown")[:7]
        commits[c] = commits.get(c, 0) + 1
    return [("grains poured per realization",) + mean_se(num("poured")),
            ("CPU s per realization", cpu[0], cpu[1], cpu[2],
             "%.2f core-hours in all" % (sum(v for v in num("cpu_s") if math.isfinite(v)) / 3600)),
            ("simulated s to rest",) + mean_se(num("simulated_s")),
            ("time steps to rest",) + mean_se(num("steps")),
            ("grainline commits that poured them", len(commits), math.nan, len(f),
             ", ".join("%s x%d" % kv for kv in sorted(commits.items())))]


# ---------------------------------------------------------------- report

def measures(ensembles):
    """[(protocol, measure, value, se, n, note)] for every protocol in `ensembles`."""
    rows = []
    for proto in ca.PILES + ca.SILOS:
        if proto in ensembles:
            table = pile_measures if proto in ca.PILES else silo_measures
            for r in table(ensembles[proto]) + cost_measures(ensembles[proto]):
                rows.append((proto,) + r + ("",) * (5 - len(r)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(ca.ROOT, "docs", "data", "confirmatory"))
    ap.add_argument("--test-data", action="store_true", help="folders of other sizes, any n >= 2 (tests)")
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    try:
        rows = measures(ca.load_ensembles(a.data, a.test_data))
    except KeyError as e:
        sys.exit("confirmatory_secondary: a summary lacks the field or table %s" % e)
    except (ca.SummaryError, ValueError, OSError) as e:
        sys.exit("confirmatory_secondary: %s" % e)
    tag = "TEST DATA (not the study) " if a.test_data else ""
    if a.markdown:
        print("| protocol | secondary measure (decides nothing) | value | SE | n | note |")
        print("|---|---|---|---|---|---|")
    for proto, what, value, se, n, note in rows:
        err = "" if not math.isfinite(se) else "%.4g" % se
        if a.markdown:
            print("| %s | %s | %.4g | %s | %d | %s |" % (proto, what, value, err, n, note))
        else:
            print("%s%s  SECONDARY  %-48s  %+.4g%s  n = %d%s" % (tag, proto, what, value, " +- " + err if err else "",
                                                               n, "  (" + note + ")" if note else ""))


if __name__ == "__main__":
    main()
