// The stability guard and input validation: what the user is told when a run cannot work.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include "../support/errors.hpp"
#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const double k_m = sphere_mass(0.005, 2500);
const ContactParams k_p = ContactParams::paper_default();
const double k_tc = hooke_collision_time(k_p.kn, k_p.gamma_n, 0.5 * k_m);

using grainline::test::error_of;
}  // namespace

TEST_CASE("guard: a time step above the one-contact stability limit is refused, with dt/t_coll in the message") {
  // Limit for velocity Verlet on one undamped contact: dt < 2/omega, omega^2 = k/m_eff:
  // 2 sqrt(m/2 / k) = 0.6366 t_c(undamped), 0.634 t_c with the paper's damping.
  Simulation<2> sim(HookeHistory(k_p), 0.7 * k_tc);
  sim.add_particle(Vec2(0, 0), 0.005);
  const auto msg = error_of([&] { sim.run(1); });
  CHECK(msg.find("unstable time step") != std::string::npos);
  CHECK(msg.find("0.7 t_coll") != std::string::npos);
  CHECK(msg.find("t_coll/50") != std::string::npos);
  // The default refuses above 0.65 of that limit (0.41 t_c: packings go unstable below
  // the one-contact limit, docs/speed-accuracy.md study 2), and says which fraction.
  Simulation<2> band(HookeHistory(k_p), 0.5 * k_tc);
  band.add_particle(Vec2(0, 0), 0.005);
  CHECK(error_of([&] { band.run(1); }).find("max_dt_fraction_of_limit = 0.65") != std::string::npos);
  Simulation<2> inside(HookeHistory(k_p), 0.4 * k_tc);
  inside.add_particle(Vec2(0, 0), 0.005);
  CHECK_NOTHROW(inside.run(1));
  // With the fraction at 1, just inside the one-contact limit is accepted.
  SimulationOptions<2> loose;
  loose.max_dt_fraction_of_limit = 1.0;
  Simulation<2> ok(HookeHistory(k_p), 0.6 * k_tc, loose);
  ok.add_particle(Vec2(0, 0), 0.005);
  CHECK_NOTHROW(ok.run(1));
}

TEST_CASE("guard: a column that is unstable at dt = 0.6 t_c (inside the one-contact limit) fails loudly at run time") {
  // A chain of N spheres on a fixed one has its fastest mode at omega ~ 2 sqrt(k/m), i.e.
  // stable only for dt < ~0.45 t_c: the run must stop with a blow-up message, not NaNs.
  SimulationOptions<2> o;
  o.check_insertion_overlap = true;
  o.max_dt_fraction_of_limit = 1.0;  // the default refuses 0.6 t_c at once; test the run-time checks
  Simulation<2> sim(HookeHistory(k_p), 0.6 * k_tc, o);
  sim.add_particle(Vec2(0, 0), 0.005, Role::base);
  for (int k = 1; k <= 20; ++k) sim.add_particle(Vec2(0, k * 0.01), 0.005);
  const auto msg = error_of([&] { sim.run(200000); });
  CHECK(msg.find("blew up at step") != std::string::npos);
  CHECK(msg.find("particle id") != std::string::npos);
  CHECK(all_finite<2>(sim.particles().x[5]));  // stopped before the state became NaN
}

TEST_CASE_TEMPLATE("guard: the overlap limit names the pair that passed it, wherever it sits in a SIMD batch", V, Vec2,
                   Vec3) {
  // A row of 10 spheres, neighbours overlapping by 1e-6 m (0.02 % of the radius), but for
  // ids 6 and 7 at 5 %: contact 6 of 9, the third lane of the second batch of four. With the
  // limit at 2 % the first force pass must stop naming exactly that pair (the guard runs
  // after the batch's write-back, so the lane order and the pair indices must both hold).
  constexpr int D = static_cast<int>(V::RowsAtCompileTime);
  SimulationOptions<D> o;
  o.check_insertion_overlap = false;
  o.max_overlap_fraction = 0.02;
  Simulation<D> sim(HookeHistory(k_p), k_tc / 50, o);
  double x = 0;
  for (int k = 0; k < 10; ++k) {
    V at = V::Zero();
    at[0] = x;
    sim.add_particle(at, 0.005);
    x += 0.01 - (k == 6 ? 0.05 * 0.005 : 1e-6);
  }
  const auto msg = error_of([&] { sim.run(1); });
  CHECK(msg.find("particle id 6 and particle id 7 overlap by 5") != std::string::npos);
  CHECK(msg.find("limit 2 %") != std::string::npos);
}

