// Profiles (SPEC §6): base stress windows and rings, ensemble statistics, the dip measure,
// silo depth profiles, the Janssen fit.
#include <doctest/doctest.h>

#include <cmath>
#include <type_traits>
#include <vector>

#include "grainline/analysis/profiles.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/boundary/particle_wall.hpp"
#include "grainline/core/rng.hpp"
#include "networks.hpp"

using namespace grainline;
using namespace grainline::analysis;
using grainline::test::add_particle;
using grainline::test::at;
using grainline::test::connect;
using grainline::test::touch_plane;

TEST_CASE("Profiles: DEM base load is the grains' force along gravity, base-base contacts left out") {
  ContactNetwork<2> net;
  const int b0 = add_particle(net, at<2>(-0.5, 0), 0, Role::base);
  const int b1 = add_particle(net, at<2>(0.5, 0), 0, Role::base);
  const int p = add_particle(net, at<2>(0, 0.866), 3.0);
  const int c0 = connect(net, p, b0, 2.0);
  const int c1 = connect(net, p, b1, 2.0);
  net.contacts[c1].ft = Vec2(0.3, 0.1);  // tangential force on p (a): on b1 it is -ft
  connect(net, b0, b1, 50.0);             // inside the base: not a grain's force
  const auto load = dem_boundary_load(net);
  const Vec2 g = net.gravity_direction;
  CHECK(load[b0] == doctest::Approx(net.contacts[c0].force_on_b().dot(g)));
  // fn (n·ĝ) - ft·ĝ = 2 * 0.866 + 0.1
  CHECK(load[b1] == doctest::Approx(2.0 * 0.866 + 0.1).epsilon(1e-3));
  CHECK(load[p] == 0.0);
}

TEST_CASE("Profiles: 2D base stress is the running mean over [x - 3 d_p, x + 3 d_p] over T_W") {
  // 21 base particles (d = 1) at x = -10..10, load on particle x equal to x + 11; one bulk
  // particle of weight 4 on the axis x = 0. Window mean at x: mean of (x' + 11) over the
  // particles within 3, over the footprint 1 and T_W = 4.
  ContactNetwork<2> net;
  for (int x = -10; x <= 10; ++x) add_particle(net, at<2>(x, 0), 0, Role::base);
  add_particle(net, at<2>(0, 5), 4.0);
  std::vector<double> load(net.size(), 0.0);
  for (int x = -10; x <= 10; ++x) load[x + 10] = x + 11;
  const BaseStressOptions<2> o{.d_p = 1.0};
  const auto p = base_stress_profile(net, load, o);
  REQUIRE(p.coord.size() == 21);
  for (std::size_t k = 0; k < 21; ++k) {
    const double x = p.coord[k];
    CHECK(x == doctest::Approx(static_cast<double>(k) - 10));
    const double lo = std::max(-10.0, x - 3), hi = std::min(10.0, x + 3);
    const double mean = (lo + hi) / 2 + 11;  // loads are linear in x
    CHECK(p.samples[k] == static_cast<std::size_t>(hi - lo + 1));
    CHECK(p.value[k] == doctest::Approx(mean / 4.0).epsilon(1e-14));
  }
  // Sampled away from any base particle: NaN, with 0 samples.
  const auto far = base_stress_profile(net, load, std::vector<double>{40.0}, o);
  CHECK(std::isnan(far.value[0]));
  CHECK(far.samples[0] == 0);
}

