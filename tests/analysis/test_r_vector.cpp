// R vectors (SPEC §6) and the geometric contact detection they are usually fed by.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "grainline/analysis/contact_detection.hpp"
#include "grainline/analysis/r_vector.hpp"

using namespace grainline;
using namespace grainline::analysis;

namespace {

template <int D>
Vec<D> make(double x, double y) {  // (x, "up") in 2D, (x, 0, "up") in 3D
  Vec<D> v = Vec<D>::Zero();
  v[0] = x;
  v[D - 1] = y;
  return v;
}

template <int D>
void add_particle(ContactNetwork<D>& net, const Vec<D>& x, double r, Role role) {
  net.position.push_back(x);
  net.radius.push_back(r);
  net.weight.push_back(1.0);
  net.role.push_back(role);
  net.order.push_back(net.size());
}

}  // namespace

TEST_CASE_TEMPLATE("R: a particle resting on two symmetric supports points straight down", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  // Supports of radius 0.5 at x = -/+0.5, the resting particle of radius 0.5 above them
  // with a small overlap on both. Placed first or last, so that the contact is stored
  // once with the resting particle as `a` (R gets +n_ab) and once as `b` (R gets -n_ab).
  const double h = std::sqrt(1.0 - 0.25) - 1e-3;  // centre height: overlap ~ 1e-3
  for (bool resting_first : {true, false}) {
    CAPTURE(resting_first);
    ContactNetwork<D> net;
    if (resting_first) add_particle<D>(net, make<D>(0, h), 0.5, Role::bulk);
    add_particle<D>(net, make<D>(-0.5, 0), 0.5, Role::base);
    add_particle<D>(net, make<D>(0.5, 0), 0.5, Role::base);
    if (!resting_first) add_particle<D>(net, make<D>(0, h), 0.5, Role::bulk);
    REQUIRE(detect_contacts(net) == 2);  // the supports touch only to round-off: not counted
    const std::size_t top = resting_first ? 0 : 2;
    const auto R = contact_vectors(net);
    // Exact: the two normals are mirror images (x components -s/L and +s/L computed from
    // exactly negated doubles), so the horizontal parts cancel to the bit.
    for (int k = 0; k < D - 1; ++k) CHECK(R.r[top][k] == 0.0);
    // |R| = 2 h / L with L = |x_ab|; 1e-14 relative is a few ulps of the sum of two normals.
    const double L = std::sqrt(0.25 + h * h);
    CHECK(R.r[top].dot(net.gravity_direction) == doctest::Approx(2 * h / L).epsilon(1e-14));
    CHECK(R.counted[top] == 2);
    // The supports see the resting particle above them: nothing counted for them.
    for (std::size_t i = 0; i < 3; ++i)
      if (i != top) CHECK(R.counted[i] == 0);
    CHECK(R.bulk == 1);
    CHECK(R.bulk_unsupported == 0);
    CHECK(R.bulk_zero == 0);
  }
}

TEST_CASE_TEMPLATE("R: a particle with no downward contact has R = 0 and is counted as such", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  // Particle 0 touches particle 1 exactly sideways (same height: n . g = 0, which supports
  // neither, SPEC §6's strict inequality) and particle 2 sits on top of particle 0 (the
  // contact points up for 0). Particle 0 has contacts but none counts.
  ContactNetwork<D> net;
  add_particle<D>(net, make<D>(0, 5), 0.5, Role::bulk);
  add_particle<D>(net, make<D>(0.999, 5), 0.5, Role::bulk);
  add_particle<D>(net, make<D>(0, 5.999), 0.5, Role::bulk);
  REQUIRE(detect_contacts(net) == 2);
  const auto R = contact_vectors(net);
  CHECK(R.r[0].isZero(0.0));
  CHECK(R.counted[0] == 0);
  CHECK(R.r[1].isZero(0.0));
  CHECK(R.counted[1] == 0);
  // Particle 2 rests on 0: R = n_20 = straight down, exactly (the normal is (0, -1)).
  CHECK(R.r[2] == net.gravity_direction);
  CHECK(R.counted[2] == 1);
  CHECK(R.bulk == 3);
  CHECK(R.bulk_unsupported == 2);
  CHECK(R.bulk_zero == 2);
}

