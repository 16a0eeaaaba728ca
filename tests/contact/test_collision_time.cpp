// Closed forms of SPEC §3 (collision time, restitution, damping for a restitution).
#include <doctest/doctest.h>

#include <cmath>

#include "grainline/contact/collision_time.hpp"
#include "grainline/contact/spring_dashpot.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const double k_m = sphere_mass(0.005, 2500);  // a d_p particle, 1.309e-3 kg
}

TEST_CASE("collision_time: the paper's three parameter sets give SPEC's t_coll and e = 0.70") {
  // SPEC §3 writes t_coll with 2 k_n / m, i.e. two equal particles (m_eff = m/2); its table
  // quotes 4 significant digits, hence the 1e-3 relative tolerance.
  CHECK(k_m == doctest::Approx(1.309e-3).epsilon(1e-3));
  struct Row { ContactParams p; double tc; };
  const Row rows[] = {{ContactParams::paper_default(), 2.557e-4},
                      {ContactParams::paper_soft(), 8.09e-4},
                      {ContactParams::paper_stiff(), 8.09e-5}};
  for (const auto& r : rows) {
    const double tc = hooke_collision_time(r.p.kn, r.p.gamma_n, 0.5 * k_m);
    CHECK(tc == doctest::Approx(r.tc).epsilon(1e-3));
    CHECK(hooke_restitution(r.p.kn, r.p.gamma_n, 0.5 * k_m) == doctest::Approx(0.70).epsilon(0.01));
  }
}

TEST_CASE("collision_time: a fixed partner (LAMMPS fix freeze) has m_eff = m: t_c = 3.640e-4 s, e = 0.6063") {
  // Values observed with LAMMPS on this machine (SPEC §3a), 4 digits.
  const auto p = ContactParams::paper_default();
  CHECK(hooke_collision_time(p.kn, p.gamma_n, k_m) == doctest::Approx(3.640e-4).epsilon(3e-4));
  CHECK(hooke_restitution(p.kn, p.gamma_n, k_m) == doctest::Approx(0.6063).epsilon(3e-4));
}

TEST_CASE("collision_time: gamma from a restitution inverts e(gamma) to rounding") {
  for (double e : {0.1, 0.5, 0.7, 0.95, 1.0})
    for (double meff : {1e-4, 6.5e-4, 1e-2}) {
      const double g = hooke_gamma_for_restitution(e, 1e5, meff);
      CHECK(hooke_restitution(1e5, g, meff) == doctest::Approx(e).epsilon(1e-12));
    }
  CHECK_THROWS_AS(hooke_gamma_for_restitution(0.0, 1e5, 1e-3), grainline::Error);
  CHECK_THROWS_AS(hooke_gamma_for_restitution(1.5, 1e5, 1e-3), grainline::Error);
}

TEST_CASE("collision_time: overdamped contact has infinite t_c and e = 0") {
  CHECK(std::isinf(hooke_collision_time(1e5, 1e6, 1e-3)));
  CHECK(hooke_restitution(1e5, 1e6, 1e-3) == 0.0);
}

TEST_CASE("collision_time: Hertz contact time scales as v^(-1/5) and matches the closed form") {
  // t_c = 2.9432 (5 m / (4 K))^(2/5) v^(-1/5): check the exponent on two speeds to rounding.
  const double t1 = hertz_collision_time(1e6, 0.0025, 6.5e-4, 1.0);
  const double t2 = hertz_collision_time(1e6, 0.0025, 6.5e-4, 32.0);
  CHECK(t1 / t2 == doctest::Approx(2.0).epsilon(1e-12));
  const double K = 1e6 * std::sqrt(0.0025);
  CHECK(t1 == doctest::Approx(2.9432 * std::pow(1.25 * 6.5e-4 / K, 0.4)).epsilon(1e-12));
}

TEST_CASE("collision_time: Verlet limit is 2/omega, and the law's stiffness counts the rotating tangential mode") {
  CHECK(verlet_critical_dt(4.0, 1.0) == doctest::Approx(1.0));
  ContactParams p = ContactParams::paper_default();
  HookeHistory law(p);
  CHECK(law.stiffness(1e-3, 0.0025, 1.0) == doctest::Approx(p.kn));  // 3.5 * 2/7 k_n = k_n
  p.kt = p.kn;  // a stiffer tangential spring makes the tangential mode the fastest
  HookeHistory stiff_t(p);
  CHECK(stiff_t.stiffness(1e-3, 0.0025, 1.0) == doctest::Approx(3.5 * p.kn));
}

TEST_CASE("ContactParams: invalid parameters are refused with a message naming them") {
  ContactParams p = ContactParams::paper_default();
  p.kn = -1;
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("k_n"), grainline::Error);
  p = ContactParams::paper_default();
  p.mu = 0.5;
  p.kt = 0;
  CHECK_THROWS_WITH_AS(p.validate(), doctest::Contains("tangential spring"), grainline::Error);
  p = ContactParams::paper_default();
  p.restitution = 0.7;
  CHECK_THROWS_WITH_AS(HertzHistory{p}, doctest::Contains("linear spring only"), grainline::Error);
}