TEST_CASE("Profiles: 3D base stress averages rings of width 3 d_p about the axis") {
  ContactNetwork<3> net;
  add_particle(net, at<3>(0, 10, 0), 2.0);  // bulk, on the axis: T_W = 2
  // Base particles at radii 1 (load 1), 2 (load 3), 4 (load 10), 7 (load 0).
  const int a = add_particle(net, at<3>(1, 0, 0), 0, Role::base);
  const int b = add_particle(net, at<3>(0, 0, 2), 0, Role::base);
  const int c = add_particle(net, at<3>(0, 0, -4), 0, Role::base);
  const int d = add_particle(net, at<3>(7, 0, 0), 0, Role::base);
  std::vector<double> load(net.size(), 0.0);
  load[a] = 1;
  load[b] = 3;
  load[c] = 10;
  load[d] = 0;
  BaseStressOptions<3> o{.d_p = 1.0};
  o.axis = Lateral<3>(0, 0);
  const auto p = base_stress_profile(net, load, o);
  REQUIRE(p.coord.size() == 3);  // rings [0,3), [3,6), [6,9)
  const double area = base_footprint<3>(0.5);
  CHECK(area == doctest::Approx(std::sqrt(3.0) / 2));
  CHECK(p.value[0] == doctest::Approx(2.0 / area / 2.0));  // mean of 1 and 3, over T_W
  CHECK(p.value[1] == doctest::Approx(10.0 / area / 2.0));
  CHECK(p.value[2] == 0.0);
  CHECK(p.samples[0] == 2);
}

TEST_CASE("Profiles: on a real base line (d_p = 0.01 m) every interior 2D window holds 7 particles") {
  // The scene's base: 201 spheres of 0.01 m, centres from base_line_2d, so neighbours are
  // d_p apart only up to rounding and a window end lands on a centre. Exact comparisons
  // dropped the end particle in 55 of the 195 interior windows (-0.46 + 0.03 =
  // -0.43000000000000005 < -0.43). Counts are integers: no tolerance to choose.
  const double d = 0.01;
  ContactNetwork<2> net;
  const auto line = base_line_2d(201, d, 0.0);
  for (const auto& x : line) add_particle(net, x, 0, Role::base, 0.5 * d);
  add_particle(net, at<2>(0.0, 0.2), 1.0, Role::bulk, 0.5 * d);
  std::vector<double> load(net.size(), 0.0);
  for (std::size_t i = 0; i < line.size(); ++i) load[i] = 1.0 + static_cast<double>(i % 5);
  BaseStressOptions<2> o;  // d_p = 0.01 m by default
  o.axis = Lateral<2>::Zero();
  const auto p = base_stress_profile(net, load, o);
  REQUIRE(p.coord.size() == 201);
  std::size_t short_interior = 0;
  for (std::size_t k = 3; k + 3 < 201; ++k) short_interior += p.samples[k] != 7;
  CHECK(short_interior == 0);
  // Truncated end windows: the particles that exist within 3 d_p (4, 5, 6 of them).
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(p.samples[k] == 4 + k);
    CHECK(p.samples[200 - k] == 4 + k);
  }
  // The window mean is the mean of the 7 loads (each over its footprint d) over T_W = 1;
  // the loads cycle through 1..5, so a dropped end particle changes the mean.
  for (std::size_t k = 3; k + 3 < 201; ++k) {
    double s = 0;
    for (std::size_t j = k - 3; j <= k + 3; ++j) s += load[j];
    CHECK(p.value[k] == doctest::Approx(s / 7 / d).epsilon(1e-12));
  }
}

TEST_CASE("Profiles: 3D rings tile a lattice base with ring edges on particle centres") {
  // Base centres at distance k d_p from the axis (d_p = 0.01 m), computed two ways a scene
  // does: k * d, and |x0 + i d| along a line centred on the axis. Ring edges j * 3 d_p then
  // fall on centres. Each particle must be in exactly one ring, that of floor(k / 3):
  // exact comparisons put 0.12 in no ring and 0.15 and 0.21 in two. Counts: no tolerance.
  const double d = 0.01;
  ContactNetwork<3> net;
  add_particle(net, at<3>(0.0, 0.3), 1.0, Role::bulk, 0.5 * d);
  const int n = 39;
  const double x0 = -0.5 * 200 * d;
  for (int k = 0; k < n; ++k) {
    add_particle(net, at<3>(k * d, 0.0), 0, Role::base, 0.5 * d);
    add_particle(net, at<3>(0.0, 0.0, std::abs(x0 + (100 + k) * d)), 0, Role::base, 0.5 * d);
  }
  std::vector<double> load(net.size(), 1.0);
  BaseStressOptions<3> o;
  o.axis = Lateral<3>::Zero();
  std::vector<double> rings;
  for (int j = 0; j < n / 3; ++j) rings.push_back((j + 0.5) * 3 * d);
  const auto p = base_stress_profile(net, load, rings, o);
  for (int j = 0; j < n / 3; ++j) CHECK(p.samples[j] == 6);  // 3 distances, 2 particles each
}