TEST_CASE_TEMPLATE("R: plane contacts count for the particle with the stored normal", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  // A floor (normal up) under particle 0 and a side wall at x = 1 (normal -x) touching it:
  // the floor supports it, the wall contact is horizontal and does not count.
  ContactNetwork<D> net;
  add_particle<D>(net, make<D>(0.5, 0.499), 0.5, Role::bulk);
  net.planes.push_back({Vec<D>::Zero(), up<D>(), 0.5, Role::base});
  Vec<D> wall_n = Vec<D>::Zero();
  wall_n[0] = -1;
  net.planes.push_back({make<D>(0.999, 0), wall_n, 0.5, Role::wall});
  REQUIRE(detect_contacts(net) == 2);
  CHECK(net.contacts[0].with_plane());
  CHECK(net.contacts[0].normal == -up<D>());  // from the particle towards the floor
  // overlap = R - distance = 0.5 - 0.499, to the round-off of 0.499 (1e-16)
  CHECK(net.contacts[0].overlap == doctest::Approx(1e-3).epsilon(1e-12));
  const auto R = contact_vectors(net);
  CHECK(R.r[0] == net.gravity_direction);
  CHECK(R.counted[0] == 1);
}

TEST_CASE("R: force and per-contact weights multiply each counted normal") {
  // Two supports with different overlaps under one particle; F_n = k_n overlap from the
  // optional linear law. R_force = k (d1 n1 + d2 n2), recomputed here from the stored
  // normals and overlaps: equal to round-off of two products and a sum (1e-14 relative).
  ContactNetwork<2> net;
  add_particle<2>(net, {0.0, 0.86}, 0.5, Role::bulk);
  add_particle<2>(net, {-0.5, 0.0}, 0.5, Role::base);
  add_particle<2>(net, {0.51, 0.0}, 0.5, Role::base);
  ContactDetection opt;
  opt.normal_stiffness = 1e5;
  REQUIRE(detect_contacts(net, opt) == 2);
  for (const auto& c : net.contacts) CHECK(c.fn == 1e5 * c.overlap);
  const auto F = force_vectors(net);
  Vec2 expect = Vec2::Zero();
  for (const auto& c : net.contacts) expect += 1e5 * c.overlap * c.normal;
  CHECK((F.r[0] - expect).norm() <= 1e-14 * expect.norm());
  CHECK(F.r[0].x() != 0.0);  // unequal overlaps: the force-weighted R leans to one side

  // Weighted by any per-contact value (random-walk lines pass F_c^RW).
  const std::vector<double> w = {2.0, 0.25};
  const auto W = weighted_contact_vectors(net, std::span<const double>(w));
  const Vec2 expect_w = 2.0 * net.contacts[0].normal + 0.25 * net.contacts[1].normal;
  CHECK((W.r[0] - expect_w).norm() <= 1e-15 * expect_w.norm());
  // All-zero weights: R = 0 though the contacts count, reported as bulk_zero only.
  const std::vector<double> zero = {0.0, 0.0};
  const auto Z = weighted_contact_vectors(net, std::span<const double>(zero));
  CHECK(Z.r[0].isZero(0.0));
  CHECK(Z.counted[0] == 2);
  CHECK(Z.bulk_unsupported == 0);
  CHECK(Z.bulk_zero == 1);
  // One weight per contact, or a clear error.
  const std::vector<double> one = {1.0};
  CHECK_THROWS_WITH_AS(weighted_contact_vectors(net, std::span<const double>(one)),
                       doctest::Contains("1 weights given for 2 contacts"), Error);
}

TEST_CASE("Contact detection: tolerance, boundary pairs, Hertz law, and bad options") {
  // Three base spheres in a touching line (overlap 0 to round-off) and one grain pressed
  // into the middle one by 1e-4.
  ContactNetwork<2> net;
  for (int i = 0; i < 3; ++i) add_particle<2>(net, {0.01 * i, 0.0}, 0.005, Role::base);
  add_particle<2>(net, {0.01, 0.0099}, 0.005, Role::bulk);
  ContactDetection opt;
  opt.overlap_tolerance = 1e-12;  // drops the touching base pairs whatever their round-off
  CHECK(detect_contacts(net, opt) == 1);
  CHECK(net.contacts[0].a == 1);
  CHECK(net.contacts[0].b == 3);
  CHECK(net.contacts[0].fn == 0.0);  // no law: forces unknown
  // Base spheres pressed together by 1e-4: those pairs are kept unless excluded.
  net.position[1].x() = 0.0099;
  net.position[2].x() = 0.0198;
  CHECK(detect_contacts(net, opt) == 3);
  opt.boundary_pairs = false;
  CHECK(detect_contacts(net, opt) == 1);
  // Hertz: F = k d sqrt(d R_eff), R_eff = R/2 for equal spheres.
  opt.normal_stiffness = 1e6;
  opt.law = NormalLaw::hertz;
  REQUIRE(detect_contacts(net, opt) == 1);
  const double d = net.contacts[0].overlap;
  CHECK(net.contacts[0].fn == doctest::Approx(1e6 * d * std::sqrt(d * 0.0025)).epsilon(1e-14));
  opt.overlap_tolerance = -1;
  CHECK_THROWS_WITH_AS(detect_contacts(net, opt), doctest::Contains("overlap_tolerance"), Error);
}
