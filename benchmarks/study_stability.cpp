// Study 2 of docs/speed-accuracy.md: the stability map. For each integrator x contact
// law (Hooke, Hertz) x parameter set (the paper's soft k_n = 1e4 and stiff k_n = 1e6) and
// three scenes (2D):
//   collision - two d_p grains head on at 3 m/s, no gravity;
//   column    - 10 grains stacked on a fixed base grain, at rest under gravity, 0.1 s;
//   pour      - 60 grains dropped from a loose lattice onto the rough base, 0.4 s;
// stable: collision restitution in (0, 1]; column and pour end with no more mechanical
// energy than they started with (contacts only dissipate), and no grain lost;
// the largest dt/t_c that stays stable, by bisection on a log scale with the guard's
// construction check switched off (so the run shows where the method really fails), and
// at the first failing dt what stopped it: the run-time guard (its message) or nothing
// (a silent failure, caught only by this program's physical check). The construction
// check's own limits are written beside it: the one-contact limit 2/omega, and the default
// refusal (SimulationOptions::max_dt_fraction_of_limit of it). t_c is the guard's: two d_p grains, Hertz at
// the guard's impact speed (5 m/s).
//   study_stability [--quick|--full] [--out DIR]
// Writes DIR/stability.csv.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "grainline/boundary/particle_wall.hpp"
#include "grainline/simulation.hpp"
#include "support/study_common.hpp"

using namespace grainline;

