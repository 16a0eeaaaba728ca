// Streamlines (SPEC §6) on analytic fields whose lines are known exactly.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "grainline/analysis/field.hpp"
#include "grainline/analysis/streamline.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {

// A vector field on a grid with one contribution per cell, at the cell centre, equal to
// f(centre): the cell means are f sampled at the centres, as binning would give them.
template <int G, class F>
Field<Cartesian<G>> field_of(const Grid<G>& grid, F&& f) {
  Field<Cartesian<G>> field(grid);
  for (std::size_t c = 0; c < grid.size(); ++c) {
    const Vec<G> x = grid.center(c);
    field.add(x, f(x));
  }
  field.end_realization();
  return field;
}

// The rotation field u = (-y, x) about the origin on [-2, 2]^2 with cells of 0.1. It is
// linear, so bilinear interpolation of the cell means reproduces it exactly (to round-off)
// wherever all four neighbours exist: the circle of radius 1 stays 0.95 inside the grid.
GridSampler<2> rotation_sampler() {
  const auto grid = Grid<2>::covering({-2, -2}, {2, 2}, Vec2::Constant(0.1), Vec2::Constant(0.05));
  return GridSampler<2>(field_of(grid, [](const Vec2& x) { return Vec2(-x.y(), x.x()); }));
}

