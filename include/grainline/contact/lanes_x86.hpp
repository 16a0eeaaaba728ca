#pragma once
// Loading a batch of four contacts into SIMD lanes, for the AVX build (4 doubles a lane
// vector). A contact's data sits in per-particle and per-pair records (position and
// radius, velocity and spin, coefficients, history); element by element that gather is
// about two thirds of a contact's instructions. Here each record is read as whole vectors
// and four contacts' rows are turned into lanes by 4 x 4 transposes. Only loads, shuffles
// and the same additions and subtractions as the element-wise gather: the same bits.
#if defined(__AVX__)
#include <immintrin.h>

#include "grainline/contact/lanes.hpp"

namespace grainline::lanes::x86 {

inline constexpr bool k_enabled = true;

/// Rows a, b, c, d (four doubles each) become columns: a = (a0 b0 c0 d0), b = (a1 ...), ...
GRAINLINE_INLINE void transpose4(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b);  // a0 b0 a2 b2
  const __m256d t1 = _mm256_unpackhi_pd(a, b);  // a1 b1 a3 b3
  const __m256d t2 = _mm256_unpacklo_pd(c, d);  // c0 d0 c2 d2
  const __m256d t3 = _mm256_unpackhi_pd(c, d);  // c1 d1 c3 d3
  a = _mm256_permute2f128_pd(t0, t2, 0x20);
  b = _mm256_permute2f128_pd(t1, t3, 0x20);
  c = _mm256_permute2f128_pd(t0, t2, 0x31);
  d = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// Two doubles of four rows (pairs p0 .. p3, as __m128d) as two columns.
GRAINLINE_INLINE void columns2(__m128d p0, __m128d p1, __m128d p2, __m128d p3, __m256d& c0, __m256d& c1) {
  const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1);  // p0 | p2
  const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);  // p1 | p3
  c0 = _mm256_unpacklo_pd(a, b);
  c1 = _mm256_unpackhi_pd(a, b);
}

/// The first two doubles at each of four addresses, as two columns.
GRAINLINE_INLINE void load_columns2(const double* p0, const double* p1, const double* p2, const double* p3,
                                    __m256d& c0, __m256d& c1) {
  columns2(_mm_loadu_pd(p0), _mm_loadu_pd(p1), _mm_loadu_pd(p2), _mm_loadu_pd(p3), c0, c1);
}

/// One double at each of four addresses, as one column.
GRAINLINE_INLINE __m256d load_column1(const double* p0, const double* p1, const double* p2, const double* p3) {
  const __m128d lo = _mm_loadh_pd(_mm_load_sd(p0), p1);
  const __m128d hi = _mm_loadh_pd(_mm_load_sd(p2), p3);
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1);
}

/// Three doubles at p: += (add3), -= (sub3) or = (store3) the first three lanes of v.
GRAINLINE_INLINE void add3(double* p, __m256d v) {
  _mm_storeu_pd(p, _mm_add_pd(_mm_loadu_pd(p), _mm256_castpd256_pd128(v)));
  _mm_store_sd(p + 2, _mm_add_sd(_mm_load_sd(p + 2), _mm256_extractf128_pd(v, 1)));
}
GRAINLINE_INLINE void sub3(double* p, __m256d v) {
  _mm_storeu_pd(p, _mm_sub_pd(_mm_loadu_pd(p), _mm256_castpd256_pd128(v)));
  _mm_store_sd(p + 2, _mm_sub_sd(_mm_load_sd(p + 2), _mm256_extractf128_pd(v, 1)));
}
GRAINLINE_INLINE void store3(double* p, __m256d v) {
  _mm_storeu_pd(p, _mm256_castpd256_pd128(v));
  _mm_store_sd(p + 2, _mm256_extractf128_pd(v, 1));
}
/// Three doubles at p as (p0, p1, p2, 0).
GRAINLINE_INLINE __m256d load3(const double* p) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p)), _mm_load_sd(p + 2), 1);
}

/// Two columns (x0 x1 x2 x3), (y0 y1 y2 y3) as four rows (x_l, y_l).
GRAINLINE_INLINE void rows2(__m256d x, __m256d y, __m128d (&r)[4]) {
  const __m256d u0 = _mm256_unpacklo_pd(x, y);  // x0 y0 | x2 y2
  const __m256d u1 = _mm256_unpackhi_pd(x, y);  // x1 y1 | x3 y3
  r[0] = _mm256_castpd256_pd128(u0);
  r[1] = _mm256_castpd256_pd128(u1);
  r[2] = _mm256_extractf128_pd(u0, 1);
  r[3] = _mm256_extractf128_pd(u1, 1);
}

}  // namespace grainline::lanes::x86
#else
namespace grainline::lanes::x86 {
inline constexpr bool k_enabled = false;
}
#endif
