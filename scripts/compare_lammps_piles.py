#!/usr/bin/python3
"""Pile for pile against LAMMPS (issue 16, part 2).

Pours an ensemble of 2D piles with each code under the same protocol (different
seeds: the two codes' random streams differ), reduces every pile to one small summary
file, and compares the ensembles with standard errors.

  scripts/compare_lammps_piles.py run     --protocol a --seeds 1-8 [--stop-at 07:25]
  scripts/compare_lammps_piles.py compare --protocol a [--markdown]
  scripts/compare_lammps_piles.py plot    --protocol a    (docs/figures/lammps_compare_a.png)

Protocols: a, b (narrow sources) and rained (a region as wide as the expected heap
radius, 10 d_p high at 60 d_p: make_pile_2d's PileSource::rained).

run: for each seed, LAMMPS (benchmarks/lammps/in.pile2d_pour_<protocol>, fix pour seed
100000 + S) then grainline (build/examples/pile_2d --source <protocol> --particles N
--seed S), one simulation at a time. Raw outputs go under --raw (default
/work/lc-raw/<protocol>/<code>_<seed>/, not committed); the summary of each pile is
docs/data/lammps-compare/<protocol>/<code>_<seed>.csv. A pile whose summary exists is
skipped, a pile whose raw output is complete is only summarised: the run is resumable.
No new pile is started after --stop-at (UTC, HH:MM).

The metrics are computed HERE, by the same code for both codes' final packings
(LAMMPS: the atom dump and the pair/local dump; grainline: particles.csv and
contacts.csv), with grainline's definitions (analysis/pile_metrics.hpp,
SPEC sec. 6), so a difference cannot come from two implementations:
  H_P, R_P, phi_r   height profile = mean of the highest grain top (above the base top,
                    y = d_p/2) in the left and right 1 d_p column; H_P the innermost
                    bin; R_P where it first falls to 1.25 d_p, interpolated
  core_packing      disc area of bulk grains (by centre) in |x| < 0.3 R_P,
                    2 d_p above the base top .. H_P/2
  coordination      contacts (overlap > 0, grain-grain and grain-base) per bulk grain
  fabric_a          2 (l1 - l2) of the fabric tensor <n n> over grain-grain contacts
                    (0: isotropic; > 0: contacts favour the major direction)
  fabric_vert       <n_y^2> over grain-grain contacts (1/2 if isotropic)
  angle_hist        contact-angle distribution: fraction of grain-grain contacts per
                    15 deg bin of the angle of n from the horizontal, 0..90 deg
  base_stress(x)    vertical force from the grains on each base sphere (normal +
                    tangential), over T_W (weight of the bulk), mean over the 7 base
                    spheres k-3..k+3 (by index, no float comparison), times 1/d_p:
                    sigma(x) d_p / T_W; symmetrised |x| in the comparison
  rw_exact(x)       the same for the exact (expected-value) random walk on the
                    contact network: each grain, top down, passes its weight plus what
                    it received in equal parts to its downward contacts (partner's
                    centre lower); base spheres absorb; a grain with none keeps it
                    (stranded, reported)
For grainline piles the summary also keeps pile_2d's own metrics.csv values
(metricscsv_*) so the reimplementation is checked against the library on every pile.
"""
import argparse
import csv
import glob
import math
import os
import re
import subprocess
import sys
import time
from datetime import datetime, timezone

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pile_shape_rule import radius_at_level  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
D = 0.01        # d_p, m
G = 9.81
BASE_TOP = 0.5 * D
NWIN = 3        # base-stress window: spheres k-3 .. k+3
XMAX = 100      # profiles stored for x = -XMAX .. XMAX d_p
ANGLE_BINS = np.arange(0, 91, 15)

SCALARS = ["H_P", "R_P", "phi_r", "core_packing", "coordination", "coordination_nr",
           "fabric_a", "fabric_vert", "base_load_over_TW", "rw_stranded_over_TW",
           "resting", "poured_lost", "batch_first", "batch_mean", "pour_end_s"]


