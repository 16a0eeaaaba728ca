// Skipping settled work (SleepOptions): settled particles sleep, keep their contact forces,
// and wake when touched by a moving particle.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const ContactParams k_p = ContactParams::paper_default();
const double k_r = 0.005;
const double k_m = sphere_mass(k_r, 2500);
const double k_dt = hooke_collision_time(k_p.kn, k_p.gamma_n, k_m / 2) / 50;

template <int D>
SimulationOptions<D> sleepy() {
  SimulationOptions<D> o;
  o.sleep.enabled = true;
  return o;
}

// Every contact between a sleeper and a particle that moves faster than the sleep speed
// (after the wake pass) is a violation of "a particle touched by a moving one is awake".
template <class Sim>
int sleepers_touching_movers(const Sim& sim, double speed) {
  int bad = 0;
  const auto& p = sim.particles();
  sim.for_each_contact([&](std::uint32_t i, std::int32_t j, const auto&, const auto&) {
    if (j < 0) return;
    const bool mi = p.v[i].norm() > speed, mj = p.v[j].norm() > speed;
    if ((sim.asleep(i) && mj) || (sim.asleep(j) && mi)) ++bad;
  });
  return bad;
}
}  // namespace

TEST_CASE_TEMPLATE("sleep: a resting column falls asleep and its frozen contacts still carry the weight", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  Simulation<D> sim(HookeHistory(k_p), k_dt, sleepy<D>());
  sim.add_particle(Vec<D>::Zero(), k_r, Role::base);
  for (int k = 1; k <= 10; ++k) sim.add_particle(k * 2 * k_r * up<D>(), k_r);
  sim.run(static_cast<std::uint64_t>(2.0 / k_dt));
  CHECK(sim.asleep_count() == 10);
  CHECK(sim.frozen_contact_count() == 10);  // no contact is evaluated any more
  // The network is evaluated from the state (not the cache). A particle sleeps only with
  // a net force below wake_force (1 %) of its weight, so contact k, which carries the
  // weight of the 10 - k particles above, is off by at most 1 % of that weight.
  const auto net = sim.network();
  for (const auto& c : net.contacts) {
    const int lower = net.position[c.a][D - 1] < net.position[c.b][D - 1] ? c.a : c.b;
    const int k = static_cast<int>(std::lround(net.position[lower][D - 1] / (2 * k_r)));
    CHECK(c.fn == doctest::Approx((10 - k) * k_m * 9.81).epsilon(0.01));
  }
}

TEST_CASE("sleep: off by default, nothing sleeps") {
  Simulation<2> sim(HookeHistory(k_p), k_dt);
  sim.add_particle(Vec2::Zero(), k_r, Role::base);
  sim.add_particle(Vec2(0, 2 * k_r), k_r);
  sim.run(static_cast<std::uint64_t>(0.5 / k_dt));
  CHECK(sim.asleep_count() == 0);
}

TEST_CASE_TEMPLATE("sleep: a particle dropped on a sleeping packing wakes everything it touches", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // A small box of particles settles and falls asleep; then a sphere falls onto it. At
  // every step of the impact no sleeper may touch a particle moving faster than the sleep
  // speed (the wake pass runs before the kick), and the impact must wake some sleepers.
  auto o = sleepy<D>();
  Simulation<D> sim(HookeHistory(k_p), k_dt, o);
  const int n = D == 2 ? 8 : 4;
  test::box_walls(sim, n * 1.3 * 0.01, k_p);
  test::lattice_gas(sim, n, 0.01, 7, 0.0);
  sim.run(static_cast<std::uint64_t>(1.5 / k_dt));
  const std::size_t settled = sim.asleep_count();
  CHECK(settled > sim.particles().size() / 2);
  Vec<D> top = Vec<D>::Constant(0.5 * n * 1.3 * 0.01);
  top[D - 1] = 0.0;
  for (const auto& x : sim.particles().x) top[D - 1] = std::max(top[D - 1], x[D - 1]);
  top[D - 1] += 0.03;
  sim.add_particle(top, 0.006, Role::bulk, Vec<D>(-1.0 * up<D>()));
  int bad = 0;
  std::size_t fewest = settled;
  for (int s = 0; s < 20000; ++s) {  // 0.1 s: the sphere lands after ~0.025 s
    sim.run(1);
    bad += sleepers_touching_movers(sim, o.sleep.speed);
    fewest = std::min(fewest, sim.asleep_count());
  }
  CHECK(bad == 0);
  CHECK(fewest < settled);  // the impact woke particles
}

TEST_CASE("sleep: a checkpoint with sleepers resumes bit for bit") {
  auto o = sleepy<2>();
  Simulation<2> a(HookeHistory(k_p), k_dt, o);
  test::box_walls(a, 8 * 1.3 * 0.01, k_p);
  test::lattice_gas(a, 8, 0.01, 9, 0.1);
  a.run(static_cast<std::uint64_t>(0.8 / k_dt));
  CHECK(a.asleep_count() > 0);
  const std::string path = std::string(GRAINLINE_TEST_TMP_DIR) + "/sleep.ckpt";
  a.save_checkpoint(path);
  a.run(20000);
  auto b = Simulation<2>::load_checkpoint(path);
  b.run(20000);
  CHECK(a.particles().x == b.particles().x);
  CHECK(a.asleep_count() == b.asleep_count());
}
