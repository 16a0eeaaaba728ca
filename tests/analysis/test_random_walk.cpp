// The random-walk model (SPEC §6, paper Methods 1): hand-built networks with known
// answers, conservation, agreement of Monte Carlo with the exact sweep, determinism.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>
#include <utility>
#include <vector>

#include "grainline/analysis/random_walk.hpp"
#include "networks.hpp"

using namespace grainline;
using namespace grainline::analysis;
using grainline::test::add_particle;
using grainline::test::at;
using grainline::test::connect;
using grainline::test::touch_plane;

namespace {

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// "To rounding": a few ulps of the total per particle visited.
double rounding(double total, std::size_t terms) {
  return 8 * std::numeric_limits<double>::epsilon() * total * static_cast<double>(terms);
}

}  // namespace

TEST_CASE_TEMPLATE("RW: a chain passes each particle's weight and all above it straight down",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  const int m = 10;
  const auto net = test::chain<D>(m);
  // Exact: contact k carries sum_{p=k+1}^{m} p; integers, so exact equality.
  const auto ex = random_walk_exact(net);
  CHECK(ex.boundary_load[0] == m * (m + 1) / 2.0);
  for (int k = 0; k < m; ++k) CHECK(ex.contact_load[k] == (m * (m + 1) - k * (k + 1)) / 2.0);
  // MC: one path, so every walk agrees; fixed-point rounding only (2^-62 of the total).
  const auto mc = random_walk_monte_carlo(net, MonteCarloOptions{.walks_per_source = 7});
  for (int k = 0; k < m; ++k) CHECK(mc.contact_load[k] == doctest::Approx(ex.contact_load[k]).epsilon(1e-15));
  CHECK(mc.steps_taken == 7u * m * (m + 1) / 2);  // particle p walks p steps
}

TEST_CASE_TEMPLATE("RW: symmetric binary tree gives every leaf exactly 1 - 2^-L", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  const int levels = 6;
  const auto net = test::binary_tree<D>(levels);
  const auto ex = random_walk_exact(net);
  int leaves = 0;
  for (std::size_t i = 0; i < net.size(); ++i)
    if (net.role[i] == Role::base) {
      ++leaves;
      CHECK(ex.boundary_load[i] == 1.0 - std::ldexp(1.0, -levels));  // dyadic: exact
    }
  CHECK(leaves == 64);
  // A node at level l carries 2 - 2^-l (itself plus half of everything above):
  // each of its two down contacts carries half of it.
  CHECK(ex.contact_load[0] == 0.5);  // root's contacts
  CHECK(ex.contact_load[1] == 0.5);
}

TEST_CASE("RW: on a triangular lattice the apex's weight spreads as Pascal's triangle") {
  const int m = 40;
  std::vector<std::vector<int>> rows;
  const auto net = test::pascal_lattice<2>(m, false, &rows);
  const auto ex = random_walk_exact(net);
  // Base load of (m, k) = C(m, k) / 2^m: dyadic rationals below 2^53, so the sweep (which
  // only halves and adds) must give them exactly.
  double binom = 1;  // C(m, k)
  for (int k = 0; k <= m; ++k) {
    CHECK(ex.boundary_load[rows[m][k]] == std::ldexp(binom, -m));
    binom = binom * (m - k) / (k + 1);
  }
  // Horizontal contacts (n·ĝ = 0 exactly) carry nothing.
  const std::size_t first_horizontal = static_cast<std::size_t>(2 * (m * (m + 1) / 2));
  for (std::size_t c = first_horizontal; c < net.contacts.size(); ++c) CHECK(ex.contact_load[c] == 0.0);
  CHECK(ex.balance() == 0.0);
}

