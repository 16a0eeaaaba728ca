#!/usr/bin/python3
"""scripts/plot_confirmatory.py against known answers, on synthetic summaries written here
(never the study's data). Needs numpy and matplotlib (Debian's python3-matplotlib).

What each check computes independently, and its tolerance:
- The base-stress panel's curves. Piles with base stress s(u) = A + b u^2 + e u on base
  grains at x = -40 .. 40 (unit spacing, r = d_p/2, u = x - com_x, com_x = 0.3 d_p), RW
  loads twice the DEM's. The 7-grain running mean (|x_j - x_i| <= 3 d_p) of that on a
  unit-spaced line is A + b (u^2 + 4) + e u exactly; the grain nearest coordinate c is
  x = c; so at every coordinate whose window is whole (|c| <= 37) the plotted DEM mean is
  A + mean(b) ((c - 0.3)^2 + 4) + mean(e) (c - 0.3), over T_W = 2 N, RW twice it, the
  unsmoothed mean A + mean(b) (c - 0.3)^2 + mean(e) (c - 0.3) over T_W, and the band
  SD(per pile) / sqrt(n).
  Tolerance 1e-12 (sums of 7 terms of size ~10). A window of 5 or 9 grains gives +2 or
  +6.67 in place of +4: off by ~1e-3 and more.
- The asymmetry, mean over the shoulder band's c = 7 .. 12 (R_P = 37.5 of the linear
  height 20 - d/2: R_P / 3 = 12.5) of sigma(c) - sigma(-c): per pile
  mean(c) (2 e - 4 com_x b) / T_W = 9.5 (2 e - 1.2 b) / T_W; symmetric piles (com_x = 0, e = 0) give
  0 (tolerance 1e-12); the SE is SD / sqrt(n) of the per-pile values (tolerance 1e-12).
- The shape: heights H_i - d/2, one table shorter (0 beyond it): the mean, its SE, H_P
  (the first bin) and R_P = 2 (H - 1.25) (linear interpolation is exact on a line);
  tolerance 1e-12.
- The silos: Janssen profiles F = lam (1 - exp(-z/lam)), RW 0.5 F; the mean and SE per
  depth bin (1e-12) over the depths every silo has (one silo shorter, one nan bin).
- The refusal: a study-named folder (P1-n6000) of 95 unreadable files is refused by its
  count, before any file is opened, naming docs/confirmatory.md and interim looks; 96 files
  with one failure is refused too; a complete synthetic study is drawn (no TEST DATA).
- --test-data: draws the test folders beside a study folder of junk (never read), writes
  the three PNGs with TEST DATA in their metadata; refuses a folder of study folders only,
  and refuses to write test figures into docs/confirmatory-figures.
- A missing matplotlib is reported by name.
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "plot_confirmatory.py")
sys.path.insert(0, os.path.dirname(SCRIPT))
sys.path.insert(0, HERE)
from summary_fixtures import write, mean, se  # noqa: E402
import plot_confirmatory as pc  # noqa: E402
import confirmatory_analysis as ca  # noqa: E402

A = 1.0
TW = 2.0
TOL = 1e-12
PNGS = ("piles_base_stress.png", "piles_shape.png", "silos_depth.png")


def stress(u, b, e):
    return A + b * u * u + e * u


def pile(path, k, b, e=0.0, com=0.3, top=20.0, bins=45, status="ok"):
    fields = dict(k=k, status=status, T_W_N=TW, com_x_over_dp=com, particles_requested=50,
                  protocol_description="synthetic pile")
    if status != "ok":
        fields["failure_reason"] = "time_limit: synthetic"
        write(path, fields, {})
        return
    base = [(x, 0.5, stress(x - com, b, e), 2 * stress(x - com, b, e)) for x in range(-40, 41)]
    height = [(d + 0.5, max(0.0, top - 0.5 * (d + 0.5))) for d in range(bins)]
    write(path, fields, {"base": (["x_over_dp", "radius_over_dp", "dem_load_N", "rw_load_N"], base),
                         "height": (["distance_over_dp", "height_over_dp"], height)})


def janssen(z, lam):
    return lam * (1 - math.exp(-z / lam)) if lam else z


def silo(path, k, lam, bins=48, nan_bin=None):
    depth = []
    for i in range(bins):
        z = 2.5 + 5 * i
        f = math.nan if i == nan_bin else janssen(z, lam)
        depth.append((z, 10, f, 0.5 * f, 0, 0))
    write(path, dict(k=k, status="ok", T_W_N=TW, com_x_over_dp=0, particles_requested=60,
                     protocol_description="synthetic silo", fill_height_over_dp=5 * bins, depth_bin_over_dp=5),
          {"depth": (["depth_over_dp", "contacts", "mean_fn_over_TW", "mean_rw_over_TW", "wall_load_dem_over_TW",
                      "wall_load_rw_over_TW"], depth)})


def folder(root, name):
    d = os.path.join(root, name)
    os.makedirs(d)
    return d


def piles_in(d, bs, es=None, com=0.3):
    es = es or [0.0] * len(bs)
    for k, (b, e) in enumerate(zip(bs, es)):
        pile(os.path.join(d, "k%06d.txt" % k), k, b, e, com)
    return [ca.read_summary(os.path.join(d, "k%06d.txt" % k)) for k in range(len(bs))]


def run(*args):
    return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True)


class Curves(unittest.TestCase):
    def test_base_stress_profile_is_the_closed_form(self):
        bs, es, com = [2e-3, 1e-3, 3e-3, 1.5e-3], [1e-3, -2e-3, 0.0, 4e-3], 0.3
        with tempfile.TemporaryDirectory() as root:
            d = pc.pile_stress_data(piles_in(folder(root, "P1-n50"), bs, es, com))
        coords = list(d["coords"])
        self.assertEqual(coords, list(range(-40, 41)))
        self.assertEqual(d["n"], 4)
        self.assertAlmostEqual(d["radius"], 37.5, delta=TOL)
        self.assertEqual(sorted(coords[k] for k in d["band"]), [c for c in range(-12, 13) if abs(c) >= 7])
        self.assertEqual(coords[d["centre"]], 0)
        checked = 0
        for k, c in enumerate(coords):
            if abs(c) > 37:  # the window runs off the base's end there
                continue
            u = c - com
            smooth = [(A + b * (u * u + 4) + e * u) / TW for b, e in zip(bs, es)]
            self.assertAlmostEqual(d["dem"]["mean"][k], mean(smooth), delta=TOL, msg="c = %d" % c)
            self.assertAlmostEqual(d["rw"]["mean"][k], 2 * mean(smooth), delta=TOL)
            self.assertAlmostEqual(d["dem"]["se"][k], se(smooth), delta=TOL)
            self.assertAlmostEqual(d["dem"]["raw"][k], mean([stress(u, b, e) / TW for b, e in zip(bs, es)]),
                                   delta=TOL)
            checked += 1
        self.assertEqual(checked, 75)

    def test_asymmetry(self):
        with tempfile.TemporaryDirectory() as root:
            sym = pc.pile_stress_data(piles_in(folder(root, "P1-n50"), [2e-3, 1e-3, 3e-3], com=0.0))
            bs, es, com = [2e-3, 1e-3, 3e-3, 1.5e-3], [1e-3, -2e-3, 0.5e-3, 4e-3], 0.3
            asym = pc.pile_stress_data(piles_in(folder(root, "P2-n50"), bs, es, com))
        for load in ("dem", "rw"):
            value, err = sym[load]["asymmetry"]
            self.assertAlmostEqual(value, 0.0, delta=TOL)
            self.assertAlmostEqual(err, 0.0, delta=TOL)
        per_pile = [9.5 * (2 * e - 4 * com * b) / TW for b, e in zip(bs, es)]  # mean(7..12) = 9.5
        value, err = asym["dem"]["asymmetry"]
        self.assertAlmostEqual(value, mean(per_pile), delta=TOL)
        self.assertAlmostEqual(err, se(per_pile), delta=TOL)
        self.assertNotAlmostEqual(value, 0.0, delta=1e-3)  # the case is not trivially 0
        value, err = asym["rw"]["asymmetry"]
        self.assertAlmostEqual(value, 2 * mean(per_pile), delta=TOL)

    def test_shape(self):
        tops = [20.0, 22.0, 21.0]
        with tempfile.TemporaryDirectory() as root:
            d = folder(root, "P1-n50")
            for k, top in enumerate(tops):
                pile(os.path.join(d, "k%06d.txt" % k), k, 1e-3, top=top, bins=60 if k else 40)
            piles = [ca.read_summary(os.path.join(d, "k%06d.txt" % k)) for k in range(3)]
            s = pc.pile_shape_data(piles)
        self.assertEqual(len(s["distance"]), 60)
        for k, dist in enumerate(s["distance"]):
            h = [max(0.0, t - 0.5 * dist) if (j or k < 40) else 0.0 for j, t in enumerate(tops)]
            self.assertAlmostEqual(s["mean"][k], mean(h), delta=TOL)
            self.assertAlmostEqual(s["se"][k], se(h), delta=TOL)
        self.assertAlmostEqual(s["height"], 21 - 0.25, delta=TOL)
        self.assertAlmostEqual(s["radius"], 2 * (21 - 1.25), delta=TOL)  # the mean is 21 - d/2 out to d = 39.5

    def test_silo_depth(self):
        lams = [40, 50, 45]
        with tempfile.TemporaryDirectory() as root:
            d = folder(root, "S1-n50")
            silo(os.path.join(d, "k000000.txt"), 0, lams[0])
            silo(os.path.join(d, "k000001.txt"), 1, lams[1], bins=40)       # shallower
            silo(os.path.join(d, "k000002.txt"), 2, lams[2], nan_bin=10)   # a bin without contacts
            s = pc.silo_depth_data([ca.read_summary(os.path.join(d, "k%06d.txt" % k)) for k in range(3)])
        expected = [2.5 + 5 * i for i in range(40) if i != 10]
        self.assertEqual(list(s["depth"]), expected)
        for k, z in enumerate(expected):
            f = [janssen(z, lam) for lam in lams]
            self.assertAlmostEqual(s["dem"]["mean"][k], mean(f), delta=TOL)
            self.assertAlmostEqual(s["dem"]["se"][k], se(f), delta=TOL)
            self.assertAlmostEqual(s["rw"]["mean"][k], 0.5 * mean(f), delta=TOL)


def study(root, failed_first=False):
    """Synthetic summaries in the study's own folder names, every protocol at its n."""
    for proto in ca.PILES:
        d = folder(root, "%s-n6000" % proto)
        for k in range(ca.REGISTERED_N[proto]):
            pile(os.path.join(d, "k%06d.txt" % k), k, 1e-3 * (1 + k % 3), status="failed" if
                 (failed_first and proto == "P1" and k == 0) else "ok")
    for proto in ca.SILOS:
        d = folder(root, "%s-n4946" % proto)
        for k in range(ca.REGISTERED_N[proto]):
            silo(os.path.join(d, "k%06d.txt" % k), k, 40 + k % 5 if proto != "S3" else 0)


