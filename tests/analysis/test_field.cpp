// Fields (SPEC §6 "Fields"): grids, coordinate reductions, per-cell statistics, merging.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "grainline/analysis/field.hpp"
#include "grainline/core/rng.hpp"

using namespace grainline;
using namespace grainline::analysis;

TEST_CASE("Grid: covering() contains its box, anchors its edges, locates cells") {
  // Box [-0.013, 0.021] x [0, 0.05] with d_p = 0.01 cells anchored at 0: edges at
  // multiples of 0.01, so x runs over [-0.02, 0.03) (5 cells) and y over [0, 0.06) (the
  // top y = 0.05 must be inside: 6 cells).
  const auto g = Grid<2>::covering({-0.013, 0.0}, {0.021, 0.05}, Vec2::Constant(0.01));
  CHECK(g.origin.x() == doctest::Approx(-0.02).epsilon(1e-15));
  CHECK(g.cells[0] == 5);
  CHECK(g.cells[1] == 6);
  CHECK(g.locate({-0.013, 0.0}) != Grid<2>::npos);
  CHECK(g.locate({0.021, 0.05}) != Grid<2>::npos);
  CHECK(g.locate({0.031, 0.0}) == Grid<2>::npos);
  CHECK(g.locate({0.0, -1e-9}) == Grid<2>::npos);
  CHECK(g.locate({std::nan(""), 0.0}) == Grid<2>::npos);
  // Round trip flat <-> (i, j) and cell centres.
  for (std::size_t c = 0; c < g.size(); ++c) {
    CHECK(g.flatten(g.unflatten(c)) == c);
    CHECK(g.locate(g.center(c)) == c);
  }
  CHECK_THROWS_WITH_AS(Grid<2>::covering({0, 0}, {1, 1}, {0.0, 0.1}), doctest::Contains("cell size"),
                       Error);
}

