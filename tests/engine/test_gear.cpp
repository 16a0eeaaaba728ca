// The Gear predictor-corrector (integrate/gear.hpp): its convergence order on a smooth
// force, its head-on restitution against the closed form, where it becomes unstable and
// what the user is told there, and the per-particle state it carries through sorting,
// removal and (refused) checkpoints.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../support/collisions.hpp"
#include "grainline/integrate/gear.hpp"

using namespace grainline;
using namespace grainline::contact;
using grainline::test::head_on;

namespace {

const double k_m = sphere_mass(0.005, 2500);

struct Oscillation {
  double position_error;  // |x(t) - cos(t)| after the run
  double energy_max;      // max over the run of E / E_0
};

// One particle on an undamped unit spring (m = k = omega = 1), x(0) = 1, for `periods`
// periods, driven through the stepper's two halves as the simulation drives them.
template <class S>
Oscillation oscillate(double wdt, int periods) {
  ParticleSet<2> p;
  p.add(Vec2(1, 0), 0.1, 1.0, Role::bulk, 0, 0.0, Vec2::Zero(), 0.4);
  S s;
  p.f[0] = -p.x[0];
  const int steps = static_cast<int>(std::round(periods * 2 * k_pi / wdt));
  double emax = 0;
  for (int n = 0; n < steps; ++n) {
    s.initial_integrate(p, wdt, integrate::NoHook{});
    p.f[0] = -p.x[0];
    s.final_integrate(p, wdt);
    const double e = (p.v[0].squaredNorm() + p.x[0].squaredNorm()) / 1.0;  // E / E_0, E_0 = 1/2
    if (!std::isfinite(e)) return {INFINITY, INFINITY};
    emax = std::max(emax, e);
    if (emax > 1e6) return {INFINITY, emax};
  }
  return {std::abs(p.x[0].x() - std::cos(steps * wdt)), emax};
}

}  // namespace

TEST_CASE("Gear: on a harmonic oscillator the error falls at 4th order or better (Verlet: 2nd)") {
  // Measured: error 5.4e-6 at omega dt = 0.1 and 2.0e-7 at 0.05 after 10 periods (ratio 26,
  // order 4.7); Verlet 4.9e-4 and 1.4e-4 (order 1.8). Required: Gear's observed order >= 4,
  // Verlet's in [1.5, 2.5], and Gear 100x more accurate than Verlet at omega dt = 0.05.
  const auto g1 = oscillate<integrate::Gear<2>>(0.1, 10), g2 = oscillate<integrate::Gear<2>>(0.05, 10);
  const auto v1 = oscillate<integrate::VelocityVerlet>(0.1, 10), v2 = oscillate<integrate::VelocityVerlet>(0.05, 10);
  const double gear_order = std::log2(g1.position_error / g2.position_error);
  const double verlet_order = std::log2(v1.position_error / v2.position_error);
  MESSAGE("observed order: Gear ", gear_order, ", Verlet ", verlet_order);
  CHECK(gear_order >= 4.0);
  CHECK(verlet_order > 1.5);
  CHECK(verlet_order < 2.5);
  CHECK(g2.position_error < 0.01 * v2.position_error);
}

TEST_CASE("Gear: an undamped spring is stable to omega dt = 0.3 and gains energy beyond 0.45 (Verlet: 2)") {
  // 200 periods. Measured E_max / E_0: 1.0001 at 0.30, 1.48 at 0.45, blow-up from ~0.75; the
  // Verlet energy stays bounded (within 100 %) up to omega dt = 1.9 (its limit is 2).
  CHECK(oscillate<integrate::Gear<2>>(0.30, 200).energy_max < 1.01);
  CHECK(oscillate<integrate::Gear<2>>(0.45, 200).energy_max > 1.2);
  const double blown = oscillate<integrate::Gear<2>>(0.80, 200).energy_max;
  CHECK((!std::isfinite(blown) || blown > 1e3));
  CHECK(oscillate<integrate::VelocityVerlet>(1.9, 200).energy_max < 2.0);
}