TEST_CASE("guard: the same column is stable at dt = t_c/50 and comes to rest") {
  Simulation<2> sim(HookeHistory(k_p), k_tc / 50);
  sim.add_particle(Vec2(0, 0), 0.005, Role::base);
  for (int k = 1; k <= 20; ++k) sim.add_particle(Vec2(0, k * 0.01), 0.005);
  CHECK_NOTHROW(sim.run(100000));
  const double e1 = sim.kinetic_energy();
  CHECK_NOTHROW(sim.run(100000));
  CHECK(sim.kinetic_energy() < 0.1 * e1);  // still losing energy: damped, not growing
  CHECK(sim.kinetic_energy() / 20 < 1e-12);
}

TEST_CASE("guard: a NaN velocity set by hand is reported with the particle, not propagated") {
  Simulation<3> sim(HookeHistory(k_p), k_tc / 50);
  sim.add_particle(Vec3(0, 0, 0), 0.005);
  sim.add_particle(Vec3(0.1, 0, 0), 0.005);
  sim.run(1);
  sim.particles_mut().v[1] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  const auto msg = error_of([&] { sim.run(10); });
  CHECK(msg.find("non-finite") != std::string::npos);
  CHECK(msg.find("particle id 1") != std::string::npos);
}

TEST_CASE("guard: bad particles and overlapping insertions are refused with a reason") {
  Simulation<2> sim(HookeHistory(k_p), k_tc / 50);
  CHECK_THROWS_WITH_AS(sim.add_particle(Vec2(0, 0), -0.005), doctest::Contains("radius"), grainline::Error);
  CHECK_THROWS_WITH_AS(sim.add_particle(Vec2(0, 0), 0.0), doctest::Contains("radius"), grainline::Error);
  CHECK_THROWS_WITH_AS(sim.add_particle(Vec2(std::nan(""), 0), 0.005), doctest::Contains("position"), grainline::Error);
  sim.add_particle(Vec2(0, 0), 0.005);
  sim.add_particle(Vec2(0.009, 0), 0.005);  // 1 mm overlap
  const auto msg = error_of([&] { sim.run(1); });
  CHECK(msg.find("overlapping particles at insertion: ids 0 and 1") != std::string::npos);
  CHECK_THROWS_WITH_AS(Simulation<2>(HookeHistory(k_p), -1.0), doctest::Contains("dt"), grainline::Error);
}

TEST_CASE("domain: a particle that leaves through a removing bound is removed and counted, mass accounted") {
  SimulationOptions<2> o;
  o.domain = Domain<2>::box(Vec2(-0.1, -0.1), Vec2(0.1, 0.1));
  Simulation<2> sim(HookeHistory(k_p), k_tc / 50, o);
  sim.add_particle(Vec2(0, 0), 0.005);
  sim.add_particle(Vec2(0.05, 0.05), 0.004);
  const double m0 = sim.particles().mass[0] + sim.particles().mass[1];
  const double e0 = sim.energy().total_with_dissipation();
  sim.run(static_cast<std::uint64_t>(0.3 / (k_tc / 50)));  // free fall of 0.44 m: both leave
  CHECK(sim.removed().total == 2);
  CHECK(sim.particles().size() == 0);
  CHECK(sim.removed().mass == doctest::Approx(m0).epsilon(1e-15));
  // The energy they carried out is booked: the balance still closes. Verlet is exact in a
  // uniform field, so only rounding remains (1e-9 of m g times the fall height).
  const auto e = sim.energy();
  CHECK(e.mechanical() == 0.0);
  CHECK(std::abs(e.total_with_dissipation() - e0) < 1e-9 * m0 * 9.81 * 0.44);
}

TEST_CASE("domain: periodic axes wrap positions and contacts work across the seam") {
  SimulationOptions<2> o;
  o.gravity.setZero();
  o.domain.lo = Vec2(0, -1);
  o.domain.hi = Vec2(0.1, 1);
  o.domain.set(0, Bound::periodic);
  Simulation<2> sim(HookeHistory(k_p), k_tc / 200, o);
  // Two spheres approaching each other across x = 0 = 0.1.
  sim.add_particle(Vec2(0.094, 0), 0.005, Role::bulk, Vec2(1, 0));
  sim.add_particle(Vec2(0.006, 0), 0.005, Role::bulk, Vec2(-1, 0));
  sim.run(4000);
  const auto& q = sim.particles();
  CHECK(q.v[0].x() < 0);  // they bounced off each other through the seam
  CHECK(q.v[1].x() > 0);
  for (const auto& x : q.x) CHECK((x.x() >= 0 && x.x() < 0.1 + 0.01));
}
