// Static equilibrium and the 2D <-> 3D correspondence.
#include <doctest/doctest.h>

#include <cmath>

#include "../support/collisions.hpp"

using namespace grainline;
using namespace grainline::contact;

TEST_CASE_TEMPLATE("column: each contact carries the weight of the particles above it", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // 10 touching spheres on one fixed base sphere, in a vertical line. After the dashpots
  // have damped the start-up oscillation the column is in equilibrium to rounding: contact
  // k carries (10 - k) m g. The pair dashpots damp a chain mode like stiffness-proportional
  // damping, rate gamma m_eff omega^2 / (2 k): ~15 /s for the slowest mode of 10 particles,
  // so 2 s leave a relative residue ~e^-30. Tolerance 1e-9 relative; lateral (tangential)
  // forces vanish by symmetry.
  const auto p = ContactParams::paper_default();
  const double r = 0.005, m = sphere_mass(r, 2500);
  const double dt = hooke_collision_time(p.kn, p.gamma_n, m / 2) / 50;
  Simulation<D> sim(HookeHistory(p), dt);
  sim.add_particle(Vec<D>::Zero(), r, Role::base);
  for (int k = 1; k <= 10; ++k) sim.add_particle(k * 2 * r * up<D>(), r);
  sim.run(static_cast<std::uint64_t>(2.0 / dt));
  CHECK(sim.kinetic_energy() < 1e-20);
  const auto net = sim.network();
  REQUIRE(net.contacts.size() == 10);
  const double g = 9.81;
  for (const auto& c : net.contacts) {
    // the lower particle of the pair (smaller height)
    const int lower = net.position[c.a][D - 1] < net.position[c.b][D - 1] ? c.a : c.b;
    const int k = static_cast<int>(std::lround(net.position[lower][D - 1] / (2 * r)));
    CHECK(c.fn == doctest::Approx((10 - k) * m * g).epsilon(1e-9));
    CHECK(c.ft.norm() < 1e-12 * m * g);
  }
}

TEST_CASE_TEMPLATE("column on a plane floor: the floor carries the whole weight", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const auto p = ContactParams::paper_default();
  const double r = 0.005, m = sphere_mass(r, 2500);
  const double dt = hooke_collision_time(p.kn, p.gamma_n, m / 2) / 50;
  Simulation<D> sim(HookeHistory(p), dt);
  sim.add_wall(PlaneWall<D>::floor(0.0, p));
  for (int k = 0; k < 5; ++k) sim.add_particle((r + k * 2 * r) * up<D>(), r);
  sim.run(static_cast<std::uint64_t>(2.0 / dt));
  const auto net = sim.network();
  double floor = 0;
  for (const auto& c : net.contacts)
    if (c.with_plane()) floor += c.fn;
  CHECK(floor == doctest::Approx(5 * m * 9.81).epsilon(1e-9));
}

TEST_CASE("2D equals 3D confined to a plane: frictional oblique collision with spin") {
  // The same collision in true 2D and in 3D with everything in the z = 0 plane (spin
  // along z): both must give the same outcome to rounding (1e-12 relative). Operations
  // differ in order (2D spin is a scalar), so not bit for bit.
  const auto p = ContactParams::paper_default();
  const double r1 = 0.004, r2 = 0.006;
  const double dt = 1e-6;
  SimulationOptions<2> o2;
  SimulationOptions<3> o3;
  o2.gravity.setZero();  // 2D gravity is along -y, 3D along -z: leave it out of this check
  o3.gravity.setZero();
  Simulation<2> s2(HookeHistory(p), dt, o2);
  Simulation<3> s3(HookeHistory(p), dt, o3);
  s2.add_particle(Vec2(0, 0), r1, Role::bulk, Vec2(1.0, 0.3));
  s2.add_particle(Vec2(0.0125, 0.004), r2, Role::bulk, Vec2(-0.5, 0.1));
  s3.add_particle(Vec3(0, 0, 0), r1, Role::bulk, Vec3(1.0, 0.3, 0));
  s3.add_particle(Vec3(0.0125, 0.004, 0), r2, Role::bulk, Vec3(-0.5, 0.1, 0));
  s2.set_spin(0, 40.0);
  s3.set_spin(0, Vec3(0, 0, 40.0));
  s2.run(3000);
  s3.run(3000);
  const auto& a = s2.particles();
  const auto& b = s3.particles();
  for (int i = 0; i < 2; ++i) {
    CHECK(a.v[i].x() == doctest::Approx(b.v[i].x()).epsilon(1e-12));
    CHECK(a.v[i].y() == doctest::Approx(b.v[i].y()).epsilon(1e-12));
    CHECK(b.v[i].z() == 0.0);
    CHECK(a.w[i] == doctest::Approx(b.w[i].z()).epsilon(1e-12));
    CHECK(b.w[i].x() == 0.0);
    CHECK(b.w[i].y() == 0.0);
  }
  CHECK(std::abs(a.w[1]) > 1.0);  // the collision really transferred spin
}
