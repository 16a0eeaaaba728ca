// The drift pass's per-particle bookkeeping (engine/drift_bookkeeping.hpp): the skin
// check, the weights and the pair loop's records. A whole run at once (two 2D particles a
// turn with AVX2) against one particle at a time (the scalar code): every output equal
// bit for bit (tolerance zero: the vector code must do the same operations), on runs of
// odd and even length, with fixed particles (no weight), one particle past its allowance,
// and a non-finite position (which must count as past, so that the rebuild stops on it).
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "grainline/core/rng.hpp"
#include "grainline/engine/drift_bookkeeping.hpp"

using namespace grainline;

namespace {

template <int D>
struct Scene {
  std::vector<Vec<D>> x, xb, v, f;
  std::vector<Spin<D>> w, tq;
  std::vector<double> lim, m, im, r;
  std::vector<engine::Where<D>> where;
  std::vector<engine::Motion<D>> motion;

  explicit Scene(std::size_t n) {
    Rng rng(11);
    for (std::size_t i = 0; i < n; ++i) {
      Vec<D> a, b, c;
      for (int k = 0; k < D; ++k) {
        a[k] = rng.uniform();
        b[k] = a[k] + 1e-4 * (rng.uniform() - 0.5);
        c[k] = rng.uniform() - 0.5;
      }
      x.push_back(a);
      xb.push_back(b);
      v.push_back(c);
      f.push_back(Vec<D>::Constant(7.0));  // stale values, to be overwritten
      if constexpr (D == 2) w.push_back(rng.uniform() - 0.5);
      else w.push_back(Vec3(rng.uniform(), rng.uniform(), rng.uniform()));
      tq.push_back(w.back());  // a stale torque, to be reset
      lim.push_back(1e-8);  // (1e-4)^2: every particle within it
      r.push_back(0.004 + 0.002 * rng.uniform());
      m.push_back(1e-3 * (1 + rng.uniform()));
      im.push_back(i % 5 == 3 ? 0.0 : 1.0 / m.back());  // every fifth one fixed
    }
    where.resize(n);
    motion.resize(n);
  }
  engine::DriftBookkeeping<D> hook() {
    Vec<D> g = Vec<D>::Zero();
    g[D - 1] = -9.81;
    g[0] = 0.3;
    return {x.data(), xb.data(), lim.data(), f.data(), tq.data(), m.data(), im.data(),
            v.data(), w.data(),  r.data(),  where.data(), motion.data(), g};
  }
};

template <int D>
void check_same(const Scene<D>& a, const Scene<D>& b) {
  CHECK(a.f == b.f);
  CHECK(a.tq == b.tq);
  bool records = true;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    records = records && a.where[i].x == b.where[i].x && a.where[i].r == b.where[i].r &&
              a.motion[i].v == b.motion[i].v && a.motion[i].rw == b.motion[i].rw;
  CHECK(records);
}

}  // namespace

TEST_CASE_TEMPLATE("drift bookkeeping: a whole run gives the bits of one particle at a time", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  for (std::size_t n : {1u, 2u, 7u, 64u, 101u}) {
    CAPTURE(n);
    Scene<D> whole(n), single(n);
    auto hw = whole.hook();
    hw.run(0, n);
    auto hs = single.hook();
    for (std::size_t i = 0; i < n; ++i) hs(i);
    check_same(whole, single);
    CHECK(!hw.past);
    CHECK(!hs.past);
    // What it computed, from first principles: weights (none for a fixed particle), zero
    // torque, records that copy x, r, v and r w.
    for (std::size_t i = 0; i < n; ++i) {
      const Vec<D> weight = whole.im[i] != 0.0 ? Vec<D>(whole.m[i] * hw.g) : Vec<D>::Zero();
      CHECK(whole.f[i] == weight);
      if (whole.im[i] == 0.0) CHECK(!std::signbit(whole.f[i][D - 1]));  // +0, as a still particle's reset
      CHECK(DimTraits<D>::spin_norm2(whole.tq[i]) == 0.0);
      CHECK(whole.where[i].x == whole.x[i]);
      CHECK(whole.motion[i].rw == whole.r[i] * whole.w[i]);
    }
  }
}

TEST_CASE_TEMPLATE("drift bookkeeping: a particle past its allowance, or at a non-finite position, asks for a rebuild",
                   T, std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  for (std::size_t k : {0u, 5u, 8u}) {  // the first lane, the second lane, the scalar tail
    for (bool nan : {false, true}) {
      CAPTURE(k);
      CAPTURE(nan);
      Scene<D> s(9);
      if (nan) s.x[k][0] = std::numeric_limits<double>::quiet_NaN();
      else s.x[k][D - 1] = s.xb[k][D - 1] + 2e-4;  // (2e-4)^2 > 1e-8
      auto h = s.hook();
      h.run(0, 9);
      CHECK(h.past);
      Scene<D> t(9);
      auto ht = t.hook();
      ht.run(0, 9);
      CHECK(!ht.past);
    }
  }
}

TEST_CASE("drift bookkeeping: in 3D, with the pair pass's rows given, the reset goes to the rows and nothing else changes") {
  // The rows (engine/records.hpp) must hold exactly what f and torque would: the weight,
  // +0 for a fixed particle, zero torque, zero spare lanes; f and torque are left alone
  // (the pass writes them from the rows), the records and the skin check as without rows.
  const std::size_t n = 9;
  Scene<3> with(n), without(n);
  std::vector<engine::Accumulator> rows(n);
  for (auto& r : rows) r = {{5, 5, 5, 5}, {5, 5, 5, 5}};  // stale values, to be overwritten
  auto hw = with.hook();
  hw.rows = rows.data();
  hw.run(0, n - 1);
  hw.reset_still(n - 1);
  auto ho = without.hook();
  ho.run(0, n - 1);
  ho.reset_still(n - 1);
  CHECK(with.f == Scene<3>(n).f);  // untouched
  CHECK(with.tq == Scene<3>(n).tq);
  bool same = true;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = rows[i];
    for (int a = 0; a < 3; ++a) same = same && r.f[a] == without.f[i][a] && !std::signbit(r.t[a]) && r.t[a] == 0.0;
    same = same && r.f[3] == 0.0 && r.t[3] == 0.0 && with.where[i].x == without.where[i].x &&
           with.motion[i].rw == without.motion[i].rw;
  }
  CHECK(same);
  CHECK(hw.past == ho.past);
}