TEST_CASE("RW: a rattler keeps its weight and a dead end strands what reaches it, exactly") {
  ContactNetwork<2> net;
  const int b0 = add_particle(net, at<2>(0, 0), 0, Role::base);
  add_particle(net, at<2>(4, 0), 0, Role::base);  // a base particle nothing reaches
  const int p1 = add_particle(net, at<2>(0, 1), 1);
  const int p2 = add_particle(net, at<2>(0, 2), 2);
  const int rattler = add_particle(net, at<2>(10, 5), 4);  // no contacts at all
  const int dead = add_particle(net, at<2>(4, 2.5), 8);    // touched only from above
  const int e = add_particle(net, at<2>(4, 3.5), 16);      // rests on the dead end only
  const int f = add_particle(net, at<2>(2, 3), 32);        // on p2 and on the dead end
  connect(net, p1, b0);
  connect(net, p2, p1);
  connect(net, e, dead);
  connect(net, f, p2);
  connect(net, dead, f);  // stored from the lower particle: counts for f
  // Expected (powers of two, so exact): base 1 + 2 + 32/2; dead end 8 + 16 + 16; rattler 4.
  for (const bool exact : {true, false}) {
    CAPTURE(exact);
    const auto r = exact ? random_walk_exact(net)
                         : random_walk_monte_carlo(net, MonteCarloOptions{.walks_per_source = 2000, .seed = 3});
    CHECK(r.dead_ends == 2);
    CHECK(r.stranded_own == 12.0);  // rattler + dead end's own weight: exact in both
    CHECK(r.stranded[rattler] == 4.0);
    if (exact) {
      CHECK(r.stranded_arrived == 32.0);
      CHECK(r.stranded[dead] == 40.0);
      CHECK(r.boundary_load[b0] == 19.0);
    } else {
      // f's 2000 walks split binomially: sd of the load = 32 * 0.5 / sqrt(2000) = 0.36.
      CHECK(std::abs(r.stranded_arrived - 32.0) < 5 * 0.36);
      CHECK(r.stranded[dead] + r.boundary_load[b0] == doctest::Approx(59.0).epsilon(1e-14));
    }
    CHECK(std::abs(r.balance()) <= rounding(63, 10));
  }
}

TEST_CASE_TEMPLATE("RW: weight is conserved to rounding, exact and Monte Carlo", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  auto net = test::random_layers<D>(12, 30, 15.0, 11);
  // Add a frictional side wall touched by a few particles, a floor, and two rattlers.
  NetworkPlane<D> wall;
  wall.point = Vec<D>::Zero();
  wall.normal = Vec<D>::Unit(0);  // x = 0, pointing into the packing
  wall.mu = 0.5;
  net.planes.push_back(wall);
  NetworkPlane<D> floor;
  floor.point = at<D>(0, -0.5);
  floor.normal = up<D>();
  floor.role = Role::base;
  net.planes.push_back(floor);
  for (int i = 0; i < 30; i += 7) touch_plane(net, i, 0);
  touch_plane(net, 40, 1);
  add_particle(net, at<D>(3, 20), 2.0);
  add_particle(net, at<D>(5, 20), 3.0);
  const double total = net.total_weight();
  const auto ex = random_walk_exact(net);
  const auto mc = random_walk_monte_carlo(net, MonteCarloOptions{.walks_per_source = 25, .seed = 5});
  for (const auto* r : {&ex, &mc}) {
    CHECK(r->source_weight == doctest::Approx(total).epsilon(1e-15));
    // Σ F_j + plane loads + stranded = Σ W_i: the exact sweep rounds once per split, the MC
    // once per source (fixed point 2^-62 of the total), so both are far below 1e-12.
    CHECK(std::abs(r->balance()) <= 1e-12 * total);
    CHECK(r->absorbed_by_planes() > 0);
    CHECK(r->stranded_own == 5.0);
  }
}