TEST_CASE("Profiles: the RW base stress of a Pascal lattice is the binomial, running-averaged") {
  const int m = 20;
  std::vector<std::vector<int>> rows;
  auto net = test::pascal_lattice<2>(m, false, &rows);
  const auto rw = random_walk_exact(net);
  BaseStressOptions<2> o{.d_p = 1.0};
  o.axis = Lateral<2>(0.0);
  const auto p = base_stress_profile(net, rw.boundary_load, o);
  // Mass under the profile: Σ_x value(x) over the 7-particle windows counts each interior
  // load 7 times / 7 -> the whole weight. The shorter windows at the two ends over-count
  // the loads within 3 of an end by up to 19 %: C(20,3)/2^20 = 1e-3 there, so 2e-3.
  double s = 0;
  for (double v : p.value) s += v;
  CHECK(s == doctest::Approx(1.0).epsilon(2e-3));
  // Symmetric about the axis; maximum on it (no dip).
  for (std::size_t k = 0; k < p.value.size(); ++k)
    CHECK(p.value[k] == doctest::Approx(p.value[p.value.size() - 1 - k]).epsilon(1e-12));
  CHECK(p.value[m / 2] == *std::max_element(p.value.begin(), p.value.end()));
}

TEST_CASE("Profiles: ensemble mean and standard error, merging equals adding in one place") {
  const std::vector<double> x{-1, 0, 1};
  EnsembleProfile all(x), left(x), right(x);
  Rng rng(3);
  std::vector<std::vector<double>> data;
  for (int r = 0; r < 30; ++r) {
    std::vector<double> v{rng.normal(), 2 + rng.normal(), r == 4 ? k_no_sample : 5 * rng.normal()};
    data.push_back(v);
    all.add(v);
    (r < 11 ? left : right).add(v);
  }
  left.merge(right);
  for (int k = 0; k < 3; ++k) {
    double s = 0, s2 = 0;
    int n = 0;
    for (const auto& v : data)
      if (std::isfinite(v[k])) {
        s += v[k];
        s2 += v[k] * v[k];
        ++n;
      }
    const double mean = s / n, var = (s2 - n * mean * mean) / (n - 1);
    CHECK(all.count()[k] == static_cast<std::size_t>(n));
    CHECK(all.mean()[k] == doctest::Approx(mean).epsilon(1e-12));
    CHECK(all.standard_error()[k] == doctest::Approx(std::sqrt(var / n)).epsilon(1e-10));
    CHECK(left.mean()[k] == doctest::Approx(all.mean()[k]).epsilon(1e-13));
    CHECK(left.standard_error()[k] == doctest::Approx(all.standard_error()[k]).epsilon(1e-12));
  }
  CHECK(all.count()[2] == 29);
  CHECK(left.realizations() == 30);
  CHECK_THROWS_AS(all.add(std::vector<double>{1, 2}), Error);
}

namespace {
// Synthetic base profile with a dip of relative depth `depth` under the apex:
// σ(x) = exp(-x²/400) (1 - depth exp(-x²/25)), plus noise of sd `noise` per point.
EnsembleProfile synthetic_ensemble(double depth, double noise, int n, std::uint64_t seed) {
  std::vector<double> x;
  for (int k = -30; k <= 30; ++k) x.push_back(k);
  EnsembleProfile e(x);
  Rng rng(seed);
  for (int r = 0; r < n; ++r) {
    std::vector<double> v;
    for (double xi : x) v.push_back(std::exp(-xi * xi / 400) * (1 - depth * std::exp(-xi * xi / 25)) + noise * rng.normal());
    e.add(v);
  }
  return e;
}
}  // namespace

