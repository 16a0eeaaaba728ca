// The continuum limit (paper Methods 2, eq. 5): the finite-volume solver against the
// analytic Gaussian spreading of a point load, conservation, the stability limit, and the
// transition-statistics estimator against lattices with known v and D.
#include <doctest/doctest.h>

#include <cmath>
#include <type_traits>
#include <vector>

#include "grainline/analysis/drift_diffusion.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/core/rng.hpp"
#include "networks.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {

constexpr double k_t = 8.0;  // depth marched ("time")

template <int D>
struct GaussianCase {
  Lateral<D> v;
  LateralMatrix<D> d;
  GaussianCase() {
    v.setZero();
    d.setZero();
    v[0] = 0.3;
    d(0, 0) = 0.1;
    if constexpr (D == 3) {
      v[1] = -0.2;
      d(1, 1) = 0.05;
    }
  }
};

template <int D>
struct GaussianRun {
  Lateral<D> mean_error, var_error;
  double l1 = 0;             // Σ |W_cell - exact cell mass|
  double dt = 0;             // the step used
  DriftDiffusionSolution<D> sol;
};

// Point load of weight 1 at lateral 0, depth 0, on a grid where 0 is a cell centre; marched
// to depth k_t with constant v, D. Exact: Gaussian, mean v t, variance 2 D t per axis.
template <int D>
GaussianRun<D> gaussian_run(double h, Advection adv) {
  const GaussianCase<D> c;
  ContinuumGrid<D> g;
  g.cell = h;
  g.layer = k_t;
  g.layers = 1;
  g.origin[0] = -6 - h / 2;
  g.cells[0] = static_cast<int>(std::lround(18 / h)) + 1;
  if constexpr (D == 3) {
    g.origin[1] = -8 - h / 2;
    g.cells[1] = static_cast<int>(std::lround(14 / h)) + 1;
  }
  const auto f = DriftDiffusionField<D>::uniform(g, c.v, c.d);
  const std::vector<PointSource<D>> src{{Lateral<D>::Zero(), 0.0, 1.0}};
  DriftDiffusionOptions o;
  o.advection = adv;
  GaussianRun<D> r;
  r.sol = solve_drift_diffusion(f, src, k_t, o);
  r.dt = k_t / static_cast<double>(r.sol.steps);
  Lateral<D> m = Lateral<D>::Zero(), var = Lateral<D>::Zero();
  for (std::size_t i = 0; i < r.sol.base.size(); ++i) m += r.sol.base[i] * g.centre(i);
  for (std::size_t i = 0; i < r.sol.base.size(); ++i) {
    const Lateral<D> dx = g.centre(i) - m;
    var += r.sol.base[i] * dx.cwiseProduct(dx);
  }
  for (int k = 0; k < D - 1; ++k) {
    r.mean_error[k] = m[k] - c.v[k] * k_t;
    r.var_error[k] = var[k] - 2 * c.d(k, k) * k_t;
  }
  for (std::size_t i = 0; i < r.sol.base.size(); ++i) {
    double p = 1;
    for (int k = 0; k < D - 1; ++k) {
      const double x = g.centre(i)[k], mu = c.v[k] * k_t, s2 = 2 * c.d(k, k) * k_t;
      p *= std::exp(-(x - mu) * (x - mu) / (2 * s2)) / std::sqrt(2 * k_pi * s2) * h;
    }
    r.l1 += std::abs(r.sol.base[i] - p);
  }
  return r;
}

}  // namespace

TEST_CASE_TEMPLATE("Continuum: upwind spreads a point load with mean v t and variance 2 D t + v t (h - v dt)",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // First-order upwind has, for constant v, an exact discrete first moment and a numerical
  // diffusion that adds exactly v (h - v dt) per unit depth to the variance (its modified
  // equation). So the measured error must equal that term, and halve with h: order 1.
  constexpr int D = T::value;
  const GaussianCase<D> c;
  std::vector<double> hs = D == 2 ? std::vector<double>{0.4, 0.2, 0.1, 0.05} : std::vector<double>{0.4, 0.2};
  std::vector<double> err;
  for (double h : hs) {
    const auto r = gaussian_run<D>(h, Advection::upwind);
    CAPTURE(h);
    for (int k = 0; k < D - 1; ++k) {
      // Tails at the reflecting edges are < 1e-9 of the weight.
      CHECK(std::abs(r.mean_error[k]) < 1e-7);
      const double predicted = std::abs(c.v[k]) * k_t * (h - std::abs(c.v[k]) * r.dt);
      CHECK(r.var_error[k] == doctest::Approx(predicted).epsilon(1e-6));
    }
    CHECK(std::abs(r.sol.balance()) < 1e-14);
    CHECK(r.sol.min_value >= 0.0);
    CHECK(r.sol.max_step_ratio <= 0.9 + 1e-12);
    err.push_back(r.var_error[0]);
  }
  const double order = std::log2(err[err.size() - 2] / err.back());
  CAPTURE(order);
  CHECK(order > 0.75);  // 1 - O(v dt / h), which shrinks as dt ~ h² under refinement
  CHECK(order < 1.1);
}

