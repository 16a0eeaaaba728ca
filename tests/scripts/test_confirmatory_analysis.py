#!/usr/bin/env python3
"""scripts/confirmatory_analysis.py against known answers, on synthetic summaries.

Each check says what it computes independently and with what tolerance:
- D of piles whose base stress is s(u) = a + b u^2 (u = x - com_x, com_x = 0.3 d_p): the
  7-grain running mean of a quadratic on a unit-spaced line is a + b (u^2 + 4) exactly,
  the nearest grain to coordinate c is x = c, R_P of a linear height profile 20 - d/2 is
  37.5 d_p exactly (R_P/3 = 12.5: the band is |c| = 7 .. 12). D and its jackknife error
  are then closed forms in the mean b; tolerance 1e-12 (rounding of sums of ~100 terms).
- J of silos with a Janssen profile F = lam (1 - exp(-z/lam)) (and a linear F, J = 0),
  computed here from the same bins; tolerance 1e-12.
- Holm's step-down on given p-values: exact.
- Refusals: fewer than the registered n in the study's folders; a missing index.
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "confirmatory_analysis.py")
sys.path.insert(0, os.path.dirname(SCRIPT))
sys.path.insert(0, HERE)
from summary_fixtures import write, jackknife  # noqa: E402
import confirmatory_analysis as ca  # noqa: E402

COM = 0.3
TW = 2.0
A = 1.0


def pile(path, k, b, status="ok"):
    fields = dict(k=k, status=status, T_W_N=TW, com_x_over_dp=COM)
    if status != "ok":
        fields["failure_reason"] = "time_limit: synthetic"
        write(path, fields, {})
        return
    base = []
    for x in range(-40, 41):
        u = x - COM
        s = A + b * u * u
        base.append((x, 0.5, s * 1.0, 2 * s))  # load = s * (2 r), RW = twice the DEM
    height = [(d + 0.5, 20 - 0.5 * (d + 0.5)) for d in range(0, 45)]
    write(path, fields, {"base": (["x_over_dp", "radius_over_dp", "dem_load_N", "rw_load_N"], base),
                         "height": (["distance_over_dp", "height_over_dp"], height)})


def janssen(z, lam):
    return lam * (1 - math.exp(-z / lam)) if lam else z


def silo(path, k, lam):
    depth = [(2.5 + 5 * i, 10, janssen(2.5 + 5 * i, lam), 0, 0, 0) for i in range(48)]
    write(path, dict(k=k, status="ok", T_W_N=TW, com_x_over_dp=0),
          {"depth": (["depth_over_dp", "contacts", "mean_fn_over_TW", "mean_rw_over_TW", "wall_load_dem_over_TW",
                      "wall_load_rw_over_TW"], depth)})


def closed_dip(b):
    centre = A + b * (COM ** 2 + 4)
    band = [c for c in range(-12, 13) if abs(c) >= 7]
    shoulder = sum(A + b * ((c - COM) ** 2 + 4) for c in band) / len(band)
    return 1 - centre / shoulder


def closed_j(lam):
    pts = [2.5 + 5 * i for i in range(8)]  # 0 < z <= 40
    s0 = sum(z * janssen(z, lam) for z in pts) / sum(z * z for z in pts)
    f = 0.5 * (janssen(157.5, lam) + janssen(162.5, lam))
    return 1 - f / (160 * s0)


class KnownAnswers(unittest.TestCase):
    def make(self, root, bs, lams, fail_first=False):
        for proto, b_list in bs.items():
            d = os.path.join(root, proto + "-n50")
            os.makedirs(d)
            k = 0
            if fail_first:
                pile(os.path.join(d, "k%06d.txt" % k), k, 0, status="failed")
                k += 1
            for b in b_list:
                pile(os.path.join(d, "k%06d.txt" % k), k, b)
                k += 1
        for proto, l_list in lams.items():
            d = os.path.join(root, proto + "-n50")
            os.makedirs(d)
            for k, lam in enumerate(l_list):
                silo(os.path.join(d, "k%06d.txt" % k), k, lam)

    def test_dip_screening_and_their_errors(self):
        b1 = [2e-3, 1e-3, 3e-3, 1.5e-3]   # a dip (the centre below the shoulders)
        b3 = [-1e-4, -2e-4, -0.5e-4, -1.5e-4]
        l1 = [40, 50, 45, 60]
        l3 = [0, 0, 0, 0]
        with tempfile.TemporaryDirectory() as root:
            self.make(root, {"P1": b1, "P2": b1, "P3": b3, "P4": b3}, {"S1": l1, "S2": l1, "S3": l3}, fail_first=True)
            rows, failures = ca.analyse(root, test=True)
        by = {r["id"]: r for r in rows}
        mean = lambda v: sum(v) / len(v)
        d1 = closed_dip(mean(b1))
        se1 = jackknife(b1, lambda v: closed_dip(mean(v)))
        self.assertAlmostEqual(by["F1"]["stat"], d1, delta=1e-12)
        self.assertAlmostEqual(by["F1"]["se"], se1, delta=1e-12)
        self.assertGreater(d1, 0)
        # RW loads are twice the DEM loads: the same ratio D.
        self.assertAlmostEqual(by["F2"]["stat"], d1, delta=1e-12)
        d3 = closed_dip(mean(b3))
        se3 = jackknife(b3, lambda v: closed_dip(mean(v)))
        self.assertAlmostEqual(by["F4"]["stat"], d1 - d3, delta=1e-12)
        self.assertAlmostEqual(by["F4"]["se"], math.hypot(se1, se3), delta=1e-12)
        js = [closed_j(l) for l in l1]
        jm = mean(js)
        jse = math.sqrt(sum((j - jm) ** 2 for j in js) / 3) / 2
        self.assertAlmostEqual(by["F6"]["stat"], jm, delta=1e-12)   # J(S3) = 0: linear profile
        self.assertAlmostEqual(by["F6"]["se"], jse, delta=1e-12)
        self.assertEqual(len(failures["P1"]), 1)

    def test_holm_step_down(self):
        a = ca.ALPHA
        p = [a / 6 * 0.9, a / 5 * 0.9, a / 4 * 1.1, a / 100, 0.5, a / 2]
        passes, thr = ca.holm(p)
        # sorted: a/100 (thr a/6) pass, 0.9 a/6 (a/5) pass, 0.9 a/5 (a/4) pass,
        # 1.1 a/4 (a/3) pass, a/2 (a/2) pass, 0.5 (a) fail.
        self.assertEqual(passes, [True, True, True, True, False, True])
        self.assertAlmostEqual(thr[3], a / 6)
        self.assertAlmostEqual(thr[4], a)
        # A failure stops every later step even when its p is below its own threshold.
        passes, _ = ca.holm([a * 1.01, a / 100])
        self.assertEqual(passes, [False, True])
        passes, _ = ca.holm([a / 2 * 1.02, a / 2 * 1.01])   # the second's own a would pass it
        self.assertEqual(passes, [False, False])

    def test_verdicts(self):
        self.assertEqual(ca.verdict(0.1, 0.02, +1, True), "reproduced")
        self.assertEqual(ca.verdict(-0.1, 0.02, +1, True), "not reproduced")
        self.assertEqual(ca.verdict(-0.01, 0.01, +1, False), "not reproduced")  # -0.01 + 0.03 < 0.03
        self.assertEqual(ca.verdict(0.01, 0.01, +1, False), "undecided")
        self.assertEqual(ca.verdict(0.05, 0.01, -1, False), "not reproduced")   # the paper wants D < 0

    def test_refusals(self):
        with tempfile.TemporaryDirectory() as root:
            d = os.path.join(root, "P1-n6000")
            os.makedirs(d)
            pile(os.path.join(d, "k000000.txt"), 0, 1e-4)
            out = subprocess.run([sys.executable, SCRIPT, "--data", root], capture_output=True, text=True)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("interim", out.stderr)
            # --test-data never reads the study's own folders.
            out = subprocess.run([sys.executable, SCRIPT, "--data", root, "--test-data"], capture_output=True,
                                 text=True)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("other than the study's", out.stderr)
        with tempfile.TemporaryDirectory() as root:
            d = os.path.join(root, "P1-n50")
            os.makedirs(d)
            pile(os.path.join(d, "k000000.txt"), 0, 1e-4)
            pile(os.path.join(d, "k000002.txt"), 2, 1e-4)
            with self.assertRaises(ca.SummaryError) as e:
                ca.realizations(d, 96, True)
            self.assertIn("missing", str(e.exception))
            with open(os.path.join(d, "k000003.txt"), "w") as f:
                f.write("format=1\nk=3\n")
            with self.assertRaises(ca.SummaryError) as e:
                ca.read_summary(os.path.join(d, "k000003.txt"))
            self.assertIn("end=1", str(e.exception))


if __name__ == "__main__":
    unittest.main()
