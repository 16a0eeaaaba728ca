// Paired speed-against-accuracy study (issue 19, docs/speed-accuracy.md): every setting is
// run on the same realizations as its reference (same seed, so the same fix-pour insertion
// sequence: the diameters are drawn in the same order; only the knob changes), one small
// CSV file per finished run, skipped when present, so the study resumes where it stopped.
// scripts/paired_stats.py forms the paired differences and their standard errors.
//
//   study_paired --study timestep|stiffness|hertz|hertz_e|hertz_guard|sleep|neighbor|analysis|walks|contact|hertz_restitution [--seeds S] [--particles N] [--out DIR]
//                [--only SETTING]
//
// timestep:  velocity Verlet at dt = t_c/N, N in {5, 10, 20, 50, 100, 200} (reference 200),
//            symplectic Euler at 50, Gear predictor-corrector at N in {20, 25, 35, 50} (20 is refused by
//            the construction check: the chart shows what the user is told).
// stiffness: linear k_n = 1e4, 1e6 (paper sets), mu = 0.25, 0.75, Hertz 1e6 (paper), each at
//            t_c/50 of its set; the reference is velocity Verlet at t_c/50 of the default set
//            (the run "vv_N50" of the time-step study, the same file).
// hertz:     Hertz at k_n = 2e6 N/m^2 in the protocol's scene (against vv_N50), and the paper's
//            Hertz 1e6 with the source lowered to 15 d_p against the linear default in the same
//            lowered scene (vv_N50_low); Hertz at dt = t_c/50 of its 3 m/s collision time
//            (PROTOCOL.md, amendment of 2026-12-17 14:25).
// hertz_e:   Hertz 2e6 (guard 0.5) and 1e6 (guard 0.8) with gamma_n matched to the linear
//            default's restitution at 3 m/s (amendment of 14:53), against vv_N50.
// hertz_guard: the paper's Hertz 1e6 in the protocol's scene with the overlap guard at 0.8
//            of a radius (amendment of 14:27), against vv_N50.
// sleep:     skipping settled work (SleepOptions) with its default thresholds and two looser
//            sets (those of study_sleep), and "sleep_off" (all defaults: the reference pile
//            poured again, which must equal vv_N50 bit for bit); observables at the end of the
//            pour and settle, then 0.2 s more at rest, CPU-timed apart (rest_cpu_s).
// neighbor:  skin 0.025, 0.05, 0.2, 0.4 d_p and the cell sort off ("sort0"), measured; the
//            k-d tree and free flight off at 0.1 d_p, with the sort (every 50 rebuilds) and
//            without it, which are exact (identity checks: see PROTOCOL.md, amendment of
//            2026-12-17 11:17). Reference for both: "vv_N50" (the defaults).
// analysis:  the default pile of each seed poured again ("analysis_pile", which must equal
//            sleep_off) and its contact lines computed at every streamline step / scheme and
//            field cell size (PROTOCOL.md, amendment of 11:58): one file analysis_s<seed>.csv
//            with a row per setting (perfect pairing: the same pile).
// walks:     the default pile of each seed poured again ("walks_pile", which must equal
//            sleep_off) and, on its network, the Monte Carlo RW at 1 ... 300 walks per particle
//            against the exact RW (amendment of 14:33): one file walks_s<seed>.csv.
// hertz_restitution: head-on restitution and contact time of a d_p grain on a fixed one at
//            0.1 ... 3 m/s, linear default against Hertz 1e6 and 2e6 (amendment of 14:52).
// contact:   head-on restitution and contact time against the closed forms, and the energy
//            ledger of a 100-grain drop, for every integrator and N (deterministic, no seeds).
//
// Per pile: CPU s of the pour and settle; H_P, R_P, phi_r, core packing fraction,
// coordination (all and non-rattlers), fabric of the bulk-bulk contact normals (anisotropy
// 2 (l1 - l2) / (l1 + l2) of <n n>, its principal angle, <n_y^2>), mean outward tilt of R
// under the slopes, stranded weight of the exact RW, and the base-stress profiles (7 d_p
// windows) from the DEM loads and from the exact random walk on the final network.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../tests/support/collisions.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/analysis/streamline.hpp"
#include "grainline/integrate/gear.hpp"
#include "grainline/io/replace_file.hpp"
#include "support/study_piles.hpp"

using namespace grainline;