def junk(d, n):
    for k in range(n):
        with open(os.path.join(d, "k%06d.txt" % k), "w") as f:
            f.write("not a summary: reading this file is an error\n")


class Refusal(unittest.TestCase):
    def test_study_folders_before_full_n_are_refused_unread(self):
        with tempfile.TemporaryDirectory() as root:
            junk(folder(root, "P1-n6000"), 95)
            out = os.path.join(root, "figs")
            r = run("--data", root, "--out", out)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("no interim looks", r.stderr)
            self.assertIn("docs/confirmatory.md", r.stderr)
            self.assertIn("P1-n6000 95 of 96", r.stderr)
            self.assertIn("S3-n4946 0 of 32", r.stderr)
            self.assertNotIn("not a summary", r.stderr)
            self.assertFalse(os.path.exists(out))

    def test_a_complete_study_is_drawn_and_a_failure_short_of_n_refused(self):
        with tempfile.TemporaryDirectory() as root:
            study(root)
            out = os.path.join(root, "figs")
            r = run("--data", root, "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(r.stdout.split(), [os.path.join(out, p) for p in PNGS])
            for p in PNGS:
                with open(os.path.join(out, p), "rb") as f:
                    self.assertNotIn(b"TEST DATA", f.read())
        with tempfile.TemporaryDirectory() as root:
            study(root, failed_first=True)
            r = run("--data", root, "--out", os.path.join(root, "figs"))
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("95 of the 96 registered realizations", r.stderr)
            self.assertIn("interim", r.stderr)

    def test_test_data_draws_other_sizes_only_and_stamps(self):
        with tempfile.TemporaryDirectory() as root:
            junk(folder(root, "P1-n6000"), 96)   # complete by count, unreadable: must not be read
            piles_in(folder(root, "P1-n50"), [2e-3, 1e-3, 3e-3])
            d = folder(root, "S1-n60")
            for k, lam in enumerate([40, 50]):
                silo(os.path.join(d, "k%06d.txt" % k), k, lam)
            out = os.path.join(root, "figs")
            r = run("--data", root, "--test-data", "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(r.stdout.split(), [os.path.join(out, p) for p in PNGS])
            for p in PNGS:
                with open(os.path.join(out, p), "rb") as f:
                    png = f.read()
                self.assertTrue(png.startswith(b"\x89PNG"))
                self.assertIn(b"TEST DATA", png)
            r = run("--data", root, "--test-data")                       # no --out
            self.assertNotEqual(r.returncode, 0)
            # (--data: a folder of nothing, so that even a broken guard writes no figure there)
            r = run("--data", folder(root, "empty"), "--test-data", "--out", pc.STUDY_FIGURES)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("never docs/confirmatory-figures", r.stderr)
        with tempfile.TemporaryDirectory() as root:
            junk(folder(root, "P1-n6000"), 3)
            r = run("--data", root, "--test-data", "--out", os.path.join(root, "figs"))
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("no folder other than the study's", r.stderr)

    def test_the_report_writes_tables_and_figures_or_nothing(self):
        report = os.path.join(HERE, "..", "..", "scripts", "confirmatory_report.sh")
        env = dict(os.environ, PYTHON=sys.executable)
        with tempfile.TemporaryDirectory() as root:
            study(root)
            out = os.path.join(root, "report")
            r = subprocess.run([report, "--data", root, "--out", out], capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "tables.md")) as f:
                tables = f.read()
            for what in ("| F1 ", "| F6 ", "| P4 | D, RW |", "| S3 | Janssen lambda / d_p, DEM |",
                         "| S1 | CPU s per realization |"):
                self.assertIn(what, tables)
            self.assertNotIn("TEST DATA", tables)
            self.assertEqual(sorted(os.listdir(out)), sorted(list(PNGS) + ["tables.md"]))
        with tempfile.TemporaryDirectory() as root:
            study(root)
            os.remove(os.path.join(root, "S2-n4946", "k000031.txt"))
            out = os.path.join(root, "report")
            r = subprocess.run([report, "--data", root, "--out", out], capture_output=True, text=True, env=env)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("S2-n4946 31 of 32", r.stderr)
            self.assertFalse(os.path.exists(out))

    def test_missing_matplotlib_is_named(self):
        code = ("import runpy, sys; sys.modules['matplotlib'] = None; sys.argv = ['plot_confirmatory.py']; "
                "runpy.run_path(%r, run_name='__main__')" % SCRIPT)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("'matplotlib' is missing", r.stderr)


if __name__ == "__main__":
    unittest.main()