TEST_CASE("RW: Monte Carlo agrees with the exact sweep within its own error estimate") {
  // z_j = (F_MC - F_exact) / sd_estimated, chi^2/n = mean z^2 over base particles (n = 44)
  // and over contacts (n ~ 1270), averaged over 10 seeds. If the MC is unbiased and its
  // variance estimate right, the expectation is 1. Measured over 400 seeds, one seed's
  // value has sd 0.25 (base; low-count particles give a heavy upper tail) and 0.06
  // (contacts), so the 10-seed means have sd 0.08 and 0.02: bands of +-0.25 and +-0.1 are
  // 3 and 5 sigma. A variance off by 30 %, or a biased MC, fails.
  const auto net = test::random_layers<2>(12, 50, 40.0, 21);
  const DownwardGraph<2> g(net);
  const auto ex = random_walk_exact(net, g);
  auto chi2 = [](const auto& est, const auto& var, const auto& ref) {
    double s = 0;
    int n = 0;
    for (std::size_t j = 0; j < ref.size(); ++j)
      if (var[j] > 0) {
        s += (est[j] - ref[j]) * (est[j] - ref[j]) / var[j];
        ++n;
      }
    return std::pair{s / n, n};
  };
  double base = 0, contacts = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto mc = random_walk_monte_carlo(
        net, g, MonteCarloOptions{.walks_per_source = 40, .seed = seed, .estimate_variance = true});
    const auto [b, nb] = chi2(mc.boundary_load, mc.boundary_load_variance, ex.boundary_load);
    const auto [c, nc] = chi2(mc.contact_load, mc.contact_load_variance, ex.contact_load);
    REQUIRE(nb > 40);
    REQUIRE(nc > 1000);
    base += b / 10;
    contacts += c / 10;
  }
  CAPTURE(base);
  CAPTURE(contacts);
  CHECK(std::abs(base - 1) < 0.25);
  CHECK(std::abs(contacts - 1) < 0.1);
}

TEST_CASE("RW: Monte Carlo error falls like RW^-1/2") {
  // RMS error of the base loads against the exact sweep, averaged (in squares) over 4 seeds,
  // for RW = 4, 16, 64, 256. log-log slope should be -1/2: with ~40 base particles and 4
  // seeds the relative sd of each mean-square error is ~ sqrt(2/160) = 0.11, i.e. 0.06 in
  // log(RMS), and the fitted slope over log(RW) spanning 4.2 has sd ~ 0.02: |slope + 0.5|
  // < 0.08 is a 4-sigma band (measured over 50 such fits: -0.54 .. -0.44), while a wrong
  // scaling (e.g. RW^-1, or an error that does not fall) fails by far.
  const auto net = test::random_layers<2>(10, 40, 30.0, 4);
  const DownwardGraph<2> g(net);
  const auto ex = random_walk_exact(net, g);
  std::vector<double> lx, ly;
  for (int rw : {4, 16, 64, 256}) {
    double ms = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const auto mc = random_walk_monte_carlo(net, g, MonteCarloOptions{.walks_per_source = rw, .seed = seed});
      for (std::size_t j = 0; j < net.size(); ++j)
        if (net.role[j] == Role::base) {
          const double d = mc.boundary_load[j] - ex.boundary_load[j];
          ms += d * d;
        }
    }
    lx.push_back(std::log(rw));
    ly.push_back(0.5 * std::log(ms));
  }
  const double mx = sum(lx) / 4, my = sum(ly) / 4;
  double sxy = 0, sxx = 0;
  for (int k = 0; k < 4; ++k) {
    sxy += (lx[k] - mx) * (ly[k] - my);
    sxx += (lx[k] - mx) * (lx[k] - mx);
  }
  const double slope = sxy / sxx;
  CAPTURE(slope);
  CHECK(std::abs(slope + 0.5) < 0.08);
}