namespace {

struct Setting {
  std::string name;
  std::string stepper;  // vv, euler, gear
  std::string law;      // hooke, hertz
  double n = 50;        // steps per collision
  contact::ContactParams params = contact::ContactParams::paper_default();
  int max_seed = 1 << 30;  // expensive exploratory settings run on the first seeds only
  SleepOptions sleep{};
  double skin_dp = 0.1;
  NeighborMethod neighbor = NeighborMethod::cell_list;
  bool free_flight = true;
  std::uint32_t sort_every = 50;
  double rest_time = 0;  // s of extra run at rest after the pile is taken, CPU-timed apart
  double source_bottom = 0;  // d_p above the base; 0 = the protocol's (45 for narrow source (b))
  double max_overlap = 0;    // SimulationOptions::max_overlap_fraction; 0 = the library's (0.5)
  int min_seed = 1;          // exploratory settings may run on a few chosen seeds only
  double hertz_dt = 0;       // > 0: dt (s) given directly (an overdamped linear formula has no t_c)
};

// Steps per collision for PileConfig (which takes dt from the linear formula at p.kn) such
// that dt = t_c/50 with t_c the head-on Hertz collision time of two d_p grains at 3 m/s,
// the landing speed from the source (PROTOCOL.md, amendment of 14:25).
double hertz_steps(const contact::ContactParams& p) {
  const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
  const double tc_lin = contact::hooke_collision_time(p.kn, p.gamma_n, 0.5 * m);
  const double tc = contact::hertz_collision_time(p.kn, 0.25 * k_paper_diameter, 0.5 * m, 3.0);
  return 50 * tc_lin / tc;
}

// Head-on restitution of a d_p grain on a fixed d_p grain at v (no gravity), dt = t_c/200.
double restitution_on_base(const contact::ContactParams& p, bool hertz, double v) {
  const double r = 0.5 * k_paper_diameter, m = sphere_mass(r, k_paper_density);
  if (!hertz) {
    const double tc = contact::hooke_collision_time(p.kn, p.gamma_n, m);
    return test::head_on<2, contact::HookeHistory, integrate::VelocityVerlet>(contact::HookeHistory(p), tc / 200, r,
                                                                              v, true, 20)
        .restitution;
  }
  const double tc = contact::hertz_collision_time(p.kn, 0.5 * r, m, v);
  return test::head_on<2, contact::HertzHistory, integrate::VelocityVerlet>(contact::HertzHistory(p), tc / 200, r, v,
                                                                            true, 20)
      .restitution;
}

// The Hertz set of k_n whose restitution at 3 m/s (restitution_on_base) equals the linear
// default's (amendment of 14:53): bisection on log gamma_n, to 1e-4 in e.
contact::ContactParams hertz_matched(double kn) {
  const double target = restitution_on_base(contact::ContactParams::paper_default(), false, 3.0);
  double lo = std::log(1e2), hi = std::log(1e8);  // e(lo) > target > e(hi)
  contact::ContactParams p = contact::ContactParams::from_kn(kn, std::exp(lo));
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    p = contact::ContactParams::from_kn(kn, std::exp(mid));
    const double e = restitution_on_base(p, true, 3.0);
    if (std::abs(e - target) < 1e-4) break;
    (e > target ? lo : hi) = mid;
  }
  return p;
}

std::vector<Setting> settings_for(const std::string& study) {
  std::vector<Setting> s;
  if (study == "timestep") {
    for (int n : {200, 100, 50, 20, 10, 5}) s.push_back({"vv_N" + std::to_string(n), "vv", "hooke", double(n)});
    s.push_back({"euler_N50", "euler", "hooke", 50});
    s.push_back({"gear_N50", "gear", "hooke", 50});
    // t_c/25 is accepted but the pile never comes to rest (20 s limit, 50 CPU s): 2 seeds.
    s.push_back({"gear_N25", "gear", "hooke", 25});
    s.back().max_seed = 2;
    // Where between t_c/25 (never at rest) and t_c/50 (at rest) Gear's piles settle.
    s.push_back({"gear_N35", "gear", "hooke", 35});
    s.back().max_seed = 2;
    s.push_back({"gear_N20", "gear", "hooke", 20});  // refused by the construction check
  } else if (study == "stiffness") {
    s.push_back({"vv_N50", "vv", "hooke", 50});
    s.push_back({"k1e4", "vv", "hooke", 50, contact::ContactParams::paper_soft()});
    s.push_back({"k1e6", "vv", "hooke", 50, contact::ContactParams::paper_stiff()});
    auto p = contact::ContactParams::paper_default();
    p.mu = 0.25;
    s.push_back({"mu0.25", "vv", "hooke", 50, p});
    p.mu = 0.75;
    s.push_back({"mu0.75", "vv", "hooke", 50, p});
    s.push_back({"hertz1e6", "vv", "hertz", 50, contact::ContactParams::paper_stiff()});
  } else if (study == "hertz") {
    // Hertz against linear where the guard lets Hertz land (amendment of 14:25): k_n = 2e6
    // N/m^2 in the protocol's scene (reference vv_N50), and the paper's 1e6 with the source
    // lowered to 15 d_p, against the linear default in the same lowered scene.
    const auto h2 = contact::ContactParams::from_kn(2e6, 8698);
    s.push_back({"hertz2e6", "vv", "hertz", hertz_steps(h2), h2});
    s.push_back({"vv_N50_low", "vv", "hooke", 50});
    s.back().source_bottom = 15;
    const auto h1 = contact::ContactParams::paper_stiff();
    s.push_back({"hertz1e6_low", "vv", "hertz", hertz_steps(h1), h1});
    s.back().source_bottom = 15;
  } else if (study == "hertz_e") {
    // Hertz at the linear default's restitution (amendment of 14:53).
    const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
    const auto h2 = hertz_matched(2e6);
    s.push_back({"hertz2e6_e", "vv", "hertz", 50, h2});
    s.back().hertz_dt = contact::hertz_collision_time(2e6, 0.25 * k_paper_diameter, 0.5 * m, 3.0) / 50;
    const auto h1 = hertz_matched(1e6);
    s.push_back({"hertz1e6_e_guard80", "vv", "hertz", 50, h1});
    s.back().hertz_dt = contact::hertz_collision_time(1e6, 0.25 * k_paper_diameter, 0.5 * m, 3.0) / 50;
    s.back().max_overlap = 0.8;
  } else if (study == "hertz_guard") {
    // The paper's Hertz set in the protocol's scene, the overlap guard at 0.8 of a radius
    // (amendment of 14:27: LAMMPS, which the paper ran, has no guard).
    const auto h1 = contact::ContactParams::paper_stiff();
    s.push_back({"hertz1e6_guard80", "vv", "hertz", hertz_steps(h1), h1});
    s.back().max_overlap = 0.8;
    // Exploratory (amendment of 14:32): the same at the linear-formula dt (22x smaller), seeds 4-5.
    s.push_back({"hertz1e6_guard80_dtlin", "vv", "hertz", 50, h1});
    s.back().max_overlap = 0.8;
    s.back().min_seed = 4;
    s.back().max_seed = 5;
  } else if (study == "sleep") {
    // The threshold sets of study_sleep: the default, "loose" and "very loose".
    const std::pair<const char*, SleepOptions> sets[] = {{"sleep_off", SleepOptions{}},
                                                         {"sleep_default", SleepOptions{true, 1e-4, 0.02, 0.01}},
                                                         {"sleep_loose", SleepOptions{true, 1e-3, 0.01, 0.05}},
                                                         {"sleep_vloose", SleepOptions{true, 3e-3, 0.005, 0.10}}};
    for (const auto& [name, so] : sets) {
      s.push_back({name, "vv", "hooke", 50});
      s.back().sleep = so;
      s.back().rest_time = 0.2;
    }
  } else if (study == "neighbor") {
    for (double skin : {0.025, 0.05, 0.2, 0.4}) {
      char name[32];
      std::snprintf(name, sizeof name, "skin%g", skin);
      s.push_back({name, "vv", "hooke", 50});
      s.back().skin_dp = skin;
    }
    s.push_back({"sort0", "vv", "hooke", 50});
    s.back().sort_every = 0;
    for (std::uint32_t sort : {50u, 0u}) {
      const std::string suffix = sort ? "" : "_sort0";
      s.push_back({"kd0.1" + suffix, "vv", "hooke", 50});
      s.back().neighbor = NeighborMethod::kd_tree;
      s.back().sort_every = sort;
      s.push_back({"ffoff0.1" + suffix, "vv", "hooke", 50});
      s.back().free_flight = false;
      s.back().sort_every = sort;
    }
  } else {
    program::usage_fail("--study ", study, " (timestep, stiffness, hertz, hertz_e, hertz_guard, sleep, neighbor, analysis, walks, contact or hertz_restitution)");
  }
  return s;
}