# ------------------------------------------------------------------ reading packings
def read_ours(d):
    """particles.csv + contacts.csv -> arrays (pos, r, w, isbase) and contact list."""
    P = np.genfromtxt(os.path.join(d, "particles.csv"), delimiter=",", names=True, dtype=None,
                      encoding="utf-8")
    pos = np.column_stack([P["x"], P["y"]]).astype(float)
    r = P["radius"].astype(float)
    w = P["weight"].astype(float)
    role = np.array([str(s) for s in P["role"]])
    isbase = role == "base"
    assert set(role) <= {"base", "bulk"}, set(role)
    C = np.genfromtxt(os.path.join(d, "contacts.csv"), delimiter=",", names=True, dtype=None,
                      encoding="utf-8")
    C = np.atleast_1d(C)
    kind = np.array([str(s) for s in C["kind"]])
    assert np.all(kind == "pair"), "plane contacts in a pile?"
    a = C["a"].astype(int)
    b = C["b"].astype(int)
    ov = C["overlap"].astype(float)
    n = np.column_stack([C["n_x"], C["n_y"]]).astype(float)        # from a towards b
    fn = C["fn"].astype(float)                                     # on a along -n
    ft = np.column_stack([C["ft_x"], C["ft_y"]]).astype(float)     # on a
    f_on_a = -fn[:, None] * n + ft
    return dict(pos=pos, r=r, w=w, isbase=isbase, a=a, b=b, overlap=ov, f_on_a=f_on_a)


def _read_dump_last(path):
    """Last frame of a LAMMPS text dump: (columns, rows as float array)."""
    with open(path) as f:
        lines = f.read().splitlines()
    starts = [i for i, s in enumerate(lines) if s.startswith("ITEM: TIMESTEP")]
    fr = lines[starts[-1]:]
    hdr = next(i for i, s in enumerate(fr) if s.startswith("ITEM: ATOMS") or s.startswith("ITEM: ENTRIES"))
    cols = fr[hdr].split()[2:]
    rows = [s.split() for s in fr[hdr + 1:] if s.strip()]
    return cols, (np.array(rows, dtype=float) if rows else np.zeros((0, len(cols))))


def read_lammps(d):
    cols, A = _read_dump_last(os.path.join(d, "atoms.dump"))
    c = {k: i for i, k in enumerate(cols)}
    ids = A[:, c["id"]].astype(int)
    pos = A[:, [c["x"], c["y"]]]
    r = A[:, c["radius"]]
    w = A[:, c["mass"]] * G
    isbase = A[:, c["type"]].astype(int) == 2
    index = {int(t): k for k, t in enumerate(ids)}
    cols, L = _read_dump_last(os.path.join(d, "pairs.dump"))
    # c_pid[1] c_pid[2] c_pfc[1..8] = patom1 patom2 dist force fx fy fz p1 p2 p3
    assert len(cols) == 10, cols
    a = np.array([index[int(t)] for t in L[:, 0]], dtype=int)
    b = np.array([index[int(t)] for t in L[:, 1]], dtype=int)
    dist = L[:, 2]
    ov = r[a] + r[b] - dist
    # pair/local: (fx fy) = (x_a - x_b) F/r, the normal force on patom1; p1 p2 = the
    # tangential (shear) force on patom1 (pair gran/hooke/history single()).
    f_on_a = L[:, [4, 5]] + L[:, [7, 8]]
    keep = ov > 0
    return dict(pos=pos, r=r, w=w, isbase=isbase, a=a[keep], b=b[keep], overlap=ov[keep],
                f_on_a=f_on_a[keep])


# ------------------------------------------------------------------ metrics
def height_profile(pk):
    bulk = ~pk["isbase"]
    x, y, r = pk["pos"][bulk, 0], pk["pos"][bulk, 1], pk["r"][bulk]
    nb = max(1, int(math.ceil((np.max(np.abs(x)) + D) / D)))
    left, right = np.zeros(nb), np.zeros(nb)
    k = (np.abs(x) / D).astype(int)
    top = y + r - BASE_TOP
    for kk, t, xx in zip(k, top, x):
        if kk >= nb:
            continue
        col = left if xx < 0 else right
        col[kk] = max(col[kk], t)
    return (np.arange(nb) + 0.5) * D, 0.5 * (left + right)