// One revolution (arc length 2 pi) on the unit circle from (1, 0) with N fixed steps.
// Returns the radius drift |r_end - 1| and the phase error |theta(2 pi) - 2 pi|, the
// angle summed over the steps (no wrapping at pi).
struct CircleErrors {
  double radius_drift, phase_error;
};
CircleErrors circle(const GridSampler<2>& s, Scheme scheme, int n) {
  TraceOptions opt;
  opt.scheme = scheme;
  opt.step = 2 * k_pi / n;
  opt.max_length = 2 * k_pi;
  const auto line = trace_streamline<2>(s, Vec2(1, 0), opt);
  REQUIRE(line.reason == StopReason::max_length);
  double theta = 0;
  for (std::size_t i = 1; i < line.points.size(); ++i) {
    const Vec2& a = line.points[i - 1];
    const Vec2& b = line.points[i];
    theta += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return {std::abs(line.points.back().norm() - 1), std::abs(theta - 2 * k_pi)};
}

// Least-squares slope of log(error) against log(step).
double fitted_order(const std::vector<int>& ns, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = static_cast<double>(ns.size());
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const double x = std::log(2 * k_pi / ns[i]), y = std::log(err[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

}  // namespace

TEST_CASE("Streamlines: a uniform field gives straight lines that leave at the bottom") {
  // u = (1, -2) everywhere on [0, 1]^2: the line from (0.2, 0.9) is the straight line of
  // slope -2 and leaves through the bottom y = 0 at x = 0.65. Every scheme integrates a
  // constant direction exactly, so points stay on the line to round-off (1e-14 of a unit
  // length); the last point is within the minimum step (1/1024 of the step) of the edge.
  const auto grid = Grid<2>::covering({0, 0}, {0.999, 0.999}, Vec2::Constant(0.1));
  const GridSampler<2> s(field_of(grid, [](const Vec2&) { return Vec2(1, -2); }));
  const Vec2 seed(0.2, 0.9), dir = Vec2(1, -2).normalized();
  for (Scheme scheme : {Scheme::euler, Scheme::rk2, Scheme::rk4})
    for (bool adaptive : {false, true}) {
      CAPTURE(to_string(scheme));
      CAPTURE(adaptive);
      TraceOptions opt;
      opt.scheme = scheme;
      opt.adaptive = adaptive;
      const auto line = trace_streamline<2>(s, seed, opt);
      CHECK(line.reason == StopReason::left_grid);
      for (const auto& p : line.points) {
        const Vec2 d = p - seed;
        CHECK(std::abs(d.x() * dir.y() - d.y() * dir.x()) < 1e-14);  // distance off the line
      }
      const double h_min = 0.2 * 0.1 / 1024;
      CHECK(line.points.back().y() >= 0);
      CHECK(line.points.back().y() < 2 * h_min);  // the last step: along the line, dy = 2 dx
      CHECK(line.length == doctest::Approx((seed - line.points.back()).norm()).epsilon(1e-12));
    }
  // An analytic sampler (any callable) works too: straight down from (0, 0) until y < -1.
  auto down = [](const Vec2& x) {
    FieldSample<2> out;
    out.status = x.y() < -1 ? SampleStatus::outside : SampleStatus::ok;
    out.value = Vec2(0, -3);
    return out;
  };
  TraceOptions opt;
  opt.step = 0.1;
  const auto line = trace_streamline<2>(down, Vec2(0, 0), opt);
  CHECK(line.reason == StopReason::left_grid);
  for (const auto& p : line.points) CHECK(p.x() == 0.0);  // (0, -1) steps: exactly vertical
  CHECK(line.points.back().y() == doctest::Approx(-1).epsilon(2 * 0.1 / 1024));
  TraceOptions no_step;  // no step and no length_scale() to default from: a clear error
  CHECK_THROWS_WITH_AS(trace_streamline<2>(down, Vec2(0, 0), no_step), doctest::Contains("step"),
                       Error);
}

TEST_CASE("Streamlines: rotation field, circles close and the error converges at the scheme's order") {
  // Reading of "radius drift converges at the scheme's order": on this unit-speed circle the
  // *radial* part of the local error is one order higher than the tangential one for the
  // midpoint and classical RK schemes (midpoint: r_{n+1}^2 = r_n^2 + h^2 (1 - cos atan(h/2r)),
  // i.e. dr = h^4 / (16 r^3) per step, 2 pi h^3 / (16 r^2) per revolution). So the radius
  // drift converges at orders 1, 3, 5, and the scheme's order 1, 2, 4 shows in the phase
  // (along-the-line) error, the global error of the line. Both are checked.
  //
  // Tolerance 0.1 on the fitted slopes. The step ranges lie in the asymptotic range and
  // above round-off: there the local slopes (log2 of successive error ratios) are
  // Euler 0.974 .. 0.993, RK2 1.956 .. 1.989, RK4 3.916 .. 3.961 for the phase, and within
  // 0.003 of 1, 3, 5 for the radius; their distance from the order halves with each halving
  // of the step (a relative O(h) correction), so 0.1 holds with margin, and a wrong order
  // (1 away) fails. RK4's smallest errors (N = 1024: radius 2.4e-13, phase 2.7e-11) are
  // still above the ~1e-14 of accumulated round-off; finer RK4 steps would not be.
  const auto s = rotation_sampler();
  struct Case {
    Scheme scheme;
    std::vector<int> ns;
    double radial_order, phase_order;
  };
  const std::vector<Case> cases = {
      {Scheme::euler, {512, 1024, 2048, 4096}, 1, 1},
      {Scheme::rk2, {512, 1024, 2048, 4096}, 3, 2},
      {Scheme::rk4, {256, 512, 1024}, 5, 4},
  };
  for (const auto& c : cases) {
    CAPTURE(to_string(c.scheme));
    std::vector<double> radial, phase;
    for (int n : c.ns) {
      const auto e = circle(s, c.scheme, n);
      radial.push_back(e.radius_drift);
      phase.push_back(e.phase_error);
    }
    const double pr = fitted_order(c.ns, radial), pp = fitted_order(c.ns, phase);
    CAPTURE(pr);
    CAPTURE(pp);
    CHECK(std::abs(pr - c.radial_order) < 0.1);
    CHECK(std::abs(pp - c.phase_order) < 0.1);
    CHECK(order(c.scheme) == static_cast<int>(c.phase_order));
  }
  // The line is closed: after one revolution RK4 with 64 steps is back within 1e-5 of its
  // seed (measured phase error 1.1e-6 rad at that step).
  TraceOptions opt;
  opt.step = 2 * k_pi / 64;
  opt.max_length = 2 * k_pi;
  const auto line = trace_streamline<2>(s, Vec2(1, 0), opt);
  CHECK((line.points.back() - Vec2(1, 0)).norm() < 1e-5);
}

TEST_CASE("Streamlines: adaptive steps keep the local error under the tolerance") {
  // Step doubling with RK4 on the unit circle: each accepted step has an estimated local
  // error <= tol, so after one revolution the radius drift is at most steps x tol (the
  // estimate is of the coarser step; the kept result, two half steps, is ~16x better).
  // A looser tolerance must take fewer steps.
  const auto s = rotation_sampler();
  std::size_t previous_steps = 0;
  for (double tol : {1e-10, 1e-8, 1e-6}) {
    CAPTURE(tol);
    TraceOptions opt;
    opt.adaptive = true;
    opt.tolerance = tol;
    opt.step = 0.1;
    opt.max_step = 1.0;
    opt.max_length = 2 * k_pi;
    const auto line = trace_streamline<2>(s, Vec2(1, 0), opt);
    REQUIRE(line.reason == StopReason::max_length);
    CHECK(std::abs(line.points.back().norm() - 1) <= line.steps * tol);
    if (previous_steps) CHECK(line.steps < previous_steps);
    previous_steps = line.steps;
  }
}

TEST_CASE("Streamlines: a sink stops the line there, with the right reason") {
  // u = -(x - x_s): every line runs into x_s = (0.5, 0.5), where u = 0.
  const auto grid = Grid<2>::covering({0, 0}, {0.999, 0.999}, Vec2::Constant(0.1));
  const Vec2 sink(0.5, 0.5);
  const GridSampler<2> s(field_of(grid, [&](const Vec2& x) { return Vec2(sink - x); }));
  const double h = 0.02, h_min = h / 1024;
  for (Scheme scheme : {Scheme::euler, Scheme::rk2, Scheme::rk4}) {
    CAPTURE(to_string(scheme));
    TraceOptions opt;
    opt.scheme = scheme;
    opt.step = h;
    // With a magnitude threshold: zero_field where |u| = distance to the sink <= 0.05;
    // the last point is outside that disc and within one minimum step of it.
    opt.min_magnitude = 0.05;
    auto line = trace_streamline<2>(s, Vec2(0.5, 0.9), opt);
    CHECK(line.reason == StopReason::zero_field);
    const double d = (line.points.back() - sink).norm();
    CHECK(d > 0.05);
    CHECK(d <= 0.05 + h_min);
    // Without one, the line reaches the sink and stops when the direction reverses
    // across it, within one step of it (a step that crosses the sink is retried smaller).
    opt.min_magnitude = 0;
    line = trace_streamline<2>(s, Vec2(0.3, 0.85), opt);
    CHECK(line.reason == StopReason::reversal);
    CHECK((line.points.back() - sink).norm() < h);
  }
}

TEST_CASE("Streamlines: empty cells, length and step limits, reasons counted") {
  // Downward field with an empty band of cells 0.4 <= y < 0.6 (too few contributions):
  // a line from the top stops on entering it.
  const auto grid = Grid<2>::covering({0, 0}, {0.999, 0.999}, Vec2::Constant(0.1));
  Field<Cartesian<2>> f(grid);
  for (std::size_t c = 0; c < grid.size(); ++c) {
    const Vec2 x = grid.center(c);
    const int n = (x.y() > 0.4 && x.y() < 0.6) ? 1 : 3;  // the band has 1, the rest 3
    for (int i = 0; i < n; ++i) f.add(x, Vec2(0, -1));
  }
  f.end_realization();
  const GridSampler<2> s(f, 2);  // min_count 2: the band is too thin
  TraceOptions opt;
  const double h_min = 0.2 * 0.1 / 1024;
  const std::vector<Vec2> seeds = {{0.25, 0.95}, {0.55, 0.95}, {0.85, 0.3}};
  auto set = trace_streamlines<2>(s, std::span<const Vec2>(seeds), opt);
  REQUIRE(set.lines.size() == 3);
  CHECK(set.lines[0].reason == StopReason::empty_cell);
  CHECK(set.lines[0].points.back().y() >= 0.6);
  CHECK(set.lines[0].points.back().y() < 0.6 + h_min);
  CHECK(set.lines[2].reason == StopReason::left_grid);  // below the band
  CHECK(set.count(StopReason::empty_cell) == 2);
  CHECK(set.count(StopReason::left_grid) == 1);
  // A seed in an empty cell: a line of just the seed, with the reason.
  const Vec2 in_band(0.5, 0.5);
  const auto none = trace_streamline<2>(s, in_band, opt);
  CHECK(none.points.size() == 1);
  CHECK(none.reason == StopReason::empty_cell);
  // max_length lands exactly: a line of length 0.27 (not a multiple of the step 0.02).
  opt.max_length = 0.27;
  const auto l = trace_streamline<2>(s, Vec2(0.25, 0.3), opt);
  CHECK(l.reason == StopReason::max_length);
  CHECK(l.length == doctest::Approx(0.27).epsilon(1e-14));
  CHECK((l.points.back() - Vec2(0.25, 0.3)).norm() == doctest::Approx(0.27).epsilon(1e-12));
  opt.max_length = 1e9;
  opt.max_steps = 5;
  const auto m = trace_streamline<2>(s, Vec2(0.25, 0.3), opt);
  CHECK(m.reason == StopReason::max_steps);
  CHECK(m.steps == 5);
  // Against the field: up instead of down, out through the top.
  opt.max_steps = 100000;
  opt.along = false;
  const auto up = trace_streamline<2>(s, Vec2(0.25, 0.95), opt);
  CHECK(up.reason == StopReason::left_grid);
  CHECK(up.points.back().y() > 1.0 - h_min);
}

TEST_CASE("Streamlines: seeds along the top of the data and below a given surface") {
  // A staircase of data: column i has valid cells j <= i (i < 4); column 4 is empty. The
  // top seeds are the centres of cells (i, i); stride 2 keeps columns 0 and 2.
  const auto grid = Grid<2>::covering({0, 0}, {0.49, 0.49}, Vec2::Constant(0.1));
  std::vector<Vec2> values(grid.size(), Vec2(0, -1));
  std::vector<std::uint8_t> valid(grid.size(), 0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j <= i; ++j) valid[grid.flatten({i, j})] = 1;
  const GridSampler<2> s(grid, values, valid);
  const auto seeds = seeds_along_top(s);
  REQUIRE(seeds.size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(seeds[i].isApprox(grid.center(grid.flatten({i, i}))));
  CHECK(seeds_along_top(s, 2).size() == 2);
  // Below a free surface h(x) = 1 - x, 0.05 deep.
  const std::vector<Vec<1>> xs = {Vec<1>(0.0), Vec<1>(0.5)};
  const auto below = seeds_below_surface<2>(std::span<const Vec<1>>(xs),
                                            [](const Vec<1>& q) { return 1 - q[0]; }, 0.05);
  CHECK(below[1].isApprox(Vec2(0.5, 0.45)));
}

TEST_CASE("Streamlines: seeds on a lattice of cells where the field is drawn") {
  // A 5 x 5 grid, value (0, j) in row j (|value| = j), row 4 without data. Stride 2 visits
  // cells 1 and 3 of each axis: (1,1), (3,1), (1,3), (3,3), first axis fastest; all valid
  // with |value| 1 and 3. A threshold of 2 keeps row 3 only; stride 1 with no threshold
  // gives every valid cell (20); stride 6 starts at cell 3 and gives (3,3) alone.
  const auto grid = Grid<2>::covering({0, 0}, {0.49, 0.49}, Vec2::Constant(0.1));
  std::vector<Vec2> values(grid.size());
  std::vector<std::uint8_t> valid(grid.size(), 0);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      values[grid.flatten({i, j})] = Vec2(0, j);
      valid[grid.flatten({i, j})] = j < 4;
    }
  const GridSampler<2> s(grid, values, valid);
  const auto all = seeds_on_lattice(s, 2);
  REQUIRE(all.size() == 4);
  CHECK(all[0].isApprox(grid.center(grid.flatten({1, 1}))));
  CHECK(all[1].isApprox(grid.center(grid.flatten({3, 1}))));
  CHECK(all[2].isApprox(grid.center(grid.flatten({1, 3}))));
  CHECK(all[3].isApprox(grid.center(grid.flatten({3, 3}))));
  const auto fast = seeds_on_lattice(s, 2, 2.0);
  REQUIRE(fast.size() == 2);
  CHECK(fast[0].isApprox(grid.center(grid.flatten({1, 3}))));
  CHECK(seeds_on_lattice(s, 1).size() == 20);
  REQUIRE(seeds_on_lattice(s, 6).size() == 1);
  CHECK(seeds_on_lattice(s, 6)[0].isApprox(grid.center(grid.flatten({3, 3}))));
  CHECK_THROWS_WITH_AS(seeds_on_lattice(s, 0), doctest::Contains("stride must be >= 1"), Error);
}

TEST_CASE("Streamlines in 3D: trilinear interpolation, a horizontal circle and a vertical drop") {
  // u = (-y, x, 0) on a 3D grid: trilinear interpolation is exact for it, so the line from
  // (1, 0, 0.5) is the horizontal unit circle at z = 0.5: RK4 with 128 steps closes it to
  // the 2D accuracy (radius drift ~ 8e-9, phase 9e-8; 1e-6 bound), z unchanged exactly.
  const auto grid =
      Grid<3>::covering({-1.5, -1.5, 0}, {1.5, 1.5, 1}, Vec3::Constant(0.1), Vec3::Constant(0.05));
  const GridSampler<3> s(field_of(grid, [](const Vec3& x) { return Vec3(-x.y(), x.x(), 0); }));
  TraceOptions opt;
  opt.step = 2 * k_pi / 128;
  opt.max_length = 2 * k_pi;
  const auto line = trace_streamline<3>(s, Vec3(1, 0, 0.5), opt);
  CHECK(line.reason == StopReason::max_length);
  CHECK((line.points.back() - Vec3(1, 0, 0.5)).norm() < 1e-6);
  for (const auto& p : line.points) CHECK(p.z() == doctest::Approx(0.5).epsilon(1e-14));
  // A downward field leaves through the bottom z = 0.
  const GridSampler<3> d(field_of(grid, [](const Vec3&) { return Vec3(0, 0, -1); }));
  const auto drop = trace_streamline<3>(d, Vec3(0.2, 0.3, 0.95), TraceOptions{});
  CHECK(drop.reason == StopReason::left_grid);
  CHECK(drop.points.back().z() < 0.1 / 1024);
  CHECK(drop.points.back().x() == 0.2);
}

TEST_CASE("Streamlines of a 3D pile's axisymmetric field: lines in (r, z) bend outward") {
  // 3D particles on a lattice filling r < 0.3, 0 < z < 0.2 about the z axis, each with the
  // vector 0.3 e_r - e_z (outward and down, like R under a narrow-source pile). Binned on
  // (r, z) cells every cell mean is (0.3, -1) to round-off wherever the cell has particles, so
  // the line from (0.05, 0.19) is straight with dr/dz = -0.3 until it leaves the data.
  Field<Axisymmetric> f(Grid<2>::covering({0, 0}, {0.3, 0.2}, Vec2::Constant(0.02)));
  for (double x = -0.295; x < 0.3; x += 0.01)
    for (double y = -0.295; y < 0.3; y += 0.01)
      for (double z = 0.005; z < 0.2; z += 0.01) {
        const double r = std::hypot(x, y);
        if (r >= 0.3 || r == 0) continue;
        f.add(Vec3(x, y, z), Vec3(0.3 * x / r, 0.3 * y / r, -1));
      }
  f.end_realization();
  const GridSampler<2> s(f);
  const auto line = trace_streamline<2>(s, Vec2(0.05, 0.19), TraceOptions{});
  CHECK(line.reason == StopReason::left_grid);  // out through the bottom z = 0
  for (const auto& p : line.points)  // r - 0.05 = 0.3 (0.19 - z), to interpolation round-off
    CHECK(p.x() - 0.05 == doctest::Approx(0.3 * (0.19 - p.y())).epsilon(1e-9).scale(1));
  CHECK(line.points.back().y() < 0.02 / 1024);
}