// The batch inserter avoids grains that could touch its region, and the grains of the last
// batch are still there (just below the bottom) when it fires: which draws it rejects then
// depends on the dynamics. Waiting until no grain is within reach of the region makes its
// draws depend on the seed alone: the same grains at the same places for every setting.
template <class Inner>
struct PairedInserter {
  Inner& inner;
  double bottom;  // the region's lower edge, m
  double r_max;   // the largest radius the inserter draws, m
  template <class Sim>
  std::size_t maybe_insert(Sim& sim) {
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.is_fixed(i) && p.x[i].y() > bottom - p.radius[i] - r_max) return 0;
    return inner.maybe_insert(sim);
  }
  bool done() const { return inner.done(); }
  std::uint64_t inserted() const { return inner.inserted(); }
};

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string join(const std::vector<double>& v) {
  std::string s;
  char buf[32];
  for (std::size_t k = 0; k < v.size(); ++k) {
    std::snprintf(buf, sizeof buf, k ? " %.6g" : "%.6g", v[k]);
    s += buf;
  }
  return s;
}

const char* k_header =
    "setting,seed,particles,ok,error,settled,cpu_s,steps,sim_time,poured,removed,bulk,radius_fingerprint,H_P_dp,R_P_dp,phi_r_deg,"
    "core_packing,coordination,coordination_nr,fabric_anisotropy,fabric_angle_deg,fabric_nyy,r_tilt_deg,"
    "rw_stranded_fraction,profile_x_dp,profile_dem,profile_rw,rebuilds,rest_cpu_s,asleep\n";

// The scene of make_pile_2d with the overlap guard at `max_overlap` (> 0): the same
// simulation (options, dt, law, seed) built again with that one option changed, and the
// base copied; the inserter is the scene's own.
// With dt > 0 the simulation takes that dt (the scene is built with the default contact set,
// which the inserter does not use, and the law's set is put in with the rebuild).
template <class Law, class Stepper>
auto make_pile(const deposition::PileConfig& c, double max_overlap, double dt = 0) {
  auto cs = c;
  if (dt > 0) cs.contact = contact::ContactParams::paper_default();
  auto dep = deposition::make_pile_2d<Law, Stepper>(cs);
  if (max_overlap <= 0 && dt <= 0) return dep;
  auto o = dep.sim.options();
  if (max_overlap > 0) o.max_overlap_fraction = max_overlap;
  Simulation<2, Law, Stepper> sim(Law(c.contact), dt > 0 ? dt : dep.sim.dt(), o);
  sim.rng().reseed(c.seed);
  const auto& p = dep.sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) sim.add_particle(p.x[i], p.radius[i], p.role[i]);
  return decltype(dep){std::move(sim), std::move(dep.inserter), dep.base_top, dep.d, dep.description};
}