def pile_shape(pk):
    dist, h = height_profile(pk)
    H = h[0]
    R = radius_at_level(dist, h, 1.25 * D)
    phi = math.degrees(math.atan2(H, R))
    bulk = ~pk["isbase"]
    rc, z0, z1 = 0.3 * R, BASE_TOP + 2 * D, BASE_TOP + 0.5 * H
    x, y, r = pk["pos"][bulk, 0], pk["pos"][bulk, 1], pk["r"][bulk]
    sel = (y >= z0) & (y <= z1) & (np.abs(x) <= rc)
    core = np.sum(math.pi * r[sel] ** 2) / (2 * rc * (z1 - z0)) if (z1 > z0 and rc > 0) else float("nan")
    return H / D, R / D, phi, core


def coordination(pk):
    n = len(pk["r"])
    z = np.bincount(pk["a"], minlength=n) + np.bincount(pk["b"], minlength=n)
    zb = z[~pk["isbase"]]
    return zb.mean(), zb[zb >= 2].mean()


def fabric(pk):
    a, b = pk["a"], pk["b"]
    gg = ~pk["isbase"][a] & ~pk["isbase"][b]
    v = pk["pos"][b[gg]] - pk["pos"][a[gg]]
    n = v / np.linalg.norm(v, axis=1)[:, None]
    F = n.T @ n / len(n)
    l = np.linalg.eigvalsh(F)
    ang = np.degrees(np.arctan2(np.abs(n[:, 1]), np.abs(n[:, 0])))
    hist, _ = np.histogram(ang, bins=ANGLE_BINS)
    return 2 * (l[1] - l[0]), F[1, 1], hist / len(n)


def base_indexing(pk):
    bi = np.where(pk["isbase"])[0]
    bx = pk["pos"][bi, 0]
    order = np.argsort(bx)
    bi, bx = bi[order], bx[order]
    assert np.allclose(np.diff(bx), D, rtol=0, atol=1e-9 * D), "base not a d_p-spaced line"
    k0 = int(round(-bx[0] / D))    # index of x = 0
    return bi, k0


def windowed(load_per_base, k0, TW):
    """sigma(x) d_p / T_W at x = -XMAX..XMAX d_p, mean over spheres k-3..k+3."""
    out = []
    for x in range(-XMAX, XMAX + 1):
        k = k0 + x
        lo, hi = k - NWIN, k + NWIN
        if lo < 0 or hi >= len(load_per_base):
            out.append(float("nan"))
        else:
            out.append(load_per_base[lo:hi + 1].sum() / (2 * NWIN + 1) / TW)
    return np.array(out)


def base_stress(pk):
    bi, k0 = base_indexing(pk)
    n = len(pk["r"])
    fy = np.zeros(n)
    np.add.at(fy, pk["a"], pk["f_on_a"][:, 1])
    np.add.at(fy, pk["b"], -pk["f_on_a"][:, 1])
    TW = pk["w"][~pk["isbase"]].sum()
    load = -fy[bi]                   # downward push of the grains on each base sphere
    return windowed(load, k0, TW), load.sum() / TW


def rw_exact(pk):
    bi, k0 = base_indexing(pk)
    n = len(pk["r"])
    y = pk["pos"][:, 1]
    down = [[] for _ in range(n)]
    for a, b in zip(pk["a"], pk["b"]):
        if y[b] < y[a]:
            down[a].append(b)
        elif y[a] < y[b]:
            down[b].append(a)
    carried = np.where(pk["isbase"], 0.0, pk["w"])
    absorbed = np.zeros(n)
    stranded = 0.0
    for i in sorted(np.where(~pk["isbase"])[0], key=lambda i: -y[i]):
        if not down[i]:
            stranded += carried[i]
            continue
        share = carried[i] / len(down[i])
        for j in down[i]:
            if pk["isbase"][j]:
                absorbed[j] += share
            else:
                carried[j] += share
    TW = pk["w"][~pk["isbase"]].sum()
    return windowed(absorbed[bi], k0, TW), stranded / TW