TEST_CASE("Gear: head-on restitution matches exp(-gamma t_c/2) within 0.05 % at t_c/50 (first order in dt)") {
  // The dashpot switches on at touch (a kink in the force), so no method is better than
  // first order in e: measured -0.034 % at t_c/50, -0.018 % at t_c/100 (Verlet -0.39 %,
  // -0.19 %). The contact time converges faster: 6.7e-6 at t_c/50, 1.2e-6 at t_c/100.
  // Tolerances: |e error| < 0.05 % at t_c/50; the error halves (ratio 1.7-2.3) when dt
  // halves; Gear's e error < 0.2 x Verlet's; |t_c error| < 2e-5 at t_c/50.
  const auto p = ContactParams::paper_default();
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, 0.5 * k_m);
  const double e0 = hooke_restitution(p.kn, p.gamma_n, 0.5 * k_m);
  const auto g50 = head_on<2, HookeHistory, integrate::Gear<2>>(law, tc / 50, 0.005, 1.0, false, 3);
  const auto g100 = head_on<2, HookeHistory, integrate::Gear<2>>(law, tc / 100, 0.005, 1.0, false, 3);
  const auto v50 = head_on<2, HookeHistory, integrate::VelocityVerlet>(law, tc / 50, 0.005, 1.0, false, 3);
  const double err50 = g50.restitution / e0 - 1, err100 = g100.restitution / e0 - 1;
  MESSAGE("Gear e error ", err50, " (t_c/50), ", err100, " (t_c/100); Verlet ", v50.restitution / e0 - 1);
  CHECK(std::abs(err50) < 5e-4);
  CHECK(err50 / err100 > 1.7);
  CHECK(err50 / err100 < 2.3);
  CHECK(std::abs(err50) < 0.2 * std::abs(v50.restitution / e0 - 1));
  CHECK(std::abs(g50.contact_time / tc - 1) < 2e-5);
  // 3D: the same numbers (one rotational DOF more, no torque head-on).
  const auto g3 = head_on<3, HookeHistory, integrate::Gear<3>>(law, tc / 50, 0.005, 1.0, false, 3);
  CHECK(g3.restitution == doctest::Approx(g50.restitution).epsilon(1e-9));
}

TEST_CASE("Gear: the construction check refuses dt above 0.031 t_c and names the integrator") {
  // 600-grain piles with Gear (docs/speed-accuracy.md) never come to rest at 0.055 t_c of the
  // lightest pair, one of two blew up at 0.039 t_c, 13 of 14 settled at 0.028 t_c; the default
  // check (0.65 of Verlet's 2/omega, times Gear::k_stability_vs_verlet = 0.075) refuses above
  // 0.031 t_c. Verlet (refused above 0.41 t_c) runs at every dt used here.
  const auto p = ContactParams::paper_default();
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, 0.5 * k_m);
  std::string msg;
  try {
    head_on<2, HookeHistory, integrate::Gear<2>>(law, tc / 25);
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK(msg.find("unstable time step") != std::string::npos);
  CHECK(msg.find("gear-pc5") != std::string::npos);
  CHECK_THROWS_AS((head_on<2, HookeHistory, integrate::Gear<2>>(law, tc / 31)), Error);  // 0.0323 t_c
  CHECK_NOTHROW(head_on<2, HookeHistory, integrate::Gear<2>>(law, tc / 34));             // 0.0294 t_c
  CHECK_NOTHROW(head_on<2, HookeHistory, integrate::VelocityVerlet>(law, tc / 10));
}

TEST_CASE("Gear: reordering carries the derivative state with its particle, removal drops it") {
  // A head-on collision, the two particles swapped mid-contact by reorder_particles: the
  // outcome (by id) is the one without the swap, to the last bits (one pair: the same sums).
  const auto p = ContactParams::paper_default();
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, 0.5 * k_m);
  auto make = [&] {
    SimulationOptions<2> o;
    o.gravity.setZero();
    o.energy_check_every = 0;
    Simulation<2, HookeHistory, integrate::Gear<2>> sim(law, tc / 50, o);
    sim.add_particle(Vec2(-0.00502, 0), 0.005, Role::bulk, Vec2(1, 0));
    sim.add_particle(Vec2(0.00502, 0), 0.005, Role::bulk, Vec2(-1, 0));
    return sim;
  };
  auto a = make(), b = make();
  a.run(40);
  b.run(40);
  b.reorder_particles({1, 0});
  a.run(200);
  b.run(200);
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t kb = b.particles().id[0] == a.particles().id[k] ? 0 : 1;
    CHECK(a.particles().v[k].x() == doctest::Approx(b.particles().v[kb].x()).epsilon(1e-12));
    CHECK(a.particles().x[k].x() == doctest::Approx(b.particles().x[kb].x()).epsilon(1e-12));
  }
  // Removal: the stepper keeps state for the particles left, and the run goes on.
  CHECK(b.remove_particles_if([](const ParticleSet<2>& ps, std::size_t i) { return ps.id[i] == 0; }) == 1);
  CHECK_NOTHROW(b.run(10));
  CHECK(b.particles().size() == 1);
}

TEST_CASE("Gear: save_checkpoint refuses (the derivative state is not in the file)") {
  SimulationOptions<2> o;
  Simulation<2, HookeHistory, integrate::Gear<2>> sim(HookeHistory(ContactParams::paper_default()), 1e-6, o);
  sim.add_particle(Vec2(0, 0), 0.005);
  sim.run(3);
  std::string msg;
  try {
    sim.save_checkpoint(std::string(GRAINLINE_TEST_TMP_DIR) + "/gear.ckpt");
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK(msg.find("gear-pc5") != std::string::npos);
  CHECK(msg.find("checkpoint") != std::string::npos);
}