TEST_CASE_TEMPLATE("RW: same seed gives the same bits, on 1 or 2 threads, another seed differs",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  const auto net = test::random_layers<D>(16, 40, 20.0, 9);  // 600 sources: 3 work blocks
  const DownwardGraph<D> g(net);
  MonteCarloOptions o{.walks_per_source = 10, .seed = 77, .threads = 1, .estimate_variance = true};
  const auto a = random_walk_monte_carlo(net, g, o);
  const auto b = random_walk_monte_carlo(net, g, o);
  o.threads = 2;
  const auto c = random_walk_monte_carlo(net, g, o);
  for (const auto* r : {&b, &c}) {
    CHECK(r->boundary_load == a.boundary_load);
    CHECK(r->contact_load == a.contact_load);
    CHECK(r->through_load == a.through_load);
    CHECK(r->contact_load_variance == a.contact_load_variance);
    CHECK(r->steps_taken == a.steps_taken);
  }
  o.seed = 78;
  const auto d = random_walk_monte_carlo(net, g, o);
  CHECK(d.contact_load != a.contact_load);
}

TEST_CASE("RW: plane walls under the friction-cone reading") {
  // One particle on a base particle, touching a frictional wall (left) and a frictionless
  // wall (right); another resting on a floor plane.
  ContactNetwork<2> net;
  const int base = add_particle(net, at<2>(1, 0), 0, Role::base);
  const int p = add_particle(net, at<2>(1, 1), 1);
  const int q = add_particle(net, at<2>(5, 0.5), 2);
  NetworkPlane<2> left{at<2>(0.5, 0), Vec2(1, 0), 0.5, Role::wall};
  NetworkPlane<2> right{at<2>(1.5, 0), Vec2(-1, 0), 0.0, Role::wall};
  NetworkPlane<2> floor{at<2>(0, 0), Vec2(0, 1), 0.0, Role::base};
  net.planes = {left, right, floor};
  connect(net, p, base);
  touch_plane(net, p, 0);
  touch_plane(net, p, 1);
  touch_plane(net, q, 2);
  SUBCASE("friction cone (default): frictional wall and floor take load, frictionless never") {
    const auto r = random_walk_exact(net);
    CHECK(r.plane_load[0] == 0.5);
    CHECK(r.plane_load[1] == 0.0);
    CHECK(r.plane_load[2] == 2.0);
    CHECK(r.boundary_load[base] == 0.5);
  }
  SUBCASE("geometric: only the floor") {
    const auto r = random_walk_exact(net, UniformChoice{}, DownwardOptions{.planes = PlaneSupport::geometric});
    CHECK(r.plane_load[0] == 0.0);
    CHECK(r.plane_load[2] == 2.0);
    CHECK(r.boundary_load[base] == 1.0);
  }
  SUBCASE("none: the particle on the floor is stranded") {
    const auto r = random_walk_exact(net, UniformChoice{}, DownwardOptions{.planes = PlaneSupport::none});
    CHECK(r.absorbed_by_planes() == 0.0);
    CHECK(r.stranded[q] == 2.0);
    CHECK(r.boundary_load[base] == 1.0);
  }
  SUBCASE("a wall overhanging beyond the friction cone supports nothing") {
    // Wall normal tilted 45 degrees downward into the packing: n_contact·ĝ = -0.707, below
    // -mu/sqrt(1+mu^2) = -0.447 for mu = 0.5, so no support.
    net.planes[0].normal = Vec2(1, -1).normalized();
    net.contacts[1].normal = -net.planes[0].normal;
    const auto r = random_walk_exact(net);
    CHECK(r.plane_load[0] == 0.0);
    net.planes[0].mu = 1.5;  // cone half-angle 56 degrees: now it holds
    net.contacts[1].normal = -net.planes[0].normal;
    CHECK(random_walk_exact(net).plane_load[0] == 0.5);
  }
}

