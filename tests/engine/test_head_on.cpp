// Head-on collisions against the closed forms of SPEC §3.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "../support/collisions.hpp"

using namespace grainline;
using namespace grainline::contact;
using grainline::test::head_on;

namespace {
const double k_m = sphere_mass(0.005, 2500);
}

TEST_CASE_TEMPLATE("head-on (Hooke): restitution = exp(-gamma t_c/2) and contact time = t_c, all three sets",
                   Dim, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // At dt = t_c/1000 the half-step velocities in the force give the LAMMPS O(dt) deficit of
  // ~0.02 % in e (SPEC §3a); the interpolated contact time is second order. Tolerances:
  // 0.1 % on e (5x the expected deficit), 0.1 % on t_c.
  for (const auto& p : {ContactParams::paper_default(), ContactParams::paper_soft(), ContactParams::paper_stiff()}) {
    const HookeHistory law(p);
    const double tc = hooke_collision_time(p.kn, p.gamma_n, 0.5 * k_m);
    const auto r = head_on<D>(law, tc / 1000);
    CHECK(r.restitution == doctest::Approx(hooke_restitution(p.kn, p.gamma_n, 0.5 * k_m)).epsilon(1e-3));
    CHECK(r.contact_time == doctest::Approx(tc).epsilon(1e-3));
  }
}

TEST_CASE("head-on (Hooke): the restitution deficit is the LAMMPS O(dt) one (-0.39 % at t_c/50)") {
  // SPEC §3a quotes -0.39 % at t_c/50, -0.09 % at t_c/200, -0.02 % at t_c/1000 (LAMMPS,
  // touch mid-step). Same integrator ordering, so the same numbers to 0.03 percentage points.
  const auto p = ContactParams::paper_default();
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, 0.5 * k_m);
  const double e0 = hooke_restitution(p.kn, p.gamma_n, 0.5 * k_m);
  const double expected[] = {-0.39, -0.09, -0.02};
  const int n[] = {50, 200, 1000};
  for (int c = 0; c < 3; ++c) {
    const auto r = head_on<2>(law, tc / n[c]);
    CHECK(100 * (r.restitution / e0 - 1) == doctest::Approx(expected[c]).epsilon(0).scale(1).epsilon(0.03));
  }
}

TEST_CASE("head-on (Hooke): a fixed partner enters as infinitely heavy (t_c = 3.640e-4 s, e = 0.6063)") {
  const auto p = ContactParams::paper_default();
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, p.gamma_n, k_m);
  const auto r = head_on<3>(law, tc / 1000, 0.005, 1.0, /*fixed_partner=*/true);
  CHECK(r.contact_time == doctest::Approx(3.640e-4).epsilon(1e-3));
  CHECK(r.restitution == doctest::Approx(0.6063).epsilon(1e-3));
}

TEST_CASE("head-on: restitution-based damping gives the asked e for unequal masses") {
  // Constant gamma gives e depending on m_eff (polydisperse pitfall); ContactParams::
  // restitution sets gamma per pair. Radii 0.8 and 1.2 d_p/2 (mass ratio 3.4).
  ContactParams p = ContactParams::paper_default();
  p.restitution = 0.7;
  const HookeHistory law(p);
  SimulationOptions<2> o;
  o.gravity.setZero();
  const double r1 = 0.004, r2 = 0.006;
  const double m1 = sphere_mass(r1, 2500), m2 = sphere_mass(r2, 2500);
  const double meff = m1 * m2 / (m1 + m2);
  const double tc = hooke_collision_time(p.kn, hooke_gamma_for_restitution(0.7, p.kn, meff), meff);
  Simulation<2> sim(law, tc / 2000, o);
  sim.add_particle(Vec2(-r1 - 1e-4, 0), r1, Role::bulk, Vec2(1, 0));
  sim.add_particle(Vec2(r2, 0), r2, Role::bulk, Vec2(0, 0));
  sim.run(static_cast<std::uint64_t>(4 * (1e-4 / 1.0 + tc) / (tc / 2000)));
  const auto& q = sim.particles();
  // 0.1 %: the O(dt) deficit at t_c/2000 is ~0.01 %.
  CHECK((q.v[1] - q.v[0]).x() / 1.0 == doctest::Approx(0.7).epsilon(1e-3));
}

