// Neighbour search: both methods give exactly the brute-force pair rows, with and without
// periodic axes, and contact histories survive rebuilds (results do not depend on skin).
#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "../support/scenes.hpp"
#include "grainline/neighbor/cell_list.hpp"
#include "grainline/neighbor/kdtree_search.hpp"

using namespace grainline;
using namespace grainline::neighbor;

namespace {
template <int D>
struct Cloud {
  std::vector<Vec<D>> x;
  std::vector<double> r, inv_m;
};

template <int D>
Cloud<D> random_cloud(int n, double L, std::uint64_t seed, double fixed_fraction) {
  Rng rng(seed);
  Cloud<D> c;
  for (int i = 0; i < n; ++i) {
    Vec<D> p;
    for (int k = 0; k < D; ++k) p[k] = L * rng.uniform();
    c.x.push_back(p);
    c.r.push_back(0.004 + 0.002 * rng.uniform());
    c.inv_m.push_back(rng.uniform() < fixed_fraction ? 0.0 : 1.0);
  }
  return c;
}

// All pairs i < j within r_i + r_j + skin (nearest periodic image), fixed-fixed excluded.
template <int D>
PairRows brute_force(const Cloud<D>& c, double skin, const Domain<D>& dom) {
  PairRows out;
  const ImageShifts<D> sh(dom);
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    std::vector<std::pair<std::uint32_t, std::uint8_t>> row;
    for (std::size_t j = i + 1; j < c.x.size(); ++j) {
      if (c.inv_m[i] == 0 && c.inv_m[j] == 0) continue;
      const double range = c.r[i] + c.r[j] + skin;
      for (int code = 0; code < ImageShifts<D>::count; ++code) {
        if (!dom.any_periodic() && code != 0) break;
        if ((c.x[i] - (c.x[j] + sh.shift[code])).squaredNorm() < range * range) {
          row.emplace_back(static_cast<std::uint32_t>(j), static_cast<std::uint8_t>(code));
          break;
        }
      }
    }
    for (auto& [j, code] : row) {
      out.partner.push_back(j);
      if (dom.any_periodic()) out.image.push_back(code);
    }
    out.row.push_back(static_cast<std::uint32_t>(out.partner.size()));
  }
  return out;
}

template <int D>
void check_same(const Cloud<D>& c, double skin, const Domain<D>& dom) {
  const SearchInput<D> in{&c.x, &c.r, &c.inv_m, skin, &dom};
  PairRows a, b;
  CellList<D>().build(in, a);
  KdTreeSearch<D>().build(in, b);
  const PairRows ref = brute_force(c, skin, dom);
  CHECK(ref.pair_count() > 0);
  CHECK(a.row == ref.row);
  CHECK(a.partner == ref.partner);
  CHECK(a.image == ref.image);
  CHECK(b.row == ref.row);
  CHECK(b.partner == ref.partner);
  CHECK(b.image == ref.image);
}
}  // namespace

TEST_CASE_TEMPLATE("neighbour search: cell list and k-d tree give exactly the brute-force rows", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const double L = D == 2 ? 0.3 : 0.08;
  const int n = D == 2 ? 1200 : 1500;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto c = random_cloud<D>(n, L, seed, 0.2);
    check_same<D>(c, 0.001, Domain<D>::unbounded());
    check_same<D>(c, 0.005, Domain<D>::unbounded());
  }
}

TEST_CASE_TEMPLATE("neighbour search: periodic axes see the nearest image, identically in both methods", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const double L = D == 2 ? 0.3 : 0.08;
  const int n = D == 2 ? 1200 : 1500;
  Domain<D> dom;
  dom.lo.setZero();
  dom.hi.setConstant(L);
  for (int k = 0; k < D - 1; ++k) dom.set(k, Bound::periodic);  // periodic sideways, open up
  const auto c = random_cloud<D>(n, L, 7, 0.0);
  check_same<D>(c, 0.002, dom);
  Domain<D> all = dom;
  all.set(D - 1, Bound::periodic);
  check_same<D>(c, 0.002, all);
}

TEST_CASE("neighbour search: a periodic axis shorter than three ranges is refused with a reason") {
  Cloud<2> c = random_cloud<2>(10, 0.02, 1, 0);
  Domain<2> dom;
  dom.lo.setZero();
  dom.hi.setConstant(0.02);
  dom.set(0, Bound::periodic);
  const SearchInput<2> in{&c.x, &c.r, &c.inv_m, 0.001, &dom};
  PairRows a;
  CHECK_THROWS_WITH_AS(CellList<2>().build(in, a), doctest::Contains("at least 3"), grainline::Error);
}

namespace {
template <int D>
std::vector<Vec<D>> settle_box(double skin, NeighborMethod m, std::uint32_t sort_every, int steps) {
  const auto p = contact::ContactParams::paper_default();
  SimulationOptions<D> o;
  o.skin = skin;
  o.neighbor = m;
  o.sort_every_rebuilds = sort_every;
  Simulation<D> sim(contact::HookeHistory(p), 5e-6, o);
  const int n = D == 2 ? 12 : 5;
  test::box_walls(sim, n * 1.3 * 0.01, p);
  test::lattice_gas(sim, n, 0.01, 99);
  sim.run(steps);
  CHECK(sim.rebuild_count() > 5);
  // Return positions in id order (a sort may have permuted indices).
  std::vector<Vec<D>> x(sim.particles().size());
  for (std::size_t i = 0; i < x.size(); ++i) x[sim.particles().id[i]] = sim.particles().x[i];
  return x;
}
}  // namespace