def summarise(pk, extra):
    H, R, phi, core = pile_shape(pk)
    z, znr = coordination(pk)
    fa, fv, hist = fabric(pk)
    bs, load = base_stress(pk)
    rw, stranded = rw_exact(pk)
    rows = [("H_P", "", H), ("R_P", "", R), ("phi_r", "", phi), ("core_packing", "", core),
            ("coordination", "", z), ("coordination_nr", "", znr), ("fabric_a", "", fa),
            ("fabric_vert", "", fv), ("base_load_over_TW", "", load),
            ("rw_stranded_over_TW", "", stranded), ("resting", "", int((~pk["isbase"]).sum()))]
    rows += extra
    for lo, v in zip(ANGLE_BINS[:-1], hist):
        rows.append(("angle_hist", lo, v))
    for x, v in zip(range(-XMAX, XMAX + 1), bs):
        rows.append(("base_stress", x, v))
    for x, v in zip(range(-XMAX, XMAX + 1), rw):
        rows.append(("rw_exact", x, v))
    return rows


def write_summary(path, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["quantity", "x", "value"])
        for q, x, v in rows:
            wr.writerow([q, x, ("%.10g" % v) if isinstance(v, float) else v])
    os.replace(tmp, path)


# ------------------------------------------------------------------ running piles
PROTOCOLS = ("a", "b", "rained")
REGION_HEIGHT = {"a": 50 * D, "b": 10 * D, "rained": 10 * D}   # m, make_pile_2d's regions