// Called with the pile at the end of the pour and settle (the analysis study).
using PileHook = std::function<void(const analysis::ContactNetwork<2>&, double base_top)>;

// One pour of a setting, as the summary row needs it.
struct PileRun {
  bool ok = true, settled = false;
  std::string err;
  double cpu = 0, sim_time = 0, rest_cpu = NAN;
  std::uint64_t steps = 0, rebuilds = 0, asleep = 0, poured = 0, removed = 0;
  analysis::ContactNetwork<2> net;  // the pile at the end of the pour and settle
  double base_top = 0;
  std::vector<double> radius_by_id;  // every grain's radius by id as it was poured
};

template <class Law, class Stepper>
PileRun pour_pile(const Setting& st, int seed, int particles) {
  deposition::PileConfig c;
  c.particles = static_cast<std::uint64_t>(particles);
  c.steps_per_collision = st.n;
  c.seed = static_cast<std::uint64_t>(seed);
  c.contact = st.params;
  c.sleep = st.sleep;
  c.skin = st.skin_dp;
  c.neighbor = st.neighbor;
  c.free_flight = st.free_flight;
  c.sort_every_rebuilds = st.sort_every;
  c.source = deposition::PileSource::narrow_b;
  c.source_bottom = st.source_bottom;
  // The batch protocol (SPEC §5: the next batch once the region is clear): its random
  // draws do not depend on the dynamics, so paired runs pour the same grains at the same
  // places. Fix pour tests overlaps against grains still near the region, which differ
  // between settings, and its short batches then shift the random stream (measured: no
  // pair of a first trial kept the same radii sequence).
  c.inserter = deposition::InserterKind::batch;
  PileRun r;
  try {
    auto dep = make_pile<Law, Stepper>(c, st.max_overlap, st.hertz_dt);
    deposition::PourOptions po;
    po.time_limit = 20.0;
    // Every grain's radius by id as it is poured (grains that later leave the domain
    // included): the fingerprint of the insertion sequence.
    po.progress = [&](double, std::uint64_t, double) {
      const auto& ps = dep.sim.particles();
      for (std::size_t i = 0; i < ps.size(); ++i) {
        const auto id = ps.id[i];
        if (id >= r.radius_by_id.size()) r.radius_by_id.resize(id + 1, 0.0);
        r.radius_by_id[id] = ps.radius[i];
      }
    };
    const double t0 = cpu_seconds();
    const double bottom = (st.source_bottom > 0 ? st.source_bottom : 45.0) * k_paper_diameter;
    PairedInserter<decltype(dep.inserter)> ins{dep.inserter, bottom,
                                               0.5 * c.sizes.max_diameter() * 1.0001};
    const auto res = deposition::pour_and_settle(dep.sim, ins, po);
    r.cpu = cpu_seconds() - t0;
    r.steps = res.steps;
    r.sim_time = res.sim_time;
    r.poured = res.poured;
    r.removed = res.removed;
    r.settled = res.reason == deposition::StopReason::settled;
    r.rebuilds = dep.sim.rebuild_count();
    r.net = dep.sim.network();  // the pile at the end of the pour and settle, as for the reference
    r.base_top = dep.base_top;
    if (st.rest_time > 0) {
      const double t1 = cpu_seconds();
      dep.sim.run(static_cast<std::uint64_t>(st.rest_time / dep.sim.dt()));
      r.rest_cpu = cpu_seconds() - t1;
      r.asleep = dep.sim.asleep_count();
    }
  } catch (const grainline::Error& e) {
    r.ok = false;
    r.err = e.what();
    for (auto& ch : r.err)
      if (ch == ',' || ch == '"' || ch == '\n') ch = ';';
  }
  return r;
}