TEST_CASE("Profiles: the central dip is a number with an ensemble uncertainty") {
  // Noise-free dip of the synthetic profile: peak of exp(-x²/400)(1 - 0.3 exp(-x²/25)).
  double peak = 0;
  for (int k = -30; k <= 30; ++k) peak = std::max(peak, std::exp(-k * k / 400.0) * (1 - 0.3 * std::exp(-k * k / 25.0)));
  const double true_dip = (peak - 0.7) / peak;
  const auto d = central_dip(synthetic_ensemble(0.3, 0.05, 200, 1));
  CHECK(d.centre_coord == 0.0);
  CHECK(d.realizations == 200);
  // Within 4 jackknife errors of the truth, and clearly significant.
  CHECK(std::abs(d.dip - true_dip) < 4 * d.standard_error);
  CHECK(d.significance() > 10);
  // The jackknife error matches the spread of the dip over independent ensembles
  // (30 ensembles: the sd of the sd is ~13 %, so a 35 % band is ~3 sigma; over 180
  // ensembles the jackknife measured 15 % conservative, as usual for a maximum).
  double s = 0, s2 = 0, se = 0;
  for (std::uint64_t seed = 10; seed < 40; ++seed) {
    const auto di = central_dip(synthetic_ensemble(0.3, 0.05, 200, seed));
    s += di.dip;
    s2 += di.dip * di.dip;
    se += di.standard_error / 30;
  }
  const double sd = std::sqrt((s2 - s * s / 30) / 29);
  CHECK(se == doctest::Approx(sd).epsilon(0.35));
  // No dip: the maximum is on the axis; the measure is ~0 and not significant.
  const auto none = central_dip(synthetic_ensemble(0.0, 0.05, 200, 2));
  CHECK(none.dip < 3 * none.standard_error + 1e-3);
  CHECK(none.dip >= 0.0);
  EnsembleProfile lean(std::vector<double>{0, 1}, false);
  lean.add(std::vector<double>{1, 2});
  lean.add(std::vector<double>{1, 2});
  CHECK_THROWS_WITH_AS(central_dip(lean), doctest::Contains("keep"), Error);
}

TEST_CASE("Profiles: silo depth bins, mean contact forces and wall loads, DEM and RW") {
  // A column: base at height 0, bulk p_k at height k (k = 1..20, d = 1), contact k between
  // p_{k+1} and p_k with F_n = k + 1 at height k + 0.5; wall particles beside p_3 and p_13
  // hold them with friction 0.5 (up on the grain). Free surface: top of p_20 = 20.5.
  ContactNetwork<2> net;
  add_particle(net, at<2>(0, 0), 0, Role::base);
  for (int k = 1; k <= 20; ++k) add_particle(net, at<2>(0, k), 1.0);
  connect(net, 1, 0, 1.0);
  for (int k = 1; k < 20; ++k) connect(net, k + 1, k, k + 1.0);
  for (int k : {3, 13}) {
    const int w = add_particle(net, at<2>(1, k), 0, Role::wall);
    const int c = connect(net, k, w, 2.0);
    net.contacts[c].ft = Vec2(0, 0.5);
  }
  std::vector<double> rw(net.contacts.size());
  for (std::size_t c = 0; c < rw.size(); ++c) rw[c] = static_cast<double>(c);
  const auto p = silo_profile(net, rw, SiloProfileOptions{.d_p = 1.0});
  CHECK(p.free_surface == doctest::Approx(20.5));
  CHECK(p.total_weight == 20.0);
  REQUIRE(p.depth.size() == 5);  // depths 0 .. 20.5 in bins of 5
  // Contact k (k = 1..19) at depth 20 - k; contact 0 (p_1 on the base) at depth 20, bin 4;
  // the wall contacts 20 (p_3) at depth 17.5, bin 3, and 21 (p_13) at 7.5, bin 1.
  CHECK(p.contacts[0] == 4);
  CHECK(p.mean_fn[0] == doctest::Approx((17 + 18 + 19 + 20) / 4.0 / 20.0));
  CHECK(p.contacts[1] == 6);  // contacts 11..15 and the wall contact at p_13
  CHECK(p.mean_fn[1] == doctest::Approx((12 + 13 + 14 + 15 + 16 + 2) / 6.0 / 20.0));
  CHECK(p.mean_rw[1] == doctest::Approx((11 + 12 + 13 + 14 + 15 + 21) / 6.0 / 20.0));
  CHECK(p.wall_load_dem[1] == doctest::Approx(0.5 / 20.0));
  CHECK(p.wall_load_dem[3] == doctest::Approx(0.5 / 20.0));
  CHECK(p.wall_load_dem[0] == 0.0);
  CHECK(p.wall_load_rw[3] == doctest::Approx(20.0 / 20.0));  // contact index 20 is p_3's wall contact
  CHECK(p.contacts[4] == 1);
  const auto no_rw = silo_profile(net, std::span<const double>{}, SiloProfileOptions{.d_p = 1.0});
  CHECK(no_rw.mean_rw.empty());
}

