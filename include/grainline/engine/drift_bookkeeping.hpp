#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// What the drift pass does for each particle once it has moved (the stepper calls it
// after the drift, integrate::for_each_in): the skin check against the particle's
// allowance, the reset of its force to its weight and of its torque for the coming
// evaluation, and the refresh of the two records the pair loop reads (engine/records.hpp).
// In a 2D pour the particle passes were a third of all instructions, this one the larger
// part; with AVX2, 2D particles are done two at a time: the same operations on the same
// values, so the same bits (the records' padding aside, which nothing reads). In 3D, when
// the coming pass adds into Accumulator rows (engine/records.hpp), the reset goes to the
// rows instead of the force and torque arrays (the pass copies the rows to them).
#include <cstddef>

#include "grainline/core/vec.hpp"
#include "grainline/engine/records.hpp"
#include "grainline/particles/particle_set.hpp"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace grainline::engine {

/// The force a particle starts an evaluation with: its weight m g, or +0 when fixed
/// (1/m = 0: the bits of a still particle's reset).
template <int D>
inline Vec<D> weight(double m, double inv_m, const Vec<D>& g) {
  return inv_m != 0.0 ? Vec<D>(m * g) : Vec<D>::Zero();
}

template <int D>
struct DriftBookkeeping {
  const Vec<D>* x;
  const Vec<D>* x_build;     // positions at the last rebuild
  const double* allowance2;  // squared distance each may move before a rebuild
  Vec<D>* f;
  Spin<D>* torque;
  const double* mass;
  const double* inv_mass;    // 0: fixed, no weight
  const Vec<D>* v;
  const Spin<D>* w;
  const double* radius;
  Where<D>* where;
  Motion<D>* motion;
  Vec<D> g;
  Accumulator* rows = nullptr;  // 3D, non-null: the reset goes here, not to f and torque
  bool past = false;  // some particle moved past its allowance: rebuild

  void operator()(std::size_t i) { run(i, i + 1); }

  /// Particles b .. e-1 (for_each_in calls this for a whole run).
  void run(std::size_t b, std::size_t e) {
    if (D == 3 && rows) run_as<D == 3>(b, e);
    else run_as<false>(b, e);
  }

  /// The reset of a particle that does not move (still: no weight, no torque).
  void reset_still(std::size_t i) {
    if (D == 3 && rows) {
      rows[i] = {};
    } else {
      f[i] = Vec<D>::Zero();
      torque[i] = DimTraits<D>::zero_spin();
    }
  }

 private:
  template <bool Rows>
  void run_as(std::size_t b, std::size_t e) {
#if defined(__AVX2__)
    if constexpr (D == 2) b = run_pairs_avx2(b, e);
#endif
    // Through restrict locals: through the members the compiler reloads every pointer
    // after each store.
    const Vec<D>* __restrict xs = x;
    const Vec<D>* __restrict xb = x_build;
    const double* __restrict lim = allowance2;
    Vec<D>* __restrict fs = f;
    Spin<D>* __restrict tq = torque;
    const double* __restrict m = mass;
    const double* __restrict im = inv_mass;
    const Vec<D>* __restrict vs = v;
    const Spin<D>* __restrict ws = w;
    const double* __restrict rad = radius;
    Where<D>* __restrict pk = where;
    Motion<D>* __restrict mo = motion;
    [[maybe_unused]] Accumulator* __restrict ro = rows;
    bool moved = false;
    for (std::size_t i = b; i < e; ++i) {
      moved |= !((xs[i] - xb[i]).squaredNorm() <= lim[i]);
      if constexpr (Rows) {
        const Vec<D> wt = weight<D>(m[i], im[i], g);
        ro[i] = {{wt[0], wt[1], wt[2], 0.0}, {0.0, 0.0, 0.0, 0.0}};
      } else {
        fs[i] = weight<D>(m[i], im[i], g);
        tq[i] = DimTraits<D>::zero_spin();
      }
      pk[i] = {xs[i], rad[i]};
      mo[i] = {vs[i], rad[i] * ws[i]};
    }
    past |= moved;
  }

#if defined(__AVX2__)
  // Two particles a turn; returns where the scalar tail starts. Lane order (x_i, y_i,
  // x_j, y_j) for the vectors, (i, j) for the scalars.
  std::size_t run_pairs_avx2(std::size_t b, std::size_t e) {
    // (a Vec2 is two contiguous doubles)
    const double* __restrict xs = reinterpret_cast<const double*>(x);
    const double* __restrict xb = reinterpret_cast<const double*>(x_build);
    const double* __restrict vs = reinterpret_cast<const double*>(v);
    double* __restrict fs = reinterpret_cast<double*>(f);
    const double* __restrict lim = allowance2;
    const double* __restrict m = mass;
    const double* __restrict im = inv_mass;
    const double* __restrict rad = radius;
    const double* __restrict ws = w;
    double* __restrict tq = torque;
    Where<D>* __restrict pk = where;
    Motion<D>* __restrict mo = motion;
    const __m256d G = _mm256_setr_pd(g[0], g[1], g[0], g[1]);
    const __m128d zero = _mm_setzero_pd();
    __m128d moved = zero;  // lanes set where !(d^2 <= allowance^2)
    std::size_t i = b;
    for (; i + 2 <= e; i += 2) {
      const __m256d X = _mm256_loadu_pd(xs + 2 * i);
      __m256d d = _mm256_sub_pd(X, _mm256_loadu_pd(xb + 2 * i));
      d = _mm256_mul_pd(d, d);
      // (dx^2 + dy^2) of i and of j: the sum in the order squaredNorm() adds them.
      const __m256d s = _mm256_hadd_pd(d, d);
      const __m128d d2 = _mm_unpacklo_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
      moved = _mm_or_pd(moved, _mm_cmp_pd(d2, _mm_loadu_pd(lim + i), _CMP_NLE_UQ));
      // weight: m g, or +0 for a fixed particle (the bits of a still one's reset)
      const __m256d M = _mm256_permute4x64_pd(_mm256_castpd128_pd256(_mm_loadu_pd(m + i)), 0b01010000);
      const __m128d mobile = _mm_cmp_pd(_mm_loadu_pd(im + i), zero, _CMP_NEQ_UQ);
      const __m256d mask = _mm256_permute4x64_pd(_mm256_castpd128_pd256(mobile), 0b01010000);
      _mm256_storeu_pd(fs + 2 * i, _mm256_and_pd(_mm256_mul_pd(M, G), mask));
      _mm_storeu_pd(tq + i, zero);
      // the records: (x, r) and (v, r w)
      const __m128d R = _mm_loadu_pd(rad + i);
      const __m256d RZ = _mm256_setr_m128d(_mm_unpacklo_pd(R, zero), _mm_unpackhi_pd(R, zero));
      _mm256_store_pd(pk[i].x.data(), _mm256_permute2f128_pd(X, RZ, 0x20));
      _mm256_store_pd(pk[i + 1].x.data(), _mm256_permute2f128_pd(X, RZ, 0x31));
      const __m128d RW = _mm_mul_pd(R, _mm_loadu_pd(ws + i));
      _mm_storeu_pd(mo[i].v.data(), _mm_loadu_pd(vs + 2 * i));
      _mm_store_sd(&mo[i].rw, RW);
      _mm_storeu_pd(mo[i + 1].v.data(), _mm_loadu_pd(vs + 2 * i + 2));
      _mm_storeh_pd(&mo[i + 1].rw, RW);
    }
    past |= _mm_movemask_pd(moved) != 0;
    return i;
  }
#endif
};

}  // namespace grainline::engine