// The run's file: k_header and its one row (the observables of the pile, empty if it failed).
std::string pile_row(const Setting& st, int seed, int particles, const PileRun& r) {
  std::ostringstream f;
  f << k_header;
  f.precision(10);
  f << st.name << ',' << seed << ',' << particles << ',' << r.ok << ',' << r.err << ',' << r.settled << ',' << r.cpu
    << ',' << r.steps << ',' << r.sim_time << ',' << r.poured << ',' << r.removed << ',';
  if (!r.ok) {
    f << ",,,,,,,,,,,,,,,,,,\n";
    return f.str();
  }
  const auto& net = r.net;
  const double d = k_paper_diameter;
  const auto shape = analysis::pile_shape(net, r.base_top);
  std::size_t bulk = 0;
  for (std::size_t i = 0; i < net.size(); ++i) bulk += net.role[i] == Role::bulk;
  double fp = 0;
  for (std::size_t id = 0; id < r.radius_by_id.size(); ++id)
    fp += r.radius_by_id[id] / d * static_cast<double>(1 + id % 997);
  // Fabric of the bulk-bulk contact normals.
  double fxx = 0, fyy = 0, fxy = 0;
  for (const auto& ct : net.contacts) {
    if (ct.b < 0 || net.role[ct.a] != Role::bulk || net.role[ct.b] != Role::bulk) continue;
    const Vec2 n = ct.normal.normalized();
    fxx += n.x() * n.x(), fyy += n.y() * n.y(), fxy += n.x() * n.y();
  }
  const double tr = fxx + fyy;
  const double aniso = tr > 0 ? 2 * std::sqrt((fxx - fyy) * (fxx - fyy) + 4 * fxy * fxy) / tr : NAN;
  const double ang = 0.5 * std::atan2(2 * fxy, fxx - fyy) * 180 / k_pi;
  // Mean outward tilt of R (degrees from the downward vertical, positive away from the
  // axis) of bulk particles under the slopes: |x| in [0.1, 0.7] R_P, below H_P / 2.
  const auto R = analysis::contact_vectors(net);
  double tilt = 0;
  int nt = 0;
  for (std::size_t i = 0; i < net.size(); ++i) {
    if (net.role[i] != Role::bulk || R.r[i].squaredNorm() == 0) continue;
    const double ax = std::abs(net.position[i].x()), y = net.position[i].y() - r.base_top;
    if (ax < 0.1 * shape.radius || ax > 0.7 * shape.radius || y > 0.5 * shape.height) continue;
    const double out = net.position[i].x() > 0 ? R.r[i].x() : -R.r[i].x();
    tilt += std::atan2(out, -R.r[i].y()) * 180 / k_pi;
    ++nt;
  }
  const auto rw = analysis::random_walk_exact(net);
  const auto coords = bench::base_coords(net);
  analysis::BaseStressOptions<2> bo;
  bo.axis = analysis::Lateral<2>(0.0);
  const auto prw = analysis::base_stress_profile(net, std::span<const double>(rw.boundary_load), coords, bo).value;
  const auto pdem = bench::base_stress(net, coords);
  std::vector<double> xs;
  for (double x : coords) xs.push_back(x / d);
  f << bulk << ',' << fp << ',' << shape.height / d << ',' << shape.radius / d << ',' << shape.angle_deg << ','
    << shape.core_packing << ',' << shape.coordination << ',' << shape.coordination_non_rattlers << ',' << aniso
    << ',' << ang << ',' << fyy / (tr > 0 ? tr : 1) << ',' << (nt ? tilt / nt : NAN) << ','
    << rw.stranded_weight() / rw.source_weight << ',' << join(xs) << ',' << join(pdem) << ',' << join(prw) << ','
    << r.rebuilds << ',';
  if (st.rest_time > 0) f << r.rest_cpu << ',' << r.asleep;
  else f << ',';
  f << '\n';
  return f.str();
}

template <class Law, class Stepper>
void run_pile(const Setting& st, int seed, int particles, const std::string& path, const PileHook& hook = {}) {
  const PileRun r = pour_pile<Law, Stepper>(st, seed, particles);
  io::replace_file(path, pile_row(st, seed, particles, r));  // whole or not at all: a kill loses no summary
  if (r.ok && hook) hook(r.net, r.base_top);
  std::printf("  %-14s seed %3d: %s cpu %.1f s, steps %llu, rebuilds %llu%s%s\n", st.name.c_str(), seed,
              r.ok ? "ok" : "FAILED", r.cpu, static_cast<unsigned long long>(r.steps),
              static_cast<unsigned long long>(r.rebuilds),
              st.rest_time > 0 && r.ok ? (", rest " + std::to_string(r.rest_cpu) + " s, asleep " + std::to_string(r.asleep)).c_str() : "",
              r.ok ? "" : (" (" + r.err.substr(0, 160) + ")").c_str());
  std::fflush(stdout);
}

void run_setting(const Setting& st, int seed, int particles, const std::string& path) {
  if (st.law == "hertz") return run_pile<contact::HertzHistory, integrate::VelocityVerlet>(st, seed, particles, path);
  if (st.stepper == "euler") return run_pile<contact::HookeHistory, integrate::SymplecticEuler>(st, seed, particles, path);
  if (st.stepper == "gear") return run_pile<contact::HookeHistory, integrate::Gear<2>>(st, seed, particles, path);
  run_pile<contact::HookeHistory, integrate::VelocityVerlet>(st, seed, particles, path);
}

// ---- analysis knobs: contact lines of one pile at every streamline step and cell size
struct AnalysisSetting {
  std::string name;
  double cell_dp;     // field cell, d_p
  double step_cells;  // streamline step, cells
  analysis::Scheme scheme;
};

std::vector<AnalysisSetting> analysis_settings() {
  using analysis::Scheme;
  return {{"rk4_h0.05", 1, 0.05, Scheme::rk4}, {"rk4_h0.1", 1, 0.1, Scheme::rk4},  {"rk4_h0.2", 1, 0.2, Scheme::rk4},
          {"rk4_h0.5", 1, 0.5, Scheme::rk4},   {"rk4_h1", 1, 1.0, Scheme::rk4},    {"rk2_h0.2", 1, 0.2, Scheme::rk2},
          {"euler_h0.2", 1, 0.2, Scheme::euler}, {"cell1", 1, 0.2, Scheme::rk4},  {"cell0.5", 0.5, 0.2, Scheme::rk4},
          {"cell2", 2, 0.2, Scheme::rk4},       {"cell3.5", 3.5, 0.2, Scheme::rk4}};
}

