// Reading the state never changes a run; changing it goes through named operations that
// say what they invalidate, and an impossible edit is blamed on the edit.
#include <doctest/doctest.h>

#include <limits>

#include "../support/errors.hpp"
#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const auto k_p = ContactParams::paper_default();

// Two grains on a collision course at 45 degrees, with friction and a spin.
Simulation<2> collision() {
  Simulation<2> sim(HookeHistory(k_p), 5e-6, [] {
    SimulationOptions<2> o;
    o.gravity = Vec2::Zero();
    return o;
  }());
  sim.add_particle(Vec2(0, 0), 0.005, Role::bulk, Vec2(0.5, 0.5));
  sim.add_particle(Vec2(0.0075, 0.0075), 0.005);
  return sim;
}
}  // namespace

TEST_CASE("state: reading through particles() between steps gives the bits of one long run") {
  // particles() is const: no force is recomputed, so stepping one at a time and reading
  // must be the very same arithmetic as run(N). (Before, reading through the mutable
  // accessor recomputed forces from full-step velocities and moved a 45-degree collision's
  // restitution by +0.2 %.)
  auto a = collision();
  a.run(3000);
  auto b = collision();
  double sum = 0;
  for (int k = 0; k < 3000; ++k) {
    b.run(1);
    sum += b.particles().v[0][0];
  }
  CHECK(std::isfinite(sum));
  CHECK(b.particles().x == a.particles().x);
  CHECK(b.particles().v == a.particles().v);
  CHECK(b.particles().w == a.particles().w);
}

TEST_CASE("state: set_velocity and set_spin are the same as starting with them") {
  auto a = collision();
  auto b = collision();
  b.set_velocity(1, Vec2(-0.1, 0.0));
  b.set_spin(1, 3.0);
  a.particles_mut().v[1] = Vec2(-0.1, 0.0);
  a.particles_mut().w[1] = 3.0;
  a.run(2000);
  b.run(2000);
  CHECK(a.particles().x == b.particles().x);
  CHECK(a.particles().w == b.particles().w);
}

TEST_CASE("state: bad edits are refused, or blamed on the edit rather than the time step") {
  auto sim = collision();
  CHECK(test::error_of([&] { sim.set_velocity(5, Vec2(0, 0)); }).find("out of range") != std::string::npos);
  CHECK(test::error_of([&] { sim.set_velocity(0, Vec2(std::nan(""), 0)); }).find("finite") != std::string::npos);
  CHECK(test::error_of([&] { sim.set_spin(0, std::numeric_limits<double>::infinity()); }).find("finite") !=
        std::string::npos);

  sim.run(10);
  sim.particles_mut().v[1] = Vec2(std::numeric_limits<double>::quiet_NaN(), 0);
  auto msg = test::error_of([&] { sim.run(10); });
  CHECK(msg.find("non-finite") != std::string::npos);
  CHECK(msg.find("particles_mut()") != std::string::npos);
  CHECK(msg.find("dt") == std::string::npos);  // not blamed on the time step

  auto other = collision();
  other.particles_mut().inv_mass[1] = -1.0;
  msg = test::error_of([&] { other.run(1); });
  CHECK(msg.find("inverse mass") != std::string::npos);
}
