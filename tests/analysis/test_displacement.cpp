// Displacement field S and layering order (SPEC §6, paper Supp. Note 4).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/field.hpp"

using namespace grainline;
using namespace grainline::analysis;

TEST_CASE("Displacement: snapshots matched by id, whatever their order, unmatched counted") {
  // Before: ids 5, 2, 9 (9 is lost in between). After: ids 2, 7, 5 (7 is new), other order.
  // S of 2 and 5 is known exactly (small dyadic numbers).
  Snapshot<2> before{0.25, {5, 2, 9}, {Vec2(1, 1), Vec2(0, 2), Vec2(3, 3)}};
  Snapshot<2> after{0.5, {2, 7, 5}, {Vec2(0.5, 1.75), Vec2(8, 8), Vec2(1, 0.5)}};
  const auto d = displacement(before, after);
  CHECK(d.dt == 0.25);
  REQUIRE(d.size() == 2);
  CHECK(d.ids[0] == 2);
  CHECK(d.s[0] == Vec2(0.5, -0.25));
  CHECK(d.start[0] == Vec2(0, 2));
  CHECK(d.ids[1] == 5);
  CHECK(d.s[1] == Vec2(0, -0.5));
  CHECK(d.only_before == 1);
  CHECK(d.only_after == 1);
  // Bin at the start (default) or at the midpoint: different cells for particle 2.
  const auto grid = Grid<2>::covering({0, 0}, {3.9, 3.9}, Vec2::Constant(1.0));
  VectorField<Cartesian<2>> at_start(grid), at_mid(grid);
  bin_displacements(at_start, d);
  bin_displacements(at_mid, d, BinAt::midpoint);
  CHECK(at_start.count(grid.locate(Vec2(0.1, 2.1))) == 1);  // (0, 2)
  CHECK(at_mid.count(grid.locate(Vec2(0.25, 1.875))) == 1);  // midpoint (0.25, 1.875): y < 2
  CHECK(at_mid.count(grid.locate(Vec2(0.1, 2.1))) == 0);
  // Bad snapshots are refused with the reason.
  Snapshot<2> dup{0, {1, 1}, {Vec2(0, 0), Vec2(1, 1)}};
  CHECK_THROWS_WITH_AS(displacement(dup, after), doctest::Contains("appears twice"), Error);
  CHECK_THROWS_WITH_AS(displacement(after, before), doctest::Contains("earlier"), Error);
}

TEST_CASE("Displacement display: drawn where |S| >= 0.01 d_p, colour log10(|S|/d_p) in [-2, 2]") {
  const double dp = 0.01;
  CHECK(displacement_shown(0.01 * dp, dp));
  CHECK_FALSE(displacement_shown(0.0099 * dp, dp));
  // log10 of 0.1, 1, 10 d_p is -1, 0, 1 (to the round-off of log10: 1e-15); outside
  // [0.01, 100] d_p it is clipped to -2 and 2 exactly.
  CHECK(displacement_colour(0.1 * dp, dp) == doctest::Approx(-1).epsilon(1e-15));
  CHECK(displacement_colour(dp, dp) == 0.0);
  CHECK(displacement_colour(10 * dp, dp) == doctest::Approx(1).epsilon(1e-15));
  CHECK(displacement_colour(1e-6 * dp, dp) == -2.0);
  CHECK(displacement_colour(0.0, dp) == -2.0);
  CHECK(displacement_colour(1e6 * dp, dp) == 2.0);
  CHECK(std::isnan(displacement_colour(std::nan(""), dp)));
  // On a field: an empty cell is not drawn and has no colour; a cell whose mean S is
  // (3, 4) x 1e-4 = 0.05 d_p is drawn with colour log10(0.05).
  const auto grid = Grid<2>::covering({0, 0}, {0.019, 0.009}, Vec2::Constant(dp));
  VectorField<Cartesian<2>> f(grid);
  f.add(Vec2(0.005, 0.005), Vec2(3e-4, 4e-4));
  f.add(Vec2(0.005, 0.005), Vec2(3e-4, 4e-4));
  f.end_realization();
  const auto m = displacement_map(f, dp);
  REQUIRE(m.shown.size() == 2);
  CHECK(m.shown[0] == 1);
  CHECK(m.magnitude[0] == doctest::Approx(5e-4).epsilon(1e-14));
  CHECK(m.colour[0] == doctest::Approx(std::log10(0.05)).epsilon(1e-14));
  CHECK(m.shown[1] == 0);
  CHECK(std::isnan(m.colour[1]));
}

TEST_CASE("Layering order: insertion order over the largest one, and snapshots of a network") {
  ContactNetwork<2> net;
  for (std::uint64_t o : {4u, 1u, 8u, 2u}) {
    net.position.push_back(Vec2(0, static_cast<double>(o)));
    net.radius.push_back(0.5);
    net.weight.push_back(1);
    net.role.push_back(Role::bulk);
    net.order.push_back(o);
  }
  const auto l = layering_order(net);
  CHECK(l == std::vector<double>{0.5, 0.125, 1.0, 0.25});  // exact: powers of two
  const auto s = Snapshot<2>::of(net, 1.5);
  CHECK(s.ids == net.order);
  CHECK(s.time == 1.5);
}