def lammps_extra(d, region_height):
    log = open(os.path.join(d, "log.lammps")).read()
    m = re.search(r"REST step=(\d+) time=(\S+) nflow=(\d+) inserted=(\S+) ke_per_grain=(\S+)", log)
    step, t, nflow, ins, ke = m.groups()
    loops = [float(x) for x in re.findall(r"Loop time of (\S+) on", log)]
    short = log.count("Less insertions than requested")
    pour_end = float("nan")   # first thermo line (every 20 000 steps) with all inserted
    for row in re.findall(r"^\s*(\d+)\s+(\S+)\s+\d+\s+\d+\s+(\S+)\s+\S+\s+\S+\s*$", log, re.M):
        if float(row[2]) >= float(ins):
            pour_end = float(row[1])
            break
    # grains per batch: thermo (every 20 000 steps) is finer than the period nfreq, so
    # the last "inserted" value before each insertion step counts the batches so far
    m2 = re.search(r"^PARAM .*dt=(\S+)", log, re.M)
    nfreq = round((2 * region_height / G) ** 0.5 / float(m2.group(1)))   # fall through the region from rest
    # what fix pour says it does ("Particle insertion: nper every nfreq steps"): must agree
    m3 = re.search(r"Particle insertion: (\d+) every (\d+) steps", log)
    if m3 and int(m3.group(2)) != nfreq:
        raise ValueError("LAMMPS nfreq %s, expected %d from the region height" % (m3.group(2), nfreq))
    last = {}
    for row in re.findall(r"^\s*(\d+)\s+\S+\s+\d+\s+\d+\s+(\S+)\s+\S+\s+\S+\s*$", log, re.M):
        last[int(row[0]) // nfreq] = float(row[1])
    batches, prev = [], 0.0
    for k in sorted(last):
        if last[k] > prev:
            batches.append(last[k] - prev)
        prev = last[k]
    ex = [("poured_lost", "", int(float(ins)) - int(nflow)), ("sim_time_s", "", float(t)),
          ("ke_per_grain_J", "", float(ke)), ("steps", "", int(step)),
          ("short_batches", "", short), ("pour_end_s", "", pour_end), ("loop_s", "", sum(loops))]
    ex += batch_rows(batches)
    if m3:
        ex += [("nper", "", int(m3.group(1))), ("nfreq", "", int(m3.group(2)))]
    return ex, float(ke) < 1e-12


def ours_extra(d):
    m = {}
    with open(os.path.join(d, "metrics.csv")) as f:
        for row in csv.reader(f):
            if len(row) == 2:
                m[row[0]] = row[1]
    ex = [("poured_lost", "", int(float(m["left_domain"]))), ("sim_time_s", "", float(m["simulated_s"])),
          ("ke_per_grain_J", "", float(m["ke_per_particle_J"])), ("steps", "", int(float(m["steps"]))),
          ("cpu_s", "", float(m["cpu_s"])), ("pour_end_s", "", float(m["pour_end_s"]))]
    out = open(os.path.join(d, "stdout.txt")).read() if os.path.exists(os.path.join(d, "stdout.txt")) else ""
    short = {int(k): int(n) for k, n in re.findall(r"fix pour: batch (\d+) placed (\d+) of (?:\d+)", out)}
    nper = re.search(r"placed \d+ of (\d+)", out)
    nper = int(nper.group(1)) if nper else 0
    if not nper and "pour_nper" in m:   # no short batch (rained): pile_2d's own record
        nper = int(float(m["pour_nper"]))
    ex.append(("short_batches", "", len(short)))
    batches, tot, k = [], 0, 1
    while nper and tot < int(float(m["poured"])):
        n = min(short.get(k, nper), int(float(m["poured"])) - tot)
        batches.append(n)
        tot += n
        k += 1
    ex += batch_rows(batches)
    if "pour_nper" in m:
        ex += [("nper", "", int(float(m["pour_nper"]))), ("nfreq", "", int(float(m["pour_nfreq"])))]
    names = {"H_P": "H_P_over_dp", "R_P": "R_P_over_dp", "phi_r": "angle_of_repose_deg",
             "core_packing": "core_packing", "coordination": "coordination"}
    for k, name in names.items():
        if name in m:
            ex.append(("metricscsv_" + k, "", float(m[name])))
    return ex, m.get("stop_reason", "") == "settled"


def batch_rows(batches):
    """Grains placed per fix-pour batch (the last, partial one left out)."""
    full = batches[:-1]
    if not full:
        return []
    return [("batch_first", "", full[0]), ("batch_mean", "", float(np.mean(full))), ("batches", "", len(batches))]


def parse_seeds(s):
    out = []
    for part in s.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def past(stop_at):
    if not stop_at:
        return False
    now = datetime.now(timezone.utc)
    hh, mm = map(int, stop_at.split(":"))
    return (now.hour, now.minute) >= (hh, mm)


def run(args):
    sumdir = os.path.join(ROOT, "docs", "data", "lammps-compare", args.protocol)
    deck = os.path.join(ROOT, "benchmarks", "lammps", "in.pile2d_pour_" + args.protocol)
    codes = [c for c in args.codes.split(",")]
    for s in parse_seeds(args.seeds):
        for code in codes:
            summ = os.path.join(sumdir, "%s_%d.csv" % (code, s))
            if os.path.exists(summ):
                continue
            raw = os.path.join(args.raw, args.protocol, "%s_%d" % (code, s))
            done = os.path.join(raw, "done")
            if not os.path.exists(done):
                if past(args.stop_at):
                    print("stop-at %s passed: not starting %s seed %d" % (args.stop_at, code, s), flush=True)
                    return
                os.makedirs(raw, exist_ok=True)
                t0 = time.time()
                if code == "lammps":
                    cmd = ["lmp", "-in", deck, "-var", "seed", str(100000 + s), "-var", "npour",
                           str(args.particles), "-var", "out", raw, "-log", os.path.join(raw, "log.lammps"),
                           "-screen", "none"]
                else:
                    cmd = [os.path.join(ROOT, "build", "examples", "pile_2d"), "--source", args.protocol,
                           "--particles", str(args.particles), "--seed", str(s), "--out", raw]
                print("%s: %s seed %d ..." % (datetime.now(timezone.utc).strftime("%H:%M:%S"), code, s), flush=True)
                with open(os.path.join(raw, "stdout.txt"), "w") as out:
                    rc = subprocess.call(cmd, cwd=raw, stdout=out, stderr=subprocess.STDOUT)
                if rc != 0:
                    print("  failed rc=%d (see %s)" % (rc, raw), flush=True)
                    continue
                with open(os.path.join(raw, "wall_s.txt"), "w") as f:
                    f.write("%.1f\n" % (time.time() - t0))
                open(done, "w").close()
            try:
                if code == "lammps":
                    extra, rest = lammps_extra(raw, REGION_HEIGHT[args.protocol])
                    pk = read_lammps(raw)
                else:
                    extra, rest = ours_extra(raw)
                    pk = read_ours(raw)
            except Exception as e:  # keep the ensemble going; the raw output stays for a rerun
                print("  cannot summarise %s: %r" % (raw, e), flush=True)
                continue
            wall = float(open(os.path.join(raw, "wall_s.txt")).read()) if os.path.exists(
                os.path.join(raw, "wall_s.txt")) else float("nan")
            extra = [e for e in extra if e[0] != "poured_lost"] + [e for e in extra if e[0] == "poured_lost"]
            extra.append(("wall_s", "", wall))
            extra.append(("at_rest", "", int(rest)))
            rows = summarise(pk, extra)
            write_summary(summ, rows)
            d = {q: v for q, x, v in rows if x == ""}
            print("  %s seed %d: H_P %.2f R_P %.2f phi_r %.2f core %.4f Z %.3f rest %d wall %.0f s" % (
                code, s, d["H_P"], d["R_P"], d["phi_r"], d["core_packing"], d["coordination"], rest, wall),
                flush=True)


# ------------------------------------------------------------------ comparing
def load(sumdir, code):
    piles = []
    for p in sorted(glob.glob(os.path.join(sumdir, code + "_*.csv"))):
        sc, prof = {}, {}
        with open(p) as f:
            for row in csv.DictReader(f):
                v = float(row["value"]) if row["value"] not in ("", "nan") else float("nan")
                if row["x"] == "":
                    sc[row["quantity"]] = v
                else:
                    prof.setdefault(row["quantity"], {})[float(row["x"])] = v
        piles.append((p, sc, prof))
    return piles


def mse(vals):
    v = np.array([x for x in vals if not math.isnan(x)])
    if len(v) == 0:
        return float("nan"), float("nan"), 0
    return v.mean(), (v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan")), len(v)


PROFILE_BINS = [(0, 5), (5, 15), (15, 25), (25, 35), (35, 45), (45, 55), (55, 65), (65, 75), (75, 85)]


def profile_scalars(prof, name):
    """Per pile: the symmetrised profile averaged over |x| bins, and its dip ratio."""
    p = prof.get(name, {})
    out = {}
    for lo, hi in PROFILE_BINS:
        vals = [p[x] for x in p if lo <= abs(x) < hi and not math.isnan(p[x])]
        out["%s |x| %d-%d" % (name, lo, hi)] = np.mean(vals) if vals else float("nan")
    centre = out["%s |x| 0-5" % name]
    peak = max(v for k, v in out.items() if not math.isnan(v))
    out["%s centre/max" % name] = centre / peak if peak > 0 else float("nan")
    return out


def compare(args):
    sumdir = os.path.join(ROOT, "docs", "data", "lammps-compare", args.protocol)
    L = load(sumdir, "lammps")
    O = load(sumdir, "ours")
    print("protocol (%s): %d LAMMPS piles, %d grainline piles (%s)" % (args.protocol, len(L), len(O), sumdir))
    if not L or not O:
        return
    for piles in (L, O):
        for _, sc, prof in piles:
            for name in ("base_stress", "rw_exact"):
                sc.update(profile_scalars(prof, name))
            for x, v in prof.get("angle_hist", {}).items():
                sc["angle_hist %d-%d deg" % (x, x + 15)] = v
    keys = SCALARS + ["angle_hist %d-%d deg" % (a, a + 15) for a in ANGLE_BINS[:-1]]
    for name in ("base_stress", "rw_exact"):
        keys += ["%s |x| %d-%d" % (name, lo, hi) for lo, hi in PROFILE_BINS] + ["%s centre/max" % name]
    verdict_keys = set(["H_P", "R_P", "phi_r", "core_packing", "coordination", "coordination_nr", "fabric_a",
                        "fabric_vert", "base_stress centre/max", "rw_exact centre/max"])
    rows = []
    for k in keys:
        ml, sl, nl = mse([sc.get(k, float("nan")) for _, sc, _ in L])
        mo, so, no = mse([sc.get(k, float("nan")) for _, sc, _ in O])
        cse = math.hypot(sl, so)
        z = (mo - ml) / cse if cse > 0 else float("nan")
        if k in ("resting", "poured_lost", "base_load_over_TW", "rw_stranded_over_TW", "batch_first", "batch_mean",
                 "pour_end_s"):
            verdict = "(info)"
        else:
            verdict = ("agree" if abs(z) <= 2 else "DISAGREE") if not math.isnan(z) else "n/a"
            if k not in verdict_keys:
                verdict = verdict.lower() + " (band)"
        rows.append((k, ml, sl, nl, mo, so, no, mo - ml, z, verdict))
    # check of the reimplemented metrics against pile_2d's own metrics.csv
    dmax = {}
    for _, sc, _ in O:
        for k in ("H_P", "R_P", "phi_r", "core_packing", "coordination"):
            if "metricscsv_" + k in sc:
                dmax[k] = max(dmax.get(k, 0.0), abs(sc[k] - sc["metricscsv_" + k]))
    ex = {}
    for code, piles in (("lammps", L), ("ours", O)):
        for k in ("wall_s", "sim_time_s", "pour_end_s", "steps", "short_batches", "batches", "batch_first",
                  "batch_mean", "cpu_s", "loop_s", "at_rest", "ke_per_grain_J", "nper", "nfreq"):
            ex[(code, k)] = mse([sc.get(k, float("nan")) for _, sc, _ in piles])
    if args.write_doc:
        md = ["| quantity | LAMMPS (n=%d) | grainline (n=%d) | grainline − LAMMPS | in combined SE | verdict |" % (len(L), len(O)),
              "|---|---|---|---|---|---|"]
        for k, ml, sl, nl, mo, so, no, dd, z, v in rows:
            md.append("| %s | %.4g ± %.2g | %.4g ± %.2g | %+.3g | %+.2f | %s |" % (k, ml, sl, mo, so, dd, z, v))
        md.append("")
        md.append("Reimplemented metrics against `pile_2d`'s metrics.csv, largest |difference| over the grainline piles: " +
                  ", ".join("%s %.2g" % kv for kv in dmax.items()) + ".")
        md.append("")
        md.append("| run figure | LAMMPS | grainline |")
        md.append("|---|---|---|")
        for k in ("wall_s", "cpu_s", "loop_s", "sim_time_s", "pour_end_s", "steps", "batches", "short_batches",
                  "batch_first", "batch_mean", "ke_per_grain_J", "at_rest", "nper", "nfreq"):
            if not ex[("lammps", k)][2] and not ex[("ours", k)][2]:
                continue   # not recorded (nper, nfreq: summaries from before they were)
            cells = []
            for code in ("lammps", "ours"):
                m, sd, n = ex[(code, k)]
                fmt = "%.6g ± %.2g (n=%d)" if k in ("nper", "nfreq") else "%.4g ± %.2g (n=%d)"
                cells.append(fmt % (m, sd, n) if n else "—")
            md.append("| %s | %s | %s |" % (k, cells[0], cells[1]))
        doc = os.path.join(ROOT, "docs", "deposition.md")
        text = open(doc).read()
        b, e = "<!-- compare-%s:begin -->" % args.protocol, "<!-- compare-%s:end -->" % args.protocol
        i, j = text.index(b) + len(b), text.index(e)
        text = text[:i] + "\n" + "\n".join(md) + "\n" + text[j:]
        open(doc, "w").write(text)
        print("table written into", doc)
    if args.markdown:
        print("| quantity | LAMMPS (n=%d) | grainline (n=%d) | grainline − LAMMPS | in combined SE | verdict |" % (len(L), len(O)))
        print("|---|---|---|---|---|---|")
        for k, ml, sl, nl, mo, so, no, dd, z, v in rows:
            print("| %s | %.4g ± %.2g | %.4g ± %.2g | %+.3g | %+.1f | %s |" % (k, ml, sl, mo, so, dd, z, v))
    else:
        print("%-28s %22s %22s %10s %7s  %s" % ("quantity", "LAMMPS mean±SE (n)", "ours mean±SE (n)", "diff", "z", "verdict"))
        for k, ml, sl, nl, mo, so, no, dd, z, v in rows:
            print("%-28s %12.5g ±%7.2g (%d) %12.5g ±%7.2g (%d) %+10.3g %+7.2f  %s" % (k, ml, sl, nl, mo, so, no, dd, z, v))
    print("reimplemented metrics vs pile_2d metrics.csv, max |diff| over grainline piles:",
          ", ".join("%s %.2g" % kv for kv in dmax.items()))
    for (code, k), (m, s, n) in sorted(ex.items()):
        if n:
            print("run %-6s %-14s %.4g ± %.2g (n=%d)" % (code, k, m, s, n))


def plot(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sumdir = os.path.join(ROOT, "docs", "data", "lammps-compare", args.protocol)
    ens = {"LAMMPS fix pour": load(sumdir, "lammps"), "grainline fix-pour inserter": load(sumdir, "ours")}
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    xs = np.arange(0, XMAX + 1)
    for (label, piles), col in zip(ens.items(), ("C0", "C3")):
        if not piles:
            continue
        for a, name in zip(ax[:2], ("base_stress", "rw_exact")):
            # symmetrised per pile, then mean and SE over piles
            per = np.array([[np.nanmean([prof[name].get(float(x), np.nan), prof[name].get(float(-x), np.nan)])
                             for x in xs] for _, _, prof in piles])
            m = np.nanmean(per, axis=0)
            se = np.nanstd(per, axis=0, ddof=1) / np.sqrt(len(per)) if len(per) > 1 else 0 * m
            a.plot(xs, m, color=col, label="%s (n=%d)" % (label, len(per)))
            a.fill_between(xs, m - 2 * se, m + 2 * se, color=col, alpha=0.25, lw=0)
        h = np.array([[prof["angle_hist"][float(lo)] for lo in ANGLE_BINS[:-1]] for _, _, prof in piles])
        m = h.mean(axis=0)
        se = h.std(axis=0, ddof=1) / np.sqrt(len(h)) if len(h) > 1 else 0 * m
        ax[2].errorbar(ANGLE_BINS[:-1] + 7.5 + (-1 if col == "C0" else 1), m, yerr=2 * se, fmt="o", color=col,
                       label="%s (n=%d)" % (label, len(h)))
    ax[0].set_title("DEM base stress, 7-sphere window (mean, band ±2 SE)")
    ax[1].set_title("exact random walk on each code's network")
    for a in ax[:2]:
        a.set_xlabel("|x| / d_p")
        a.set_ylabel("σ d_p / T_W")
        a.set_xlim(0, 90)
    ax[2].set_title("contact angles (grain–grain), ±2 SE")
    ax[2].set_xlabel("angle of n from horizontal (deg)")
    ax[2].set_ylabel("fraction of contacts per 15° bin")
    for a in ax:
        a.legend(fontsize=8)
    name = "rained" if args.protocol == "rained" else "protocol (%s)" % args.protocol
    fig.suptitle("2D pile, %s, 2 000 grains: LAMMPS vs grainline" % name)
    fig.tight_layout()
    out = args.out or os.path.join(ROOT, "docs", "figures", "lammps_compare_%s.png" % args.protocol)
    fig.savefig(out, dpi=110)
    print("wrote", out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--protocol", default="a", choices=PROTOCOLS)
    r.add_argument("--seeds", default="1-8")
    r.add_argument("--codes", default="lammps,ours")
    r.add_argument("--particles", type=int, default=2000)
    r.add_argument("--raw", default="/work/lc-raw")
    r.add_argument("--stop-at", default="")
    c = sub.add_parser("compare")
    c.add_argument("--protocol", default="a", choices=PROTOCOLS)
    c.add_argument("--markdown", action="store_true")
    c.add_argument("--write-doc", action="store_true",
                   help="replace the table between <!-- compare-P:begin/end --> in docs/deposition.md")
    q = sub.add_parser("plot")
    q.add_argument("--protocol", default="a", choices=PROTOCOLS)
    q.add_argument("--out", default="")
    a = ap.parse_args()
    {"run": run, "compare": compare, "plot": plot}[a.cmd](a)


if __name__ == "__main__":
    main()