TEST_CASE("Field: count, mean, unbiased variance and standard error of one cell") {
  // Values 1, 2, 4 (x) and 0, 0, 3 (y) in one cell: mean (7/3, 1), unbiased variances
  // (7/3, 3), standard errors sqrt(var/3). Small exact numbers: 1e-15 relative is round-off.
  Field<Cartesian<2>> f(Grid<2>::covering({0, 0}, {1, 1}, {2.0, 2.0}));
  f.add(Vec2(0.1, 0.1), Vec2(1, 0));
  f.add(Vec2(0.2, 0.1), Vec2(2, 0));
  f.add(Vec2(0.3, 0.1), Vec2(4, 3));
  f.end_realization();
  REQUIRE(f.size() == 1);
  const auto s = f.stats(0);
  CHECK(s.count == 3);
  CHECK(s.weight == 3.0);
  CHECK(s.mean.x() == doctest::Approx(7.0 / 3).epsilon(1e-15));
  CHECK(s.mean.y() == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(s.variance.x() == doctest::Approx(7.0 / 3).epsilon(1e-14));
  CHECK(s.variance.y() == doctest::Approx(3.0).epsilon(1e-14));
  CHECK(s.std_error.x() == doctest::Approx(std::sqrt(7.0 / 9)).epsilon(1e-14));
  CHECK(s.realizations == 1);
  CHECK(std::isnan(s.realization_std_error.x()));  // one realization: no spread to measure
}

TEST_CASE("Field: across-realization standard error, empty cells, out-of-grid counts") {
  // Two realizations, means 1 and 3 in the same cell: the sd of the realization means is
  // sqrt(2) and their standard error sqrt(2)/sqrt(2) = 1 (exact small numbers).
  Field<Cartesian<2>> f(Grid<2>::covering({0, 0}, {0.9, 0.9}, {1.0, 1.0}));
  f.add(Vec2(0.5, 0.5), Vec2(1, 0));
  f.end_realization();
  f.add(Vec2(0.5, 0.5), Vec2(2, 0));
  f.add(Vec2(0.5, 0.5), Vec2(4, 0));
  f.add(Vec2(7.0, 0.5), Vec2(4, 0));  // outside the grid: counted, not binned
  CHECK(f.realization_open());
  f.end_realization();
  const auto s = f.stats(0);
  CHECK(s.count == 3);
  CHECK(s.mean.x() == doctest::Approx(7.0 / 3).epsilon(1e-15));  // pooled over particles
  CHECK(s.realizations == 2);
  CHECK(s.realization_std_error.x() == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(f.added() == 4);
  CHECK(f.outside() == 1);
  CHECK(f.realizations() == 2);
  CHECK_THROWS_WITH_AS(f.add(Vec2(0.5, 0.5), Vec2(std::nan(""), 0)),
                       doctest::Contains("non-finite"), Error);
  Field<Cartesian<2>> g(Grid<2>::covering({0, 0}, {1.9, 0.9}, {1.0, 1.0}));
  CHECK(g.size() == 2);
  CHECK(g.count(1) == 0);
  CHECK(std::isnan(g.mean(1).x()));
}

namespace {
// Contributions for the merge test. `dyadic`: multiples of 1/64 in [-4, 4], so every
// partial sum below 2^40 is exact in a double and the sums cannot depend on the order.
struct Contribution {
  Vec2 x, v;
  int realization;
};
std::vector<Contribution> contributions(bool dyadic, int n) {
  Rng rng(20240611);
  std::vector<Contribution> out;
  for (int i = 0; i < n; ++i) {
    Contribution c;
    c.x = Vec2(rng.uniform(-0.05, 0.05), rng.uniform(0, 0.04));
    for (int k = 0; k < 2; ++k) {
      const double u = rng.uniform(-4, 4);
      c.v[k] = dyadic ? std::round(u * 64) / 64 : u;
    }
    c.realization = i * 6 / n;  // 6 realizations, in order
    out.push_back(c);
  }
  return out;
}
}  // namespace

TEST_CASE("Field: merging fields = the field of the union (counts exact, sums exact or round-off)") {
  for (bool dyadic : {true, false}) {
    CAPTURE(dyadic);
    const auto grid = Grid<2>::covering({-0.05, 0}, {0.05, 0.04}, Vec2::Constant(0.01));
    const auto data = contributions(dyadic, 3000);
    // Union: all 6 realizations into one field. Parts: realizations 0-1 (thread A),
    // 2-5 (thread B), merged.
    Field<Cartesian<2>> all(grid), a(grid), b(grid);
    for (std::size_t i = 0; i < data.size(); ++i) {
      auto& part = data[i].realization < 2 ? a : b;
      all.add(data[i].x, data[i].v);
      part.add(data[i].x, data[i].v);
      if (i + 1 == data.size() || data[i + 1].realization != data[i].realization) {
        all.end_realization();
        part.end_realization();
      }
    }
    a.merge(b);
    CHECK(a.realizations() == 6);
    CHECK(a.added() == all.added());
    for (std::size_t c = 0; c < grid.size(); ++c) {
      const auto& u = all.sums(c);
      const auto& m = a.sums(c);
      CHECK(m.count == u.count);
      CHECK(m.realizations == u.realizations);
      if (dyadic) {  // exact arithmetic: bit-identical sums
        CHECK(m.weight == u.weight);
        CHECK(m.sum == u.sum);
        CHECK(m.sum_sq == u.sum_sq);
      } else {  // the sums are added in another order: equal to ~n ulps
        CHECK((m.sum - u.sum).norm() <= 1e-12 * (1 + u.sum_sq.sum()));
        CHECK((m.sum_sq - u.sum_sq).norm() <= 1e-12 * (1 + u.sum_sq.sum()));
      }
    }
  }
  // Fields of different grids, or with an open realization, do not merge.
  Field<Cartesian<2>> f(Grid<2>::covering({0, 0}, {1, 1}, {0.5, 0.5}));
  Field<Cartesian<2>> g(Grid<2>::covering({0, 0}, {1, 1}, {0.25, 0.25}));
  CHECK_THROWS_WITH_AS(f.merge(g), doctest::Contains("different grids"), Error);
  Field<Cartesian<2>> h(f.grid());
  h.add(Vec2(0.1, 0.1), Vec2(1, 1));
  CHECK_THROWS_WITH_AS(f.merge(h), doctest::Contains("end_realization"), Error);
}

TEST_CASE("Axisymmetric: (r, z) cells and the projection of a known vector on (e_r, e_z)") {
  // Axis along z through (1, 1, 0). Point (4, 5, 2): relative (3, 4, 2), r = 5, z = 2,
  // e_r = (0.6, 0.8, 0). v = (1, 2, 3): v . e_r = 0.6 + 1.6 = 2.2, v . e_z = 3.
  Axisymmetric ax;
  ax.origin = Vec3(1, 1, 0);
  const Vec3 x(4, 5, 2), v(1, 2, 3);
  CHECK(ax.point(x).x() == doctest::Approx(5.0).epsilon(1e-15));
  CHECK(ax.point(x).y() == 2.0);
  CHECK(ax.project(x, v).x() == doctest::Approx(2.2).epsilon(1e-15));
  CHECK(ax.project(x, v).y() == 3.0);
  // A tilted axis: the reduction is about that axis, e_z = axis. Point on the x axis at
  // distance 2 from an axis along y: r = 2, z = 0; v = (1, 0, 0) is purely radial.
  Axisymmetric tilted;
  tilted.axis = Vec3(0, 1, 0);
  CHECK(tilted.point(Vec3(2, 0, 0)).isApprox(Vec2(2, 0)));
  CHECK(tilted.project(Vec3(2, 0, 0), Vec3(1, 0, 0)).isApprox(Vec2(1, 0)));
  // On the axis: r = 0, radial component 0 by definition.
  CHECK(ax.project(Vec3(1, 1, 5), v) == Vec2(0, 3));
  // In a field: two particles at the same (r, z) but opposite sides of the axis, each
  // with a vector pointing outwards and down: the cell mean is (outward, down), not 0 as
  // a Cartesian average would give.
  Field<Axisymmetric> f(Grid<2>::covering({0, 0}, {0.1, 0.1}, Vec2::Constant(0.01)), ax);
  f.add(Vec3(1.05, 1, 0.05), Vec3(0.5, 0, -1));
  f.add(Vec3(0.95, 1, 0.05), Vec3(-0.5, 0, -1));
  f.end_realization();
  const std::size_t c = f.grid().locate(Vec2(0.05, 0.05));
  CHECK(f.count(c) == 2);
  CHECK(f.mean(c).isApprox(Vec2(0.5, -1), 1e-15));
  Axisymmetric bad;
  bad.axis = Vec3(0, 0, 2);
  CHECK_THROWS_WITH_AS((Field<Axisymmetric>(f.grid(), bad)), doctest::Contains("unit vector"),
                       Error);
}

TEST_CASE("DepthAveraged: (x, z) cells over the whole depth, y component dropped") {
  Field<DepthAveraged> f(Grid<2>::covering({0, 0}, {0.02, 0.02}, Vec2::Constant(0.01)));
  // Two particles at the same (x, z) and very different depths y land in one cell.
  f.add(Vec3(0.005, -3.0, 0.015), Vec3(1, 7, -2));
  f.add(Vec3(0.005, 9.0, 0.015), Vec3(3, -5, -4));
  f.end_realization();
  const std::size_t c = f.grid().locate(Vec2(0.005, 0.015));
  CHECK(f.count(c) == 2);
  CHECK(f.mean(c) == Vec2(2, -3));  // exact: (1 + 3)/2, (-2 - 4)/2
  CHECK(f.coords().axis_names()[0] == std::string("x"));
}

TEST_CASE("Scalar fields and binning a network's bulk particles") {
  ContactNetwork<2> net;
  for (int i = 0; i < 4; ++i) {
    net.position.push_back(Vec2(0.005 + 0.01 * (i % 2), 0.005));
    net.radius.push_back(0.005);
    net.weight.push_back(1.0);
    net.role.push_back(i == 3 ? Role::base : Role::bulk);
    net.order.push_back(i + 1);
  }
  const std::vector<double> layer = {0.25, 0.5, 0.75, 1.0};
  ScalarField<Cartesian<2>> f(grid_covering(Cartesian<2>{}, net));
  CHECK(bin_scalars(f, net, std::span<const double>(layer)) == 3);  // the base one is skipped
  const std::size_t left = f.grid().locate(Vec2(0.005, 0.005));
  const std::size_t right = f.grid().locate(Vec2(0.015, 0.005));
  CHECK(f.count(left) == 2);
  CHECK(f.mean(left)[0] == 0.5);  // (0.25 + 0.75) / 2, exact
  CHECK(f.count(right) == 1);     // 0.5 only: particle 3 is base
  CHECK(f.mean(right)[0] == 0.5);
  VectorField<Cartesian<2>> v(f.grid());
  const std::vector<Vec2> vec(4, Vec2(0, -1));
  CHECK(bin_vectors(v, net, std::span<const Vec2>(vec), ParticleSelection{std::nullopt}) == 4);
  CHECK(v.count(right) == 2);
  const std::vector<Vec2> too_few(3, Vec2(0, -1));
  CHECK_THROWS_WITH_AS(bin_vectors(v, net, std::span<const Vec2>(too_few)),
                       doctest::Contains("3 values for 4 particles"), Error);
}

TEST_CASE("grid: more than Grid::k_max_cells cells is refused (naming the extent and the cell size)") {
  // One grain 1e5 m away in a 2D packing of 1 cm cells: 1e7 x 20 cells (~20 GB of fields).
  CHECK_THROWS_WITH_AS(Grid<2>::covering({0, 0}, {1e5, 0.2}, Vec2::Constant(0.01)),
                       doctest::Contains("the extent [0, 100000] x [0, 0.2] m in cells of 0.01 x 0.01 m"),
                       grainline::Error);
  // 3e3 m: 6e6 cells used to be accepted and took gigabytes.
  CHECK_THROWS_WITH_AS(Grid<2>::covering({0, 0}, {3e3, 0.2}, Vec2::Constant(0.01)),
                       doctest::Contains("Grid::k_max_cells"), grainline::Error);
  // A paper-size pile on d_p cells, and the bound itself, are fine.
  CHECK(Grid<2>::covering({-1.5, 0}, {1.5, 0.8}, Vec2::Constant(0.01)).size() < 302 * 82);
  CHECK(Grid<2>::covering({0, 0}, {2047, 2047}, Vec2::Constant(1.0)).size() == 2048 * 2048);
  CHECK_THROWS_AS(Grid<2>::covering({0, 0}, {2048, 2047}, Vec2::Constant(1.0)), grainline::Error);
}
