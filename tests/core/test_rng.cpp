#include <doctest/doctest.h>

#include <cmath>

#include "grainline/core/rng.hpp"

using grainline::Rng;

TEST_CASE("Rng: same seed gives the same stream, different streams differ") {
  Rng a(42), b(42), c = Rng::stream(42, 1), d = Rng::stream(42, 2);
  for (int i = 0; i < 1000; ++i) CHECK(a.next() == b.next());
  int same = 0;
  for (int i = 0; i < 1000; ++i) same += (c.next() == d.next());
  CHECK(same == 0);
}

TEST_CASE("Rng: saved state resumes the stream exactly") {
  Rng a(7);
  for (int i = 0; i < 10; ++i) a.next();
  Rng b(0);
  b.set_state(a.state());
  for (int i = 0; i < 100; ++i) CHECK(a.uniform() == b.uniform());
}

TEST_CASE("Rng: uniform() has mean 1/2 and variance 1/12 within 5 standard errors") {
  // n = 1e6 samples: the standard error of the mean is sqrt(1/12/n) = 2.9e-4.
  Rng r(123);
  const int n = 1000000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    s += u;
    s2 += u * u;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  CHECK(std::abs(mean - 0.5) < 5 * std::sqrt(1.0 / 12 / n));
  CHECK(std::abs(var - 1.0 / 12) < 5e-4);  // sd of the variance estimate ~ 7.5e-5 / ... (1/sqrt(180 n))
}

TEST_CASE("Rng: below(n) is uniform over 0..n-1 (chi-square, 10 bins)") {
  Rng r(99);
  int counts[10] = {};
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const auto k = r.below(10);
    REQUIRE(k < 10);
    ++counts[k];
  }
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / 10.0) * (c - n / 10.0) / (n / 10.0);
  CHECK(chi2 < 27.9);  // 99.9 % quantile of chi-square with 9 degrees of freedom
}
