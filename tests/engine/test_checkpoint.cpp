// Checkpoints: a resumed run equals the uninterrupted one bit for bit; damaged files are
// refused with a reason.
#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
std::string tmp(const std::string& name) { return std::string(GRAINLINE_TEST_TMP_DIR) + "/" + name; }

template <int D>
Simulation<D> make_scene() {
  const auto p = ContactParams::paper_default();
  SimulationOptions<D> o;
  o.skin = 0.0005;
  o.sort_every_rebuilds = 3;
  o.track_energy = true;
  Simulation<D> sim(HookeHistory(p), 5e-6, o);
  const int n = D == 2 ? 10 : 4;
  test::box_walls(sim, n * 1.3 * 0.01, p);
  test::lattice_gas(sim, n, 0.01, 3);
  return sim;
}

std::vector<char> slurp(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}
void spit(const std::string& path, const std::vector<char>& b) {
  std::ofstream os(path, std::ios::binary | std::ios::trunc);
  os.write(b.data(), static_cast<std::streamsize>(b.size()));
}
}  // namespace

// Everything a resumed run must share with the uninterrupted one, bit for bit: step,
// positions, velocities, spins, ids and the ledger (a damaged history shows in all).
template <int D>
void check_same_state(const Simulation<D>& a, const Simulation<D>& b) {
  CHECK(b.step() == a.step());
  CHECK(b.particles().x == a.particles().x);
  CHECK(b.particles().v == a.particles().v);
  CHECK(b.particles().w == a.particles().w);
  CHECK(b.particles().id == a.particles().id);
  CHECK(b.energy().dissipated_tangential == a.energy().dissipated_tangential);
}

TEST_CASE_TEMPLATE("checkpoint: resume equals the uninterrupted run bit for bit", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Through neighbour rebuilds, spatial sorts, contact histories and the energy ledger:
  // everything that influences the next step is in the file.
  auto a = make_scene<D>();
  a.run(6000);
  const std::string path = tmp("resume" + std::to_string(D) + ".ckpt");
  a.save_checkpoint(path, {1, 2, 3});
  a.run(6000);

  std::vector<unsigned char> extra;
  auto b = Simulation<D>::load_checkpoint(path, &extra);
  CHECK(extra == std::vector<unsigned char>{1, 2, 3});
  b.run(6000);
  check_same_state(a, b);
  CHECK(a.rebuild_count() > 10);
}

TEST_CASE_TEMPLATE("checkpoint: saved right after an insertion, before the next step, resume is bit for bit", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Particles added between steps have no row in the pair list (nor a rebuild position)
  // until the next step's rebuild: the file then holds fewer pair rows than particles.
  // The loader must take that state (it used to refuse it as "rows do not match the
  // particles") and the resumed run, through the rebuild that lists the newcomers, must
  // give the positions and velocities of the uninterrupted run bit for bit. The scene
  // has contact histories (grains on each other and on the walls) at the save.
  auto a = make_scene<D>();
  a.run(3000);
  const std::size_t before = a.particles().size();
  REQUIRE(a.pair_list_size() > 0);
  const int n = D == 2 ? 10 : 4;
  test::lattice_gas(a, D == 2 ? 4 : 2, 0.01, 11, 0.2, n * 1.3 * 0.01 * 1.2);  // a batch above the others
  REQUIRE(a.particles().size() > before);
  const std::string path = tmp("inserted" + std::to_string(D) + ".ckpt");
  a.save_checkpoint(path);
  a.run(3000);

  auto b = Simulation<D>::load_checkpoint(path);
  CHECK(b.particles().size() == a.particles().size());
  b.run(3000);
  check_same_state(a, b);
}

TEST_CASE("checkpoint: truncated, corrupt or mismatched files are refused with a reason") {
  auto a = make_scene<2>();
  a.run(100);
  const std::string path = tmp("damaged.ckpt");
  a.save_checkpoint(path);
  const auto good = slurp(path);

  auto trunc = good;
  trunc.resize(good.size() / 2);
  spit(path, trunc);
  CHECK_THROWS_WITH_AS(Simulation<2>::load_checkpoint(path), doctest::Contains("truncated"), grainline::Error);

  auto flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  spit(path, flipped);
  CHECK_THROWS_WITH_AS(Simulation<2>::load_checkpoint(path), doctest::Contains("checksum"), grainline::Error);

  spit(path, std::vector<char>{'h', 'e', 'l', 'l', 'o'});
  CHECK_THROWS_WITH_AS(Simulation<2>::load_checkpoint(path), doctest::Contains("not a grainline checkpoint"),
                       grainline::Error);

  spit(path, good);
  CHECK_THROWS_WITH_AS((Simulation<2, HertzHistory>::load_checkpoint(path)), doctest::Contains("contact law"),
                       grainline::Error);
  CHECK_THROWS_WITH_AS(Simulation<3>::load_checkpoint(path), doctest::Contains("2D"), grainline::Error);
  CHECK_THROWS_WITH_AS(Simulation<2>::load_checkpoint(tmp("does-not-exist.ckpt")), doctest::Contains("cannot open"),
                       grainline::Error);
  CHECK_NOTHROW(Simulation<2>::load_checkpoint(path));
}

TEST_CASE("energy ledger: kinetic + potential + elastic + dissipated stays constant to O(dt)") {
  // A frictional box of particles falling and settling for 0.1 s. The ledger integrates
  // dashpot and slider dissipation with the half-step velocities the forces see, so the
  // balance closes to O(dt); halving dt must shrink the drift (order >= 0.8).
  auto drift = [](double dt) {
    const auto p = ContactParams::paper_default();
    SimulationOptions<2> o;
    o.track_energy = true;
    Simulation<2> sim(HookeHistory(p), dt, o);
    test::box_walls(sim, 8 * 1.3 * 0.01, p);
    test::lattice_gas(sim, 8, 0.01, 17);
    sim.run(0);
    const double e0 = sim.energy().total_with_dissipation();
    sim.run(static_cast<std::uint64_t>(0.1 / dt));
    const auto e = sim.energy();
    CHECK(e.dissipated_normal > 0);
    CHECK(e.dissipated_tangential > 0);
    const double lost = e.dissipated_normal + e.dissipated_tangential;
    return std::abs(e.total_with_dissipation() - e0) / lost;
  };
  const double d1 = drift(1e-5), d2 = drift(5e-6), d3 = drift(2.5e-6);
  MESSAGE("energy balance drift / dissipated at dt = 1e-5, 5e-6, 2.5e-6 s: ", d1, ", ", d2, ", ", d3);
  CHECK(d2 < 0.03);  // closes to 3 % of the dissipated energy at t_c/50
  CHECK(std::log2(d1 / d2) > 0.8);
  CHECK(std::log2(d2 / d3) > 0.8);
}