TEST_CASE("Profiles: the Janssen fit recovers sigma_inf and lambda from noisy data") {
  // σ_∞ = 1.3, λ = 40, depths 2.5 .. 247.5 (50 bins of 5, like a 2D silo), noise sd 0.02.
  Rng rng(17);
  std::vector<double> z, s, e;
  for (int k = 0; k < 50; ++k) {
    z.push_back(2.5 + 5 * k);
    s.push_back(1.3 * (1 - std::exp(-z.back() / 40)) + 0.02 * rng.normal());
    e.push_back(0.02);
  }
  const auto f = fit_janssen(z, s, e);
  CAPTURE(f.sigma_inf);
  CAPTURE(f.lambda);
  CHECK(f.saturation == JanssenSaturation::saturated);
  CHECK(!f.lambda_at_bound);
  // Within 4 standard errors (from the fit's own covariance), which here are ~0.4 % and ~3 %.
  CHECK(std::abs(f.sigma_inf - 1.3) < 4 * f.sigma_inf_error);
  CHECK(std::abs(f.lambda - 40) < 4 * f.lambda_error);
  CHECK(f.sigma_inf_error < 0.02);
  CHECK(f.lambda_error < 3.0);
  CHECK(f.rms_residual == doctest::Approx(0.02).epsilon(0.3));
  // Unweighted gives nearly the same answer.
  const auto u = fit_janssen(z, s);
  CHECK(u.lambda == doctest::Approx(f.lambda).epsilon(1e-6));
}

TEST_CASE("Profiles: the Janssen fit reports data that do not saturate") {
  // Frictionless walls: near-linear growth σ = 0.004 z. The best λ runs to the search
  // bound; the fit says so, and its initial slope is still the growth rate.
  Rng rng(5);
  std::vector<double> z, s;
  for (int k = 0; k < 50; ++k) {
    z.push_back(2.5 + 5 * k);
    s.push_back(0.004 * z.back() + 0.005 * rng.normal());
  }
  const auto f = fit_janssen(z, s);
  CHECK(f.saturation == JanssenSaturation::not_saturating);
  CHECK(f.lambda > f.max_depth);
  CHECK(f.initial_slope == doctest::Approx(0.004).epsilon(0.03));
  // λ = 150 over 250 of depth: curved, but short of saturation.
  std::vector<double> s2;
  for (double zi : z) s2.push_back(1.0 - std::exp(-zi / 150));
  const auto g = fit_janssen(z, s2);
  CHECK(g.saturation == JanssenSaturation::partial);
  CHECK(g.lambda == doctest::Approx(150).epsilon(1e-6));
  CHECK_THROWS_AS(fit_janssen(std::vector<double>{1, 2}, std::vector<double>{1, 2}), Error);
}

TEST_CASE("base stress: the profile reports the lateral origin its coordinates are measured from") {
  // A dump's x is not the profile's coordinate: by default the profile is centred on the
  // bulk's centre of weight, and says where that is (exactly: one particle's position).
  ContactNetwork<2> net;
  for (int k = -5; k <= 5; ++k) test::add_particle<2>(net, test::at<2>(k * 1.0, 0), 0, Role::base);
  test::add_particle<2>(net, test::at<2>(1.25, 1.0), 2.0);
  const std::vector<double> load(net.size(), 1.0);
  BaseStressOptions<2> o;
  o.d_p = 1.0;
  const auto p = base_stress_profile(net, load, o);
  REQUIRE(p.origin.size() == 1);
  CHECK(p.origin[0] == 1.25);
  o.axis = Lateral<2>::Zero();  // LAMMPS x as it is
  CHECK(base_stress_profile(net, load, o).origin[0] == 0.0);
}