TEST_CASE_TEMPLATE("neighbour rebuilds keep contact histories: results do not depend on the skin or the method",
                   Dim, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // A falling, colliding, frictional box of particles for 20 000 steps. The pair rows hold
  // the same contacts in the same order whatever the skin, and a lost or misplaced
  // tangential history would change the trajectories. Without sorting, the force sums run
  // in the same order, so the positions must agree bit for bit.
  const auto a = settle_box<D>(0.001, NeighborMethod::cell_list, 0, 20000);
  const auto b = settle_box<D>(0.004, NeighborMethod::cell_list, 0, 20000);
  const auto c = settle_box<D>(0.001, NeighborMethod::kd_tree, 0, 20000);
  CHECK(a == b);
  CHECK(a == c);
}

namespace {
// Two-particle stacks on a floor: a top sphere resting slightly off-centre on a bottom one,
// so the pair carries a loaded, slowly slipping tangential spring for the whole run. The
// stacks are far apart, so every particle has one pair contact (and one wall contact):
// its force sum has the same terms in the same order whatever the indexing, and a pair
// seen from the other side gives exactly negated vectors. Runs with and without random
// permutations of the particles every 50 steps therefore agree bit for bit if, and only
// if, each history follows its pair (and is mirrored when the pair's order flips).
template <int D>
std::vector<Vec<D>> stacks(bool permute) {
  const auto p = contact::ContactParams::paper_default();
  SimulationOptions<D> o;
  o.sort_every_rebuilds = 0;
  Simulation<D> sim(contact::HookeHistory(p), 5e-6, o);
  sim.add_wall(PlaneWall<D>::floor(0.0, p));
  Rng rng(5);
  for (int k = 0; k < 30; ++k) {
    Vec<D> c = Vec<D>::Zero();
    c[0] = 0.05 * k;
    if (D == 3) c[1] = 0.05 * (k % 3);
    const double r1 = 0.004 + 0.002 * rng.uniform(), r2 = 0.004 + 0.002 * rng.uniform();
    Vec<D> off = Vec<D>::Zero();
    off[0] = 0.15 * r2 * (k % 2 ? 1 : -1);
    if (D == 3) off[1] = 0.1 * r2;
    off[D - 1] = std::sqrt((r1 + r2) * (r1 + r2) - off.squaredNorm());
    sim.add_particle(Vec<D>(c + r1 * up<D>()), r1);
    sim.add_particle(Vec<D>(c + r1 * up<D>() + off), r2);
  }
  Rng perm_rng(11);
  for (int chunk = 0; chunk < 200; ++chunk) {
    sim.run(50);
    if (permute) {
      std::vector<std::uint32_t> order(sim.particles().size());
      for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[perm_rng.below(i + 1)]);
      sim.reorder_particles(order);
    }
  }
  std::vector<Vec<D>> x(sim.particles().size());
  for (std::size_t i = 0; i < x.size(); ++i) x[sim.particles().id[i]] = sim.particles().x[i];
  return x;
}
}  // namespace

TEST_CASE_TEMPLATE("reordering particles carries each history with its pair, mirrored on a flip",
                   Dim, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const auto a = stacks<D>(false);
  const auto b = stacks<D>(true);
  CHECK(a == b);
  // the top spheres really moved (the springs were loaded and slipping)
  CHECK(std::abs(a[1][0] - (0.0 + 0.15 * 0.005)) > 0);
}

TEST_CASE("reorder_particles refuses something that is not a permutation") {
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  sim.add_particle(Vec2(0, 0), 0.005);
  sim.add_particle(Vec2(0.1, 0), 0.005);
  CHECK_THROWS_WITH_AS(sim.reorder_particles({0, 0}), doctest::Contains("not a permutation"), grainline::Error);
  CHECK_THROWS_WITH_AS(sim.reorder_particles({0}), doctest::Contains("entries"), grainline::Error);
}

TEST_CASE("neighbour search: a periodic axis of more cells than the bound is refused (naming its length and cell)") {
  // 1e12 m in cells of ~2 mm: the cell count was cast to int unchecked (undefined
  // behaviour) and then allocated; now refused before either.
  Cloud<2> c = random_cloud<2>(10, 0.02, 1, 0);
  Domain<2> dom;
  dom.lo.setZero();
  dom.hi = Vec2(1e12, 0.02);
  dom.set(0, Bound::periodic);
  const SearchInput<2> in{&c.x, &c.r, &c.inv_m, 0.001, &dom};
  PairRows a;
  CHECK_THROWS_WITH_AS(CellList<2>().build(in, a), doctest::Contains("periodic axis 0 is 1e+12 m long: with cells of"),
                       grainline::Error);
}

TEST_CASE("neighbour search: one grain a kilometre away still gives the brute-force rows (the cells grow)") {
  Cloud<2> c = random_cloud<2>(50, 0.05, 3, 0.0);
  c.x.push_back(Vec2(1e3, 0.01));
  c.r.push_back(c.r.front());
  c.inv_m.push_back(c.inv_m.front());
  check_same<2>(c, 0.002, Domain<2>{});
}
