#!/usr/bin/env python3
"""scripts/confirmatory_secondary.py against known answers, on synthetic summaries.

Each check says what it computes independently and with what tolerance:
- Piles whose base stress is s(u) = A + B u^2 - C u^4 + E u (u = x - com_x, com_x = 0.3 d_p)
  on a unit-spaced base x = -40 .. 40. The 7-grain running mean of it is, exactly, away
  from the ends (|x| <= 37): g(u) = A + B (u^2 + 4) - C (u^4 + 24 u^2 + 28) + E u, and the
  coordinate c takes the value at u = c - 0.3. The mean profile of any subset of piles is g
  with the subset's mean coefficients, so D, the peak over centre (peak of g over the
  interior: the ends are far below it), the centre-against-ring dip, the asymmetry and
  their jackknife / SE follow from g alone, computed here without the script's smoothing.
  R_P of the height profile 20 - d/2 is 37.5 d_p (band |c| = 7 .. 12). Tolerance 1e-10
  (rounding of sums of ~100 terms of size ~2000 after dividing ratios).
- Silos with F_k(z) = c_k S (1 - exp(-z / lam)) (RW: its own lam): the ensemble mean is an
  exact Janssen profile, so the fit returns lam and S mean(c) whatever the weights; every
  leave-one-out fit returns lam (jackknife SE ~ 0), and sigma_inf's jackknife is the SE of
  the mean of c_k times S. Bins below the cut (mean fill - 2 SD - one bin) hold a different
  profile: a fit that used them would miss lam. Tolerance 1e-6 relative: the golden-section
  search ends on a residual flat to second order, so lam is resolved to ~sqrt(eps).
- The fit alone: a linear profile (no saturation) ends at the search bound.
- Refusal of the study's folders before the registered n; the TEST DATA tag.
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "confirmatory_secondary.py")
sys.path.insert(0, os.path.dirname(SCRIPT))
sys.path.insert(0, HERE)
from summary_fixtures import write, mean, se, jackknife  # noqa: E402
import confirmatory_analysis as ca  # noqa: E402
import confirmatory_secondary as cs  # noqa: E402

COM, TW, A, C = 0.3, 2.0, 2000.0, 5e-4
TOL = 1e-10


def s_raw(u, b, e):
    return A + b * u * u - C * u ** 4 + e * u


def g(u, b, e):
    """The 7-grain running mean of s_raw on a unit lattice, exactly."""
    return A + b * (u * u + 4) - C * (u ** 4 + 24 * u * u + 28) + e * u


def pile(path, k, dem, rw, extra):
    fields = dict(k=k, status="ok", T_W_N=TW, com_x_over_dp=COM, **extra)
    base = [(x, 0.5, s_raw(x - COM, *dem), s_raw(x - COM, *rw)) for x in range(-40, 41)]
    height = [(d + 0.5, 20 - 0.5 * (d + 0.5)) for d in range(0, 45)]
    write(path, fields, {"base": (["x_over_dp", "radius_over_dp", "dem_load_N", "rw_load_N"], base),
                         "height": (["distance_over_dp", "height_over_dp"], height)})


def janssen(z, lam):
    return -math.expm1(-z / lam)


def silo(path, k, c, fill, lam_dem=45.0, lam_rw=30.0, s=0.8, cut=None):
    depth = []
    for i in range(60):
        z = 2.5 + 5 * i
        f_dem, f_rw = c * s * janssen(z, lam_dem), c * 0.5 * s * janssen(z, lam_rw)
        if cut is not None and z > cut:  # near the base: another profile, which the cut must drop
            f_dem, f_rw = 3 * f_dem, 0.2 * f_rw
        depth.append((z, 10, f_dem, f_rw, 0, 0))
    write(path, dict(k=k, status="ok", T_W_N=TW, com_x_over_dp=0, fill_height_over_dp=fill, depth_bin_over_dp=5),
          {"depth": (["depth_over_dp", "contacts", "mean_fn_over_TW", "mean_rw_over_TW", "wall_load_dem_over_TW",
                      "wall_load_rw_over_TW"], depth)})


INTERIOR = range(-37, 38)


def mean_coeffs(coeffs):
    return mean([b for b, _ in coeffs]), mean([e for _, e in coeffs])


def closed_d(coeffs):
    b, e = mean_coeffs(coeffs)
    band = [c for c in INTERIOR if 7 <= abs(c) <= 12.5]
    return 1 - g(-COM, b, e) / mean([g(c - COM, b, e) for c in band])


def closed_peak(coeffs):
    b, e = mean_coeffs(coeffs)
    peak = max(g(c - COM, b, e) for c in INTERIOR)
    return (peak - g(-COM, b, e)) / peak


def closed_ring(b, e):
    centre = [g(c - COM, b, e) for c in INTERIOR if abs(c) <= 3]
    ring = [g(c - COM, b, e) for c in INTERIOR if 8 <= abs(c) <= 18]
    return 1 - mean(centre) / mean(ring)


def closed_asym(b, e):
    right = [c for c in INTERIOR if 7 <= c <= 12.5]
    return mean([(g(c - COM, b, e) - g(-c - COM, b, e)) / TW for c in right])


def by_name(rows, what):
    hit = [r for r in rows if r[0] == what]
    assert len(hit) == 1, (what, [r[0] for r in rows])
    return hit[0][1:]


class Piles(unittest.TestCase):
    def test_every_pile_measure_is_the_closed_form(self):
        dem = [(0.112, 1e-3), (0.118, -2e-3), (0.109, 0.5e-3), (0.121, 3e-3)]
        rw = [(0.130, 0.0), (0.125, 1e-3), (0.140, -1e-3), (0.128, 2e-3)]
        extra = [dict(H_P_over_dp=h, angle_of_repose_deg=a, coordination=z)
                 for h, a, z in ((19.0, 20.1, 3.8), (20.5, 21.3, 3.9), (19.7, 19.2, 3.7), (20.2, 22.0, 3.85))]
        with tempfile.TemporaryDirectory() as root:
            for k in range(4):
                pile(os.path.join(root, "k%06d.txt" % k), k, dem[k], rw[k], extra[k])
            piles = [ca.read_summary(os.path.join(root, "k%06d.txt" % k)) for k in range(4)]
        rows = cs.pile_measures(piles)
        for load, coeffs in (("DEM", dem), ("RW", rw)):
            value, err, n = by_name(rows, "D, " + load)
            self.assertAlmostEqual(value, closed_d(coeffs), delta=TOL)
            self.assertAlmostEqual(err, jackknife(coeffs, closed_d), delta=TOL)
            self.assertEqual(n, 4)
            value, err, _ = by_name(rows, "peak over centre, " + load)
            self.assertAlmostEqual(value, closed_peak(coeffs), delta=TOL)
            self.assertAlmostEqual(err, jackknife(coeffs, closed_peak), delta=TOL)
            self.assertGreater(value, 1e-4)  # the profiles dip: the peak is off the centre
            value, err, _ = by_name(rows, "centre (within 3 d_p of the axis) vs ring 8-18 d_p, " + load)
            per = [closed_ring(*c) for c in coeffs]
            self.assertAlmostEqual(value, mean(per), delta=TOL)
            self.assertAlmostEqual(err, se(per), delta=TOL)
            value, err, _ = by_name(rows, "left-right asymmetry, %s (sigma d_p / T_W)" % load)
            per = [closed_asym(*c) for c in coeffs]
            self.assertAlmostEqual(value, mean(per), delta=TOL)
            self.assertAlmostEqual(err, se(per), delta=TOL)
            self.assertNotAlmostEqual(value, 0.0, delta=1e-3)
        pairs = list(zip(dem, rw))
        value, err, _ = by_name(rows, "D_RW - D_DEM (same piles)")
        diff = lambda ps: closed_d([r for _, r in ps]) - closed_d([d for d, _ in ps])  # noqa: E731
        self.assertAlmostEqual(value, diff(pairs), delta=TOL)
        self.assertAlmostEqual(err, jackknife(pairs, diff), delta=TOL)  # paired: not the two errors in quadrature
        self.assertNotAlmostEqual(err, math.hypot(jackknife(dem, closed_d), jackknife(rw, closed_d)), delta=1e-5)
        self.assertEqual(by_name(rows, "H_P / d_p of the mean height profile")[0], 19.75)
        self.assertAlmostEqual(by_name(rows, "R_P / d_p of the mean height profile")[0], 37.5, delta=TOL)
        for what, key in (("H_P / d_p, per pile", "H_P_over_dp"), ("angle of repose / deg", "angle_of_repose_deg"),
                          ("coordination", "coordination")):
            value, err, n = by_name(rows, what)
            self.assertAlmostEqual(value, mean([x[key] for x in extra]), delta=TOL)
            self.assertAlmostEqual(err, se([x[key] for x in extra]), delta=TOL)
            self.assertEqual(n, 4)
        self.assertEqual(by_name(rows, "core packing fraction")[2], 0)  # not in these files: counted as absent

    def test_cost_and_provenance(self):
        cpu, commits = [400.0, 450.0, 430.0], ["283d104de0", "283d104de0", "b7e7fac9e3"]
        with tempfile.TemporaryDirectory() as root:
            for k in range(3):
                pile(os.path.join(root, "k%06d.txt" % k), k, (0.112, 0), (0.12, 0),
                     dict(cpu_s=cpu[k], poured=6000, steps=1e6 + k, grainline_commit=commits[k]))
            piles = [ca.read_summary(os.path.join(root, "k%06d.txt" % k)) for k in range(3)]
        rows = cs.cost_measures(piles)
        value, err, n, note = by_name(rows, "CPU s per realization")
        self.assertEqual((value, n, note), (mean(cpu), 3, "%.2f core-hours in all" % (sum(cpu) / 3600)))
        self.assertAlmostEqual(err, se(cpu), delta=TOL)
        self.assertEqual(by_name(rows, "grains poured per realization")[:3], (6000.0, 0.0, 3))
        self.assertEqual(by_name(rows, "time steps to rest")[0], 1e6 + 1)
        self.assertEqual(by_name(rows, "simulated s to rest")[2], 0)  # absent: not counted
        value, _, n, note = by_name(rows, "grainline commits that poured them")
        self.assertEqual((value, n, note), (2, 3, "283d104 x2, b7e7fac x1"))


class Silos(unittest.TestCase):
    def fits(self, cs_, fills, cut):
        with tempfile.TemporaryDirectory() as root:
            for k, (c, fill) in enumerate(zip(cs_, fills)):
                silo(os.path.join(root, "k%06d.txt" % k), k, c, fill, cut=cut)
            silos = [ca.read_summary(os.path.join(root, "k%06d.txt" % k)) for k in range(len(cs_))]
        return cs.janssen_fits(silos), cs.silo_measures(silos)

    def test_janssen_of_the_ensemble_mean_and_its_jackknife(self):
        scale, fills = [1.0, 1.1, 0.9, 1.05, 0.95], [250.0, 240.0, 245.0, 255.0, 250.0]
        deepest = mean(fills) - 2 * se(fills) * math.sqrt(len(fills)) - 5
        ((fits, z), rows) = self.fits(scale, fills, cut=deepest)
        self.assertEqual(z, [2.5 + 5 * i for i in range(60) if 2.5 + 5 * i <= deepest])
        for load, lam, s in (("dem", 45.0, 0.8), ("rw", 30.0, 0.4)):
            f, lam_se, s_se = fits[load]
            self.assertAlmostEqual(f["lam"] / lam, 1, delta=1e-6)
            self.assertAlmostEqual(f["s_inf"] / (s * mean(scale)), 1, delta=1e-6)
            self.assertLess(lam_se, 1e-5 * lam)
            self.assertAlmostEqual(s_se / (s * se(scale)), 1, delta=1e-6)
            self.assertFalse(f["at_bound"])
            self.assertEqual(f["points"], len(z))
        value, err, n = by_name(rows, "fill height / d_p")
        self.assertEqual((value, n), (mean(fills), 5))
        self.assertAlmostEqual(err, se(fills), delta=TOL)

    def test_identical_silos_fit_unweighted(self):
        ((fits, _), _) = self.fits([1.0, 1.0, 1.0], [250.0, 250.0, 250.0], cut=None)
        f, lam_se, s_se = fits["dem"]  # zero SEs: no weights (SiloEnsemble::summary's rule)
        self.assertAlmostEqual(f["lam"] / 45.0, 1, delta=1e-6)
        self.assertLess(s_se, 1e-9)

    def test_a_linear_profile_ends_at_the_search_bound(self):
        f = cs.fit_janssen([2.5 + 5 * i for i in range(20)], [0.1 * (2.5 + 5 * i) for i in range(20)])
        self.assertTrue(f["at_bound"])
        self.assertGreater(f["lam"], 900 * 97.5)
        with self.assertRaises(ca.SummaryError):
            cs.fit_janssen([1.0, 2.0], [1.0, 2.0])


class Refusals(unittest.TestCase):
    def test_study_folders_before_full_n_and_the_test_tag(self):
        with tempfile.TemporaryDirectory() as root:
            os.makedirs(os.path.join(root, "P1-n6000"))
            for k in range(3):
                with open(os.path.join(root, "P1-n6000", "k%06d.txt" % k), "w") as f:
                    f.write("not a summary: a refusal must not open it\n")
            r = subprocess.run([sys.executable, SCRIPT, "--data", root], capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("refusing the study's folders", r.stderr)
            self.assertIn("P1-n6000 3 of 96", r.stderr)
            d = os.path.join(root, "P1-n50")
            os.makedirs(d)
            for k in range(3):
                pile(os.path.join(d, "k%06d.txt" % k), k, (0.112 + 0.003 * k, 0), (0.12, 0), {})
            r = subprocess.run([sys.executable, SCRIPT, "--data", root, "--test-data"], capture_output=True,
                               text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            lines = r.stdout.splitlines()
            self.assertTrue(lines and all(line.startswith("TEST DATA (not the study) P1  SECONDARY") for line in lines))


if __name__ == "__main__":
    unittest.main()