TEST_CASE_TEMPLATE("Continuum: van Leer converges at second order to the Gaussian", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  // Measured on refinement: 2D variance errors 0.031, 0.0064, 0.0012 at h = 0.2, 0.1, 0.05
  // (order 2.3-2.4), L1 errors order 2.1-2.3; 3D at h = 0.4 -> 0.2, order 2.3 (variance).
  // A limiter clipping the smooth peak would show order ~1; >= 1.8 demands second order.
  constexpr int D = T::value;
  std::vector<double> hs = D == 2 ? std::vector<double>{0.2, 0.1, 0.05} : std::vector<double>{0.4, 0.2};
  std::vector<double> var_err, l1;
  for (double h : hs) {
    const auto r = gaussian_run<D>(h, Advection::van_leer);
    CHECK(std::abs(r.sol.balance()) < 1e-14);
    CHECK(r.sol.min_value >= 0.0);
    var_err.push_back(std::abs(r.var_error[0]));
    l1.push_back(r.l1);
    // The limited face values move the first moment by O(h); measured <= 0.03 h.
    CHECK(std::abs(r.mean_error[0]) < 0.05 * h);
  }
  for (std::size_t k = 1; k < hs.size(); ++k) {
    const double ov = std::log2(var_err[k - 1] / var_err[k]);
    CAPTURE(ov);
    CHECK(ov > 1.8);
    if (D == 2) {
      const double ol = std::log2(l1[k - 1] / l1[k]);
      CAPTURE(ol);
      CHECK(ol > 1.8);
    }
  }
}

TEST_CASE("Continuum: weight is conserved with varying coefficients, reflecting or absorbing edges") {
  // Random v in [-0.5, 0.5], D in [0, 0.3] per cell and layer, 200 sources at random depths.
  // Flux form: interior fluxes cancel, so Σ base + edge outflow = Σ sources to rounding.
  ContinuumGrid<2> g;
  g.cell = 1;
  g.layer = 2;
  g.layers = 10;
  g.cells[0] = 40;
  auto f = DriftDiffusionField<2>::uniform(g, Lateral<2>::Zero(), LateralMatrix<2>::Zero());
  Rng rng(2);
  for (std::size_t c = 0; c < f.drift.size(); ++c) {
    f.drift[c][0] = rng.uniform(-0.5, 0.5);
    f.diffusion[c](0, 0) = rng.uniform(0, 0.3);
  }
  std::vector<PointSource<2>> src;
  double total = 0;
  for (int k = 0; k < 200; ++k) {
    src.push_back({Lateral<2>(rng.uniform(0, 40)), rng.uniform(0, 20), rng.uniform(0.5, 1.5)});
    total += src.back().weight;
  }
  for (const auto adv : {Advection::upwind, Advection::van_leer})
    for (const auto edges : {LateralEdge::reflecting, LateralEdge::absorbing}) {
      DriftDiffusionOptions o{adv, edges, 1.0};  // right at the limit: still positive
      const auto s = solve_drift_diffusion(f, src, 25.0, o);
      CHECK(s.source_weight == doctest::Approx(total).epsilon(1e-15));
      CHECK(std::abs(s.balance()) < 1e-12 * total);
      CHECK(s.min_value >= -1e-15 * total);
      CHECK(s.max_step_ratio <= 1.0 + 1e-12);
      if (edges == LateralEdge::reflecting) CHECK(s.edge_outflow == 0.0);
      else CHECK(s.edge_outflow > 0.0);
    }
  // The limit is enforced: a Courant number above 1 is refused.
  DriftDiffusionOptions bad;
  bad.courant = 1.5;
  CHECK_THROWS_WITH_AS(solve_drift_diffusion(f, src, 25.0, bad), doctest::Contains("courant"), Error);
}