TEST_CASE("RW: choice policies weight by normal force or by alignment with gravity") {
  ContactNetwork<2> net;
  const int l = add_particle(net, at<2>(-0.5, 0), 0, Role::base);
  const int r = add_particle(net, at<2>(1.0, 0), 0, Role::base);
  const int p = add_particle(net, at<2>(0, 1), 1);
  connect(net, p, l, 1.0);  // n·ĝ = 1/sqrt(1.25) = 0.894
  connect(net, p, r, 3.0);  // n·ĝ = 1/sqrt(2) = 0.707
  const auto u = random_walk_exact(net);
  CHECK(u.boundary_load[l] == 0.5);
  const auto f = random_walk_exact(net, NormalForceChoice{});
  CHECK(f.boundary_load[l] == doctest::Approx(0.25).epsilon(1e-15));
  CHECK(f.boundary_load[r] == doctest::Approx(0.75).epsilon(1e-15));
  const auto a = random_walk_exact(net, AlignmentChoice{2.0});
  const double cl = 1 / std::sqrt(1.25), cr = 1 / std::sqrt(2.0);
  CHECK(a.boundary_load[l] == doctest::Approx(cl * cl / (cl * cl + cr * cr)).epsilon(1e-14));
  // The MC follows the same policy: 4000 walks, sd sqrt(0.25 * 0.75 / 4000) = 0.007.
  const auto m = random_walk_monte_carlo(net, MonteCarloOptions{.walks_per_source = 4000}, NormalForceChoice{});
  CHECK(std::abs(m.boundary_load[r] - 0.75) < 5 * 0.007);
  // A negative weight is a user error.
  auto bad = [](const Support<2>&) { return -1.0; };
  CHECK_THROWS_WITH_AS(DownwardGraph<2>(net, bad), doctest::Contains("weight"), Error);
}

TEST_CASE("RW: exact height ties and near-horizontal contacts are ordered by the graph") {
  // a and b at exactly the same height (horizontal contact: ignored); c a hair (1e-9) below
  // b and touching it: b steps onto c. The graph, not a height sort, orders b before c.
  ContactNetwork<2> net;
  const int base = add_particle(net, at<2>(1, -1), 0, Role::base);
  const int a = add_particle(net, at<2>(0, 0), 1);
  const int b = add_particle(net, at<2>(1, 0), 2);
  const int c = add_particle(net, at<2>(2, -1e-9), 4);
  const int hs = connect(net, a, b);  // exactly horizontal
  const int bc = connect(net, b, c);  // n·ĝ = 1e-9: downward for b
  const int tiny = connect(net, c, a);
  net.contacts[tiny].normal = Vec2(-1, -1e-14).normalized();  // within tolerance: ignored
  connect(net, a, base);
  connect(net, c, base);
  const DownwardGraph<2> g(net);
  CHECK(g.steps(a).size() == 1);
  CHECK(g.steps(b).size() == 1);
  CHECK(g.steps(b)[0].target == c);
  const auto r = random_walk_exact(net, g);
  CHECK(r.contact_load[hs] == 0.0);
  CHECK(r.contact_load[tiny] == 0.0);
  CHECK(r.contact_load[bc] == 2.0);
  CHECK(r.boundary_load[base] == 7.0);
}

TEST_CASE("RW: inconsistent normals that close a cycle are reported, not walked forever") {
  ContactNetwork<2> net;
  const int a = add_particle(net, at<2>(0, 0), 1);
  const int b = add_particle(net, at<2>(1, 0), 1);
  const int c = add_particle(net, at<2>(0.5, 1), 1);
  // Each normal says "the next one is below me": a -> b -> c -> a.
  for (auto [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    NetworkContact<2> k;
    k.a = x;
    k.b = y;
    k.normal = Vec2(0, -1);
    net.contacts.push_back(k);
  }
  CHECK_THROWS_WITH_AS(DownwardGraph<2>{net}, doctest::Contains("cycle"), Error);
  // A graph from another network is refused.
  const auto other = test::chain<2>(3);
  const DownwardGraph<2> g(other);
  net.contacts.clear();
  CHECK_THROWS_WITH_AS(random_walk_exact(net, g), doctest::Contains("different network"), Error);
}