struct LineStats {
  std::size_t lines = 0, used = 0;
  double reach = NAN, tilt = NAN, drift = NAN, length = NAN;
};

// Bins R on square cells of `cell` (edges at x = 0 and the base top, covering the bulk),
// traces one contact line per column from the top valid cell, and summarises the lines.
LineStats contact_lines(const analysis::ContactNetwork<2>& net, std::span<const Vec2> R, double base_top,
                        const AnalysisSetting& a) {
  const double d = k_paper_diameter, cell = a.cell_dp * d;
  Vec2 lo(INFINITY, base_top), hi(-INFINITY, base_top);
  for (std::size_t i = 0; i < net.size(); ++i)
    if (net.role[i] == Role::bulk) lo.x() = std::min(lo.x(), net.position[i].x()), hi = hi.cwiseMax(net.position[i]);
  const auto grid = analysis::Grid<2>::covering(lo, hi, Vec2(cell, cell), Vec2(0.0, base_top));
  analysis::VectorField<analysis::Cartesian<2>> field(grid, analysis::Cartesian<2>{});
  analysis::bin_vectors(field, net, R);
  const analysis::GridSampler<2> sampler(field, 1);
  const auto seeds = analysis::seeds_along_top(sampler, 1);
  analysis::TraceOptions opt;
  opt.scheme = a.scheme;
  opt.step = a.step_cells * cell;
  const auto set = analysis::trace_streamlines<2>(sampler, std::span<const Vec2>(seeds), opt);
  LineStats out;
  out.lines = set.lines.size();
  double reach = 0, tilt = 0, drift = 0, length = 0;
  for (const auto& l : set.lines) {
    if (l.points.empty()) continue;
    const Vec2 p0 = l.points.front(), pe = l.points.back();
    if (pe.y() - base_top < 2 * d) reach += 1;
    if (std::abs(p0.x()) <= cell || p0.y() - pe.y() < d) continue;
    const double s = p0.x() > 0 ? 1.0 : -1.0;
    tilt += std::atan2(s * (pe.x() - p0.x()), p0.y() - pe.y()) * 180 / k_pi;
    drift += s * (pe.x() - p0.x()) / d;
    length += l.length / d;
    ++out.used;
  }
  if (out.lines) out.reach = reach / static_cast<double>(out.lines);
  if (out.used) {
    const double n = static_cast<double>(out.used);
    out.tilt = tilt / n, out.drift = drift / n, out.length = length / n;
  }
  return out;
}

void analysis_rows(const analysis::ContactNetwork<2>& net, double base_top, int seed, const std::string& path) {
  const auto R = analysis::contact_vectors(net);
  std::ostringstream f;  // written whole or not at all (replace_file): a kill loses no summary
  f << "setting,seed,cell_dp,step_cells,scheme,cpu_s,lines,used,reach_fraction,tilt_deg,drift_dp,length_dp\n";
  f.precision(10);
  for (const auto& a : analysis_settings()) {
    LineStats r;
    int reps = 0;
    const double t0 = cpu_seconds();
    do {  // repeated until >= 0.05 CPU s, so that the clock resolves it
      r = contact_lines(net, std::span<const Vec2>(R.r), base_top, a);
      ++reps;
    } while (cpu_seconds() - t0 < 0.05);
    const double cpu = (cpu_seconds() - t0) / reps;
    const char* scheme = a.scheme == analysis::Scheme::rk4 ? "rk4" : (a.scheme == analysis::Scheme::rk2 ? "rk2" : "euler");
    f << a.name << ',' << seed << ',' << a.cell_dp << ',' << a.step_cells << ',' << scheme << ',' << cpu << ','
      << r.lines << ',' << r.used << ',' << r.reach << ',' << r.tilt << ',' << r.drift << ',' << r.length << '\n';
  }
  io::replace_file(path, f.str());
}

// ---- walks per particle of the Monte Carlo RW, on one pile's network (amendment of 14:33)
const int k_walks[] = {1, 3, 10, 25, 100, 300};