namespace {
// Largest |E(t) - E(0)| / E(0) during an elastic head-on collision, E = kinetic + spring
// energy at whole steps (the integrator's own velocities).
template <int D, class S>
double max_energy_error(const HookeHistory& law, double dt) {
  SimulationOptions<D> o;
  o.gravity.setZero();
  o.energy_check_every = 0;
  Simulation<D, HookeHistory, S> sim(law, dt, o);
  Vec<D> e0 = Vec<D>::Zero();
  e0[0] = 1;
  const double r = 0.005, gap = 2 * 20.5 * dt;
  sim.add_particle(-(r + gap / 2) * e0, r, Role::bulk, e0);
  sim.add_particle((r + gap / 2) * e0, r, Role::bulk, -e0);
  sim.run(0);
  const double E0 = sim.energy().mechanical();
  double worst = 0;
  for (int s = 0; s < 41 + static_cast<int>(2 * 2.6e-4 / dt); ++s) {
    sim.run(1);
    const auto e = sim.energy();
    worst = std::max(worst, std::abs(e.kinetic() + e.elastic - E0) / E0);
  }
  return worst;
}
}  // namespace

TEST_CASE_TEMPLATE("elastic head-on (gamma = 0): energy error of velocity Verlet is O(dt^2), symplectic Euler O(dt)",
                   Dim, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  ContactParams p = ContactParams::paper_default();
  p.gamma_n = 0;
  p.gamma_t = 0;
  const HookeHistory law(p);
  const double tc = hooke_collision_time(p.kn, 0, 0.5 * k_m);
  std::vector<double> vv, se, after;
  for (int n : {20, 40, 80, 160}) {
    vv.push_back(max_energy_error<D, integrate::VelocityVerlet>(law, tc / n));
    se.push_back(max_energy_error<D, integrate::SymplecticEuler>(law, tc / n));
    const auto r = head_on<D>(law, tc / n);
    after.push_back(std::abs(1 - r.restitution * r.restitution));
  }
  // Observed order from successive halvings of dt. The error constants are smooth in
  // (omega dt)^2, so from n = 20 the observed order is within 0.2 of the asymptotic one.
  for (std::size_t k = 1; k < vv.size(); ++k) {
    CHECK(std::log2(vv[k - 1] / vv[k]) == doctest::Approx(2.0).epsilon(0.1));
    CHECK(std::log2(se[k - 1] / se[k]) == doctest::Approx(1.0).epsilon(0.2));
    // After the collision the error is even smaller: a touch mid-step makes the discrete
    // collision time-symmetric, and the kinetic energy comes back to O(dt^4).
    CHECK(std::log2(after[k - 1] / after[k]) == doctest::Approx(4.0).epsilon(0.05));
  }
}

TEST_CASE_TEMPLATE("head-on (Hertz): undamped contact time = 2.9432 delta_max / v and e = 1", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // LAMMPS gran/hertz/history with gamma = 0: F = k_n sqrt(R_eff) delta^{3/2}. The contact
  // time of the closed form at impact speed 2 v0 = 2 m/s; dt = t_c/2000 makes the
  // integration error ~1e-6, so 1e-3 is a safe margin for the interpolated touch and
  // separation times; e = 1 to 1e-4 (energy is conserved to O(dt^2)).
  ContactParams p = ContactParams::paper_stiff();
  p.gamma_n = p.gamma_t = 0;
  const HertzHistory law(p);
  const double r = 0.005, meff = 0.5 * k_m, reff = 0.5 * r;
  const double tc = hertz_collision_time(p.kn, reff, meff, 2.0);
  const auto res = head_on<D>(law, tc / 2000, r, 1.0);
  CHECK(res.contact_time == doctest::Approx(tc).epsilon(1e-3));
  CHECK(res.restitution == doctest::Approx(1.0).epsilon(1e-4));
}