TEST_CASE("Continuum: transition statistics of a triangular lattice give v = 0, D = 1/(4 sqrt 3)") {
  // Steps (±1/2, depth sqrt(3)/2) with probability 1/2: E[τ] = sqrt(3)/2, Var ξ = 1/4, so
  // v = 0 and D = ½ (1/4) / (sqrt(3)/2) exactly, in every cell that holds particles.
  const auto net = test::pascal_lattice<2>(20, true);
  const DownwardGraph<2> g(net);
  TransitionStatistics<2> stats(continuum_grid_for(net, 1.0, 1.0));
  stats.add(net, g);
  const auto f = stats.field();
  int defined = 0;
  for (std::size_t c = 0; c < f.drift.size(); ++c) {
    CHECK(std::abs(f.drift[c][0]) < 1e-15);
    CHECK(f.diffusion[c](0, 0) == doctest::Approx(1 / (4 * std::sqrt(3.0))).epsilon(1e-13));
    defined += f.samples[c] > 0;
  }
  CHECK(defined > 100);
  // Merging a second realization leaves the estimate unchanged.
  TransitionStatistics<2> twice = stats;
  twice.merge(stats);
  CHECK(twice.field().diffusion[50](0, 0) == doctest::Approx(f.diffusion[50](0, 0)).epsilon(1e-14));
}

namespace {
// Walkers prefer the right support 3 : 1 (a policy the user could write).
struct RightBiased {
  double operator()(const Support<2>& s) const { return s.direction.x() > 0 ? 3.0 : 1.0; }
};
}  // namespace

TEST_CASE("Continuum: its base profile matches the RW's on lattices with known drift") {
  // Uniform choice: RW base = binomial sums, continuum = Gaussian of variance 2 D depth.
  // Biased 3:1: v = (1/4)/(sqrt(3)/2) = 0.2887, D = ½ (3/16)/(sqrt(3)/2) = 0.1083, so the
  // Gaussian has mean m/4 and variance 3m/16 like Bin(m, 3/4). Every particle is a source.
  // Measured (van Leer, cell = layer = 1, 7-cell smoothing): TV distance 0.0004 and 0.0008,
  // variances 71.87 vs 72.00 and 76.94 vs 76.81, means equal to 3e-7 and 0.05 %.
  // Bands: TV < 0.005, variance 1 %, mean 0.2 % (biased case).
  const int m = 40;
  const auto net = test::pascal_lattice<2>(m, true);
  ContinuumOptions<2> o;
  o.cell = 1.0;
  o.layer = 1.0;
  {
    const DownwardGraph<2> g(net);
    const auto cmp = compare_continuum_with_rw(net, g, random_walk_exact(net, g), o);
    CAPTURE(cmp.distance);
    CHECK(cmp.distance < 0.005);
    CHECK(std::abs(cmp.solution.balance()) < 1e-12 * net.total_weight());
    CHECK(std::abs(cmp.mean_continuum[0] - cmp.mean_rw[0]) < 1e-5);  // edges 3 and 4 cells out
    CHECK(cmp.variance_continuum == doctest::Approx(cmp.variance_rw).epsilon(0.01));
  }
  {
    const DownwardGraph<2> g(net, RightBiased{});
    TransitionStatistics<2> s(continuum_grid_for(net, 1.0, 1.0));
    s.add(net, g);
    const auto f = s.field();
    CHECK(f.drift[100][0] == doctest::Approx(0.25 / (std::sqrt(3.0) / 2)).epsilon(1e-13));
    CHECK(f.diffusion[100](0, 0) == doctest::Approx(0.5 * 3.0 / 16 / (std::sqrt(3.0) / 2)).epsilon(1e-13));
    const auto cmp = compare_continuum_with_rw(net, g, random_walk_exact(net, g), o);
    CAPTURE(cmp.distance);
    CHECK(cmp.distance < 0.005);
    CHECK(cmp.mean_continuum[0] == doctest::Approx(cmp.mean_rw[0]).epsilon(0.002));
    CHECK(cmp.variance_continuum == doctest::Approx(cmp.variance_rw).epsilon(0.01));
  }
}