namespace {

enum class Scene { collision, column, pour };
const char* to_string(Scene s) {
  return s == Scene::collision ? "collision" : s == Scene::column ? "column" : "pour";
}

struct Outcome {
  bool stable = true;
  bool loud = false;    // a grainline::Error stopped the run
  std::string why;      // the guard's message, or the physical check that failed
};

constexpr double k_d = k_paper_diameter;

// Contacts only dissipate: a packing that ends with more mechanical energy than it started
// with (beyond 1 % of every grain falling one diameter) was made unstable by the time step.
template <class Sim>
void check_energy_did_not_grow(const Sim& sim, double e0, Outcome& out) {
  const double e1 = sim.energy().mechanical();
  double mgd = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (!sim.particles().is_fixed(i)) mgd += sim.particles().mass[i] * k_standard_gravity * k_d;
  if (!(e1 <= e0 + 0.01 * mgd)) {
    out.stable = false;
    out.why = "mechanical energy grew by " + std::to_string((e1 - e0) / mgd) + " x (sum m g d_p), the guard did not stop it";
  }
}

template <class Law, class Stepper>
Outcome run_scene(Scene scene, const contact::ContactParams& params, double dt, bool construction_check) {
  Outcome out;
  SimulationOptions<2> o;
  if (!construction_check) o.max_dt_fraction_of_limit = 1e9;
  try {
    if (scene == Scene::collision) {
      o.gravity.setZero();
      Simulation<2, Law, Stepper> sim(Law(params), dt, o);
      const double vrel = 3.0, gap = vrel * 3.5 * dt;
      sim.add_particle(Vec2(-0.5 * k_d - 0.5 * gap, 0), 0.5 * k_d, Role::bulk, Vec2(0.5 * vrel, 0));
      sim.add_particle(Vec2(0.5 * k_d + 0.5 * gap, 0), 0.5 * k_d, Role::bulk, Vec2(-0.5 * vrel, 0));
      // Long enough for any collision this dt can resolve: 20 t_c of the softest set.
      const auto steps = static_cast<std::uint64_t>(std::max(200.0, 0.02 / dt));
      sim.run_until([](const auto& s) { return (s.particles().x[1] - s.particles().x[0]).norm() > k_d + 1e-4 &&
                                               (s.particles().v[1] - s.particles().v[0]).x() > 0; },
                    steps);
      sim.run(2);
      const double e = (sim.particles().v[1] - sim.particles().v[0]).x() / vrel;
      if (!(e > 0 && e <= 1.0 + 1e-9)) {
        out.stable = false;
        out.why = "restitution " + std::to_string(e) + " outside (0, 1]";
      }
    } else if (scene == Scene::column) {
      Simulation<2, Law, Stepper> sim(Law(params), dt, o);
      sim.add_particle(Vec2(0, 0), 0.5 * k_d, Role::base);
      for (int k = 1; k <= 10; ++k) sim.add_particle(Vec2(0, k * k_d), 0.5 * k_d);
      sim.run(0);
      const double e0 = sim.energy().mechanical();
      sim.run(static_cast<std::uint64_t>(std::max(2000.0, 0.1 / dt)));
      check_energy_did_not_grow(sim, e0, out);
    } else {
      o.domain = Domain<2>::box(Vec2(-40 * k_d, -5 * k_d), Vec2(40 * k_d, 30 * k_d));
      Simulation<2, Law, Stepper> sim(Law(params), dt, o);
      for (const auto& x : base_line_2d(71, k_d, 0.0)) sim.add_particle(x, 0.5 * k_d, Role::base);
      Rng rng(3);
      for (int k = 0; k < 60; ++k)
        sim.add_particle(Vec2(((k % 10) - 4.5) * 1.2 * k_d + 0.05 * k_d * (rng.uniform() - 0.5), (2 + (k / 10) * 1.2) * k_d),
                         0.5 * k_d * (0.9 + 0.1 * rng.uniform()));
      sim.run(0);
      const double e0 = sim.energy().mechanical();
      sim.run(static_cast<std::uint64_t>(0.4 / dt));
      if (sim.removed().total > 0) {
        out.stable = false;
        out.why = std::to_string(sim.removed().total) + " grains left the box";
      } else {
        check_energy_did_not_grow(sim, e0, out);
      }
    }
  } catch (const grainline::Error& e) {
    out.stable = false;
    out.loud = true;
    out.why = e.what();
  }
  return out;
}

struct MapRow {
  std::string integrator, law, set, scene;
  double kn = 0, tc = 0, one_contact_limit = 0, guard_limit = 0, stable_max = 0, first_fail = 0;
  bool guard_refuses_first_fail = false;
  Outcome fail;
};

template <class Law, class Stepper>
MapRow map_one(Scene scene, const std::string& set, const contact::ContactParams& params, int iterations) {
  MapRow r;
  r.integrator = Stepper::name;
  r.law = Law::name();
  r.set = set;
  r.scene = to_string(scene);
  r.kn = params.kn;
  const double m = sphere_mass(0.5 * k_d, k_paper_density);
  const Law law(params);
  const double v_hertz = SimulationOptions<2>{}.hertz_impact_speed;
  r.tc = law.collision_time(0.5 * m, 0.25 * k_d, v_hertz);
  r.one_contact_limit = contact::verlet_critical_dt(law.stiffness(0.5 * m, 0.25 * k_d, v_hertz), 0.5 * m) / r.tc;
  // Where the construction check refuses dt with the default options.
  r.guard_limit = r.one_contact_limit * SimulationOptions<2>{}.max_dt_fraction_of_limit;
  double lo = 0.01, hi = 4.0;  // dt / t_c
  if (!run_scene<Law, Stepper>(scene, params, lo * r.tc, false).stable) hi = lo, lo = 0;
  Outcome at_hi = run_scene<Law, Stepper>(scene, params, hi * r.tc, false);
  if (at_hi.stable) {
    r.stable_max = hi;  // stable over the whole range
    r.first_fail = std::nan("");
  } else {
    for (int k = 0; k < iterations && lo > 0; ++k) {
      const double mid = std::sqrt(lo * hi);
      Outcome o = run_scene<Law, Stepper>(scene, params, mid * r.tc, false);
      if (o.stable) lo = mid;
      else hi = mid, at_hi = o;
    }
    r.stable_max = lo;
    r.first_fail = hi;
    r.fail = at_hi;
    // Would the guard as shipped (construction check on) have refused the failing dt?
    const Outcome shipped = run_scene<Law, Stepper>(scene, params, hi * r.tc, true);
    r.guard_refuses_first_fail = shipped.loud && shipped.why.find("unstable time step") != std::string::npos;
  }
  std::printf("%-17s %-20s %-5s %-9s guard %.3f  stable to %.3f  fails at %.3f: %s%s\n", r.integrator.c_str(),
              r.law.c_str(), r.set.c_str(), r.scene.c_str(), r.guard_limit, r.stable_max, r.first_fail,
              r.fail.loud ? "" : (r.fail.why.empty() ? "" : "SILENT "), r.fail.why.substr(0, 90).c_str());
  std::fflush(stdout);
  return r;
}

std::string quoted(std::string s) {
  for (auto& c : s)
    if (c == '"' || c == '\n') c = '\'';
  return '"' + s + '"';
}

}  // namespace