void walks_rows(const analysis::ContactNetwork<2>& net, int seed, const std::string& path) {
  const analysis::DownwardGraph<2> g(net);
  const auto coords = bench::base_coords(net);
  analysis::BaseStressOptions<2> bo;
  bo.axis = analysis::Lateral<2>(0.0);
  auto profile = [&](const analysis::RandomWalkResult& r) {
    return analysis::base_stress_profile(net, std::span<const double>(r.boundary_load), coords, bo).value;
  };
  // Repeated until >= 0.05 CPU s, so that the clock resolves it; the last result is kept.
  auto timed = [](auto&& f) {
    int reps = 0;
    const double t0 = cpu_seconds();
    analysis::RandomWalkResult r;
    do {
      r = f();
      ++reps;
    } while (cpu_seconds() - t0 < 0.05);
    return std::make_pair(r, (cpu_seconds() - t0) / reps);
  };
  const auto [ex, ex_cpu] = timed([&] { return analysis::random_walk_exact(net, g); });
  const auto pex = profile(ex);
  double den = 0;
  for (double x : pex)
    if (std::isfinite(x)) den += x * x;
  const double ex_stranded = ex.stranded_weight() / ex.source_weight;
  std::ostringstream f;  // written whole or not at all (replace_file): a kill loses no summary
  f << "setting,seed,walks_per_source,cpu_s,exact_cpu_s,profile_err,stranded_err,exact_stranded_fraction\n";
  f.precision(10);
  for (int w : k_walks) {
    analysis::MonteCarloOptions mo;
    mo.walks_per_source = w;
    mo.seed = static_cast<std::uint64_t>(seed);
    const auto [mc, cpu] = timed([&] { return analysis::random_walk_monte_carlo(net, g, mo); });
    const auto pmc = profile(mc);
    double num = 0;
    for (std::size_t k = 0; k < pmc.size() && k < pex.size(); ++k)
      if (std::isfinite(pmc[k]) && std::isfinite(pex[k])) num += (pmc[k] - pex[k]) * (pmc[k] - pex[k]);
    f << "mc_w" << w << ',' << seed << ',' << w << ',' << cpu << ',' << ex_cpu << ',' << std::sqrt(num / den) << ','
      << mc.stranded_weight() / mc.source_weight - ex_stranded << ',' << ex_stranded << '\n';
  }
  io::replace_file(path, f.str());
}