TEST_CASE("Continuum: on a disordered layered network it reproduces the RW's base spread") {
  // 30 rows of 60 particles at random positions, each on its 1-3 nearest supports below.
  // Spatially varying v, D estimated per cell. Measured: means 31.09 vs 31.09, variances
  // 291.8 vs 290.0, smoothed TV distance 0.073 (the RW profile keeps the irregular spacing
  // of the random base particles; the unsmoothed distance is 0.30). Bands: mean 0.5 %,
  // variance 5 %, TV < 0.12.
  const auto net = test::random_layers<2>(30, 60, 60.0, 3, 0.0);
  const DownwardGraph<2> g(net);
  ContinuumOptions<2> o;
  o.cell = 1.0;
  o.layer = 1.0;
  const auto cmp = compare_continuum_with_rw(net, g, random_walk_exact(net, g), o);
  CAPTURE(cmp.distance);
  CHECK(cmp.mean_continuum[0] == doctest::Approx(cmp.mean_rw[0]).epsilon(0.005));
  CHECK(cmp.variance_continuum == doctest::Approx(cmp.variance_rw).epsilon(0.05));
  CHECK(cmp.distance < 0.12);
  CHECK(cmp.distance_unsmoothed > cmp.distance);
  CHECK(std::abs(cmp.solution.balance()) < 1e-12 * net.total_weight());
}

TEST_CASE("Continuum: in 3D, ensemble-estimated v and D reproduce the ensemble RW spread of a central load") {
  // Six random layered 3D networks (20 rows of 400 particles over 20 x 20); only top-row
  // particles within 3 of the centre carry weight, so the base spread is transport alone.
  // v, D merged over the ensemble on one grid (as the paper's fields are ensemble
  // averages); the RW base loads averaged likewise. Measured over 5 such ensembles:
  // variance ratio 0.99-1.05, means within 0.3 cells. Bands: 10 % and 0.6 cells.
  ContinuumGrid<3> grid;
  grid.origin = Lateral<3>(-3, -3);
  grid.cells = {26, 26};
  grid.top = 19.2;  // the highest a top-row centre can be
  grid.layers = 21;
  TransitionStatistics<3> stats(grid);
  std::vector<double> rw(grid.lateral_cells(), 0.0);
  std::vector<PointSource<3>> sources;
  const int ensemble = 6;
  double base_depth = 0, nbase = 0;
  for (int e = 0; e < ensemble; ++e) {
    auto net = test::random_layers<3>(20, 400, 20.0, 1000 + static_cast<std::uint64_t>(e), 0.0);
    for (std::size_t i = 0; i < net.size(); ++i) {
      const Vec3& x = net.position[i];
      if (net.role[i] == Role::bulk && !(i < 400 && std::hypot(x[0] - 10, x[1] - 10) < 3)) net.weight[i] = 0;
    }
    const DownwardGraph<3> g(net);
    stats.add(net, g);
    const auto r = random_walk_exact(net, g);
    const GravityFrame<3> f(net.gravity_direction);
    for (std::size_t i = 0; i < net.size(); ++i) {
      if (net.role[i] == Role::bulk && net.weight[i] > 0)
        sources.push_back({f.lateral(net.position[i]), grid.top - f.height(net.position[i]), net.weight[i] / ensemble});
      if (net.role[i] == Role::base) {
        base_depth += grid.top - f.height(net.position[i]);
        ++nbase;
        const double load = r.boundary_load[i] / ensemble;
        grid.deposit(f.lateral(net.position[i]), [&](std::size_t c, double s) { rw[c] += s * load; });
      }
    }
  }
  const auto sol = solve_drift_diffusion(stats.field(), sources, base_depth / nbase);
  auto moments = [&](const std::vector<double>& w) {
    double t = 0, var = 0;
    Lateral<3> m = Lateral<3>::Zero();
    for (std::size_t c = 0; c < w.size(); ++c) {
      t += w[c];
      m += w[c] * grid.centre(c);
    }
    m /= t;
    for (std::size_t c = 0; c < w.size(); ++c) var += w[c] / t * (grid.centre(c) - m).squaredNorm();
    return std::pair{m, var};
  };
  const auto [mc, vc] = moments(sol.base);
  const auto [mr, vr] = moments(rw);
  CAPTURE(vc);
  CAPTURE(vr);
  CHECK(vc == doctest::Approx(vr).epsilon(0.10));
  CHECK((mc - mr).norm() < 0.6);
  CHECK(std::abs(sol.balance()) < 1e-12 * sol.source_weight);
}