static int main_body(int argc, char** argv) {
  const auto a = bench::parse_study_args(argc, argv);
  const int iterations = a.full ? 14 : 9;  // log-bisection over [0.01, 4] t_c: 0.6 % / 0.04 % resolution
  std::vector<MapRow> rows;
  try {
    for (Scene s : {Scene::collision, Scene::column, Scene::pour}) {
      // Hooke: the paper's soft (1e4) and stiff (1e6) sets. Hertz (k_n in N/m^1.5, LAMMPS
      // units): k_n = 1e4 overlaps more than half a radius at 3 m/s, so its sets are the
      // paper's Hertz (1e6) and a stiffer one (1e8), damping scaled like sqrt(k_n) as in SPEC §3.
      using P = contact::ContactParams;
      for (const auto& [set, p] : {std::pair{std::string("soft"), P::paper_soft()}, std::pair{std::string("stiff"), P::paper_stiff()}}) {
        rows.push_back(map_one<contact::HookeHistory, integrate::VelocityVerlet>(s, set, p, iterations));
        rows.push_back(map_one<contact::HookeHistory, integrate::SymplecticEuler>(s, set, p, iterations));
      }
      for (const auto& [set, p] : {std::pair{std::string("soft"), P::paper_stiff()}, std::pair{std::string("stiff"), P::from_kn(1e8, 86980)}}) {
        rows.push_back(map_one<contact::HertzHistory, integrate::VelocityVerlet>(s, set, p, iterations));
        rows.push_back(map_one<contact::HertzHistory, integrate::SymplecticEuler>(s, set, p, iterations));
      }
    }
    auto csv = bench::open_csv(a, "stability.csv",
                               "study_stability: largest stable dt/t_c by log-bisection, construction check off; "
                               "2D; collision at 3 m/s, 10-grain column 0.1 s, 60-grain drop 0.4 s");
    csv << "integrator,law,set,kn,scene,tc_s,one_contact_limit_tc,guard_limit_tc,stable_max_tc,first_fail_tc,failure,"
           "guard_refuses_first_fail,message\n";
    for (const auto& r : rows)
      csv << r.integrator << ',' << r.law << ',' << r.set << ',' << r.kn << ',' << r.scene << ',' << r.tc << ','
          << r.one_contact_limit << ',' << r.guard_limit << ',' << r.stable_max << ',' << r.first_fail << ','
          << (std::isnan(r.first_fail) ? "none" : r.fail.loud ? "guard" : "silent") << ','
          << (r.guard_refuses_first_fail ? 1 : 0) << ',' << quoted(r.fail.why) << '\n';
  } catch (const grainline::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("\nwrote %s/stability.csv\n", a.out.c_str());
  return 0;
}

// Every exception (bad arguments included) as one line on stderr and exit status 1.
int main(int argc, char** argv) {
  return program::guard("study_stability", [&] { return main_body(argc, argv); });
}