// ---- contact-level: head-on and the drop's ledger (deterministic)
template <class Stepper>
double drop_balance(double n) {
  const auto params = contact::ContactParams::paper_default();
  const double d = k_paper_diameter;
  SimulationOptions<2> o;
  o.track_energy = true;
  o.sort_every_rebuilds = 0;
  o.domain = Domain<2>::box(Vec2(-40 * d, -5 * d), Vec2(40 * d, 40 * d));
  const double dt = deposition::paper_dt(params, d, o.density, n);
  Simulation<2, contact::HookeHistory, Stepper> sim(contact::HookeHistory(params), dt, o);
  for (const auto& x : base_line_2d(71, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
  Rng rng(7);
  for (int k = 0; k < 100; ++k) {
    const double x = ((k % 10) - 4.5) * 1.2 * d + 0.05 * d * (rng.uniform() - 0.5);
    sim.add_particle(Vec2(x, (2 + (k / 10) * 1.2) * d), 0.5 * d * (0.9 + 0.1 * rng.uniform()));
  }
  sim.run(0);
  const double e0 = sim.energy().total_with_dissipation();
  sim.run(static_cast<std::uint64_t>(0.15 / dt));
  const auto e = sim.energy();
  if (sim.removed().total > 0) return NAN;
  return std::abs(e.total_with_dissipation() - e0) / (e.dissipated_normal + e.dissipated_tangential);
}

template <class Stepper>
void contact_row(std::ofstream& f, const char* name, double n) {
  const auto p = contact::ContactParams::paper_default();
  const double m = sphere_mass(0.5 * k_paper_diameter, k_paper_density);
  const double tc = contact::hooke_collision_time(p.kn, p.gamma_n, 0.5 * m);
  const double e0 = contact::hooke_restitution(p.kn, p.gamma_n, 0.5 * m);
  double e = NAN, t = NAN, bal = NAN;
  std::string err;
  try {
    const auto r = test::head_on<2, contact::HookeHistory, Stepper>(contact::HookeHistory(p), tc / n,
                                                                    0.5 * k_paper_diameter, 1.0, false, 3);
    e = r.restitution / e0 - 1, t = r.contact_time / tc - 1;
    bal = drop_balance<Stepper>(n);
  } catch (const grainline::Error& ex) {
    err = ex.what();
    for (auto& ch : err)
      if (ch == ',' || ch == '"' || ch == '\n') ch = ';';
  }
  f << name << ',' << n << ',' << e << ',' << t << ',' << bal << ',' << err << '\n';
  std::printf("%-16s N %5g: e err %+.3e, t_c err %+.3e, ledger %.3e %s\n", name, n, e, t, bal, err.c_str());
}

}  // namespace

static int main_body(int argc, char** argv) {
  std::string study, out = "docs/speed-accuracy/paired", only;
  int seeds = 12, particles = 600;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) program::usage_fail(k, " needs a value");
      return argv[++i];
    };
    if (k == "--study") study = val();
    else if (k == "--out") out = val();
    else if (k == "--only") only = val();
    else if (k == "--seeds") seeds = static_cast<int>(program::parse_integer(k, val(), 1, 100000));
    else if (k == "--particles") particles = static_cast<int>(program::parse_integer(k, val(), 10, 100000000));
    else program::usage_fail("unknown option ", k);
  }
  std::filesystem::create_directories(out);
  if (study == "contact") {
    std::ofstream f(out + "/contact.csv");
    f.precision(8);
    f << "integrator,N,restitution_rel_error,contact_time_rel_error,drop_ledger_balance,error\n";
    for (double n : {5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0}) {
      contact_row<integrate::VelocityVerlet>(f, "velocity-verlet", n);
      contact_row<integrate::SymplecticEuler>(f, "symplectic-euler", n);
      contact_row<integrate::Gear<2>>(f, "gear-pc5", n);
    }
    return 0;
  }
  if (study == "hertz_restitution") {  // amendment of 14:52: head-on on a fixed base grain, no gravity
    std::ofstream f(out + "/hertz_restitution.csv");
    f.precision(8);
    f << "law,kn,gamma_n,impact_speed_m_s,dt_s,restitution,contact_time_s\n";
    const double r = 0.5 * k_paper_diameter, m = sphere_mass(r, k_paper_density);
    // m_eff and R_eff of a grain on a fixed partner: the moving grain's mass, half its radius
    // for equal radii (R_eff = r1 r2 / (r1 + r2)); the collision times below use those.
    for (double v : {0.1, 0.3, 1.0, 3.0}) {
      const auto lin = contact::ContactParams::paper_default();
      const double tcl = contact::hooke_collision_time(lin.kn, lin.gamma_n, m);
      const auto a = test::head_on<2, contact::HookeHistory, integrate::VelocityVerlet>(contact::HookeHistory(lin),
                                                                                        tcl / 200, r, v, true, 20);
      f << "hooke," << lin.kn << ',' << lin.gamma_n << ',' << v << ',' << tcl / 200 << ',' << a.restitution << ','
        << a.contact_time << '\n';
      std::printf("hooke 1e5     v %.1f m/s: e %.4f, t_c %.3e s\n", v, a.restitution, a.contact_time);
      for (double kn : {1e6, 2e6}) {
        const auto h = contact::ContactParams::from_kn(kn, 8698);
        const double tch = contact::hertz_collision_time(kn, 0.5 * r, m, v);
        const auto b = test::head_on<2, contact::HertzHistory, integrate::VelocityVerlet>(contact::HertzHistory(h),
                                                                                          tch / 200, r, v, true, 20);
        f << "hertz," << kn << ',' << h.gamma_n << ',' << v << ',' << tch / 200 << ',' << b.restitution << ','
          << b.contact_time << '\n';
        std::printf("hertz %.0e v %.1f m/s: e %.4f, t_c %.3e s\n", kn, v, b.restitution, b.contact_time);
      }
    }
    for (double kn : {1e6, 2e6}) {  // damping matched to the linear default's e at 3 m/s (amendment of 14:53)
      const auto h = hertz_matched(kn);
      for (double v : {0.1, 0.3, 1.0, 3.0}) {
        const double tch = contact::hertz_collision_time(kn, 0.5 * r, m, v);
        const auto b = test::head_on<2, contact::HertzHistory, integrate::VelocityVerlet>(contact::HertzHistory(h),
                                                                                          tch / 200, r, v, true, 20);
        f << "hertz_matched," << kn << ',' << h.gamma_n << ',' << v << ',' << tch / 200 << ',' << b.restitution << ','
          << b.contact_time << '\n';
        std::printf("hertz %.0e matched (gamma_n %.6g) v %.1f m/s: e %.4f, t_c %.3e s\n", kn, h.gamma_n, v,
                    b.restitution, b.contact_time);
      }
    }
    return 0;
  }
  if (study == "analysis") {
    const std::string dir = out + "/runs_" + std::to_string(particles);
    std::filesystem::create_directories(dir);
    Setting pile{"analysis_pile", "vv", "hooke", 50};  // today's defaults, as sleep_off
    for (int s = 1; s <= seeds; ++s) {
      const std::string path = dir + "/analysis_s" + std::to_string(s) + ".csv";
      if (std::filesystem::exists(path)) continue;
      run_pile<contact::HookeHistory, integrate::VelocityVerlet>(
          pile, s, particles, dir + "/analysis_pile_s" + std::to_string(s) + ".csv",
          [&](const analysis::ContactNetwork<2>& net, double base_top) { analysis_rows(net, base_top, s, path); });
    }
    return 0;
  }
  if (study == "walks") {
    const std::string dir = out + "/runs_" + std::to_string(particles);
    std::filesystem::create_directories(dir);
    Setting pile{"walks_pile", "vv", "hooke", 50};  // today's defaults, as sleep_off
    for (int s = 1; s <= seeds; ++s) {
      const std::string path = dir + "/walks_s" + std::to_string(s) + ".csv";
      if (std::filesystem::exists(path)) continue;
      run_pile<contact::HookeHistory, integrate::VelocityVerlet>(
          pile, s, particles, dir + "/walks_pile_s" + std::to_string(s) + ".csv",
          [&](const analysis::ContactNetwork<2>& net, double) { walks_rows(net, s, path); });
    }
    return 0;
  }
  const auto sets = settings_for(study);
  const std::string dir = out + "/runs_" + std::to_string(particles);
  std::filesystem::create_directories(dir);
  // Seeds outer, settings inner: whenever the study stops, the finished seeds are complete
  // pairs for every setting.
  for (int s = 1; s <= seeds; ++s)
    for (const auto& st : sets) {
      if ((!only.empty() && st.name != only) || s > st.max_seed || s < st.min_seed) continue;
      const std::string path = dir + "/" + st.name + "_s" + std::to_string(s) + ".csv";
      if (std::filesystem::exists(path)) continue;
      run_setting(st, s, particles, path);
    }
  return 0;
}

int main(int argc, char** argv) {
  return program::guard("study_paired", [&] { return main_body(argc, argv); });
}
