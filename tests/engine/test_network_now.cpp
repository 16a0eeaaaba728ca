// Simulation::network() describes the packing "now", including particles that are not in
// the pair list yet: before the first step, and right after an insertion batch.
#include <doctest/doctest.h>

#include "grainline/simulation.hpp"

using namespace grainline;

TEST_CASE("network(): before the first step, overlapping particles are already in contact") {
  // Two grains of radius r at distance 1.9 r: overlap 0.1 r exactly (up to rounding of the
  // positions), so the Hooke normal force is k_n * 0.1 r with no velocity (no dashpot).
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  const double r = 0.005;
  sim.add_particle(Vec2(0, 0), r);
  sim.add_particle(Vec2(1.9 * r, 0), r);
  sim.add_particle(Vec2(10 * r, 0), r);  // far away: no contact
  const auto net = sim.network();
  REQUIRE(net.size() == 3);
  REQUIRE(net.contacts.size() == 1);
  const auto& c = net.contacts[0];
  CHECK(((c.a == 0 && c.b == 1) || (c.a == 1 && c.b == 0)));
  CHECK(c.overlap == doctest::Approx(0.1 * r).epsilon(1e-12));
  CHECK(c.fn == doctest::Approx(sim.law().params().kn * 0.1 * r).epsilon(1e-12));
}

TEST_CASE("network(): a particle added after a run (no pair-list row yet) is seen, and nothing is read out of bounds") {
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  const double r = 0.005;
  sim.add_particle(Vec2(0, 0), r, Role::base);
  sim.add_particle(Vec2(2 * r - 1e-6, 0), r, Role::base);  // two fixed: never a contact
  sim.add_particle(Vec2(r, 1.7333 * r), r);                 // just above both; falls onto them
  sim.run(20000);  // 0.1 s: lands and rests on the two
  const std::size_t before = sim.network().contacts.size();
  CHECK(before == 2);
  const Vec2 below = sim.particles().x[2];
  sim.add_particle(Vec2(below.x(), below.y() + 1.99 * r), r);  // overlaps the grain below by 0.01 r
  const auto net = sim.network();
  CHECK(net.size() == 4);
  CHECK(net.contacts.size() == before + 1);
  CHECK(std::isfinite(sim.energy().elastic));
}
