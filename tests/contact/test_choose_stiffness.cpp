// contact::choose_stiffness: the softest set within a tolerance (docs/speed-accuracy.md, study 3).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include "grainline/contact/choose_stiffness.hpp"
#include "grainline/core/constants.hpp"
#include "../support/errors.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const double k_m = sphere_mass(0.005, 2500);

// Deviations shaped like the stiffness study's: the softer the set, the further it moves.
std::vector<StiffnessOption> paper_sets() {
  return {hooke_option("k_n = 1e4", ContactParams::paper_soft(), k_m, 0.08),
          hooke_option("k_n = 1e5", ContactParams::paper_default(), k_m, 0.03),
          hooke_option("k_n = 1e6", ContactParams::paper_stiff(), k_m, 0.0)};
}

using grainline::test::error_of;
}  // namespace

TEST_CASE("choose_stiffness: picks the softest set within the tolerance, and a tolerance equal to a deviation admits it") {
  const auto sets = paper_sets();
  CHECK(choose_stiffness(sets, 0.1).name == "k_n = 1e4");
  CHECK(choose_stiffness(sets, 0.08).name == "k_n = 1e4");  // <= tolerance qualifies
  CHECK(choose_stiffness(sets, 0.05).name == "k_n = 1e5");
  CHECK(choose_stiffness(sets, 0.0).name == "k_n = 1e6");
  // The order of the list does not matter: softness comes from the collision time.
  const std::vector<StiffnessOption> reversed(sets.rbegin(), sets.rend());
  CHECK(choose_stiffness(reversed, 0.05).name == "k_n = 1e5");
}

TEST_CASE("choose_stiffness: monotone in the tolerance, also when deviations are not ordered by stiffness") {
  // Measured deviations are noisy: here the middle set happens to deviate most. A larger
  // tolerance must never return a stiffer set (shorter collision time); checked on a sweep
  // of tolerances from 0 to 0.2 in steps of 0.001 (finer than the deviations' spacing).
  auto sets = paper_sets();
  sets[1].deviation = 0.12;
  double previous_tc = 0;
  for (int k = 0; k <= 200; ++k) {
    const double tol = 0.001 * k;
    const auto& c = choose_stiffness(sets, tol);
    CHECK(c.deviation <= tol);
    CHECK(c.collision_time >= previous_tc);
    previous_tc = c.collision_time;
  }
  CHECK(choose_stiffness(sets, 0.1).name == "k_n = 1e4");   // skips the noisy middle set
  CHECK(choose_stiffness(sets, 0.05).name == "k_n = 1e6");
}

TEST_CASE("choose_stiffness: no qualifying set, no sets, or bad numbers are errors that say what to do") {
  auto sets = paper_sets();
  for (auto& s : sets) s.deviation += 0.01;  // even the stiffest deviates (e.g. from another reference)
  const auto msg = error_of([&] { (void)choose_stiffness(sets, 0.005); });
  CHECK(msg.find("no set is within the tolerance 0.005") != std::string::npos);
  CHECK(msg.find("closest is 'k_n = 1e6' at 0.01") != std::string::npos);
  CHECK(msg.find("raise the tolerance") != std::string::npos);
  CHECK(error_of([] { (void)choose_stiffness({}, 0.1); }).find("no candidate") != std::string::npos);
  CHECK(error_of([&] { (void)choose_stiffness(sets, -1.0); }).find("tolerance -1") != std::string::npos);
  sets[0].deviation = std::nan("");
  CHECK(error_of([&] { (void)choose_stiffness(sets, 0.1); }).find("measure it first") != std::string::npos);
}

TEST_CASE("paired_bound: (|delta| + 2 SE) / tolerance, 1 at the edge of the tolerance, and bad input is an error") {
  CHECK(paired_bound(-0.3, 0.1, 0.5) == doctest::Approx(1.0).epsilon(1e-12));  // bounded exactly at tolerance
  CHECK(paired_bound(0.3, 0.1, 0.5) == doctest::Approx(1.0).epsilon(1e-12));   // the sign does not matter
  CHECK(paired_bound(0.0, 0.0, 0.05) == 0.0);
  CHECK(paired_bound(0.04, 0.009, 0.05) == doctest::Approx(1.16).epsilon(1e-12));
  CHECK(error_of([] { (void)paired_bound(0.1, -0.01, 0.5); }).find("SE -0.01") != std::string::npos);
  CHECK(error_of([] { (void)paired_bound(0.1, 0.01, 0.0); }).find("tolerance 0") != std::string::npos);
  CHECK(error_of([] { (void)paired_bound(std::nan(""), 0.01, 0.5); }).find("must be finite") != std::string::npos);
}

TEST_CASE("choose_stiffness on paired bounds: the softest set whose every observable is bounded within tol x its tolerance") {
  // Each set's deviation is the largest paired bound over its observables (the docs' input);
  // one observable beyond its tolerance is enough to exclude a set at a tolerance of 1.
  struct Obs {
    double delta, se, tol;
  };
  auto worst = [](std::initializer_list<Obs> obs) {
    double w = 0;
    for (const auto& o : obs) w = std::max(w, paired_bound(o.delta, o.se, o.tol));
    return w;
  };
  std::vector<StiffnessOption> sets{
      hooke_option("1e4", ContactParams::paper_soft(), k_m, worst({{-1.5, 0.3, 0.5}, {0.001, 0.001, 0.005}})),  // 4.2
      hooke_option("1e5", ContactParams::paper_default(), k_m, worst({{0.1, 0.1, 0.5}, {0.02, 0.01, 0.05}})),   // 0.8
      hooke_option("1e6", ContactParams::paper_stiff(), k_m, 0.0)};
  CHECK(sets[0].deviation == doctest::Approx(4.2).epsilon(1e-12));
  CHECK(sets[1].deviation == doctest::Approx(0.8).epsilon(1e-12));
  CHECK(choose_stiffness(sets, 0.5).name == "1e6");
  CHECK(choose_stiffness(sets, 1.0).name == "1e5");
  CHECK(choose_stiffness(sets, 4.2).name == "1e4");
  // Against a brute-force reading of the contract on a sweep of tolerances: the pick is
  // within the tolerance and no softer set is.
  for (int k = 0; k <= 100; ++k) {
    const double tol = 0.05 * k;
    const auto& c = choose_stiffness(sets, tol);
    CHECK(c.deviation <= tol);
    for (const auto& o : sets)
      if (o.collision_time > c.collision_time) CHECK(o.deviation > tol);
  }
}
