#pragma once
// Arithmetic that reads the same for one contact (double) and for a batch of contacts in
// SIMD lanes (std::experimental::simd). The contact kernel is written once against these
// helpers, so the force on a wall contact (scalar) and on a batch of pair contacts
// (vector) come from the same expression, lane for lane the same bits.
#include <cmath>
#include <experimental/simd>

// The kernel and the batch loop must inline into one body for the compiler to keep the
// lanes in registers; GCC's heuristics otherwise leave a call per batch.
#if defined(__GNUC__)
#define GRAINLINE_INLINE inline __attribute__((always_inline))
#else
#define GRAINLINE_INLINE inline
#endif

namespace grainline::lanes {

namespace stdx = std::experimental;

/// The batch width of the build: 2 doubles with baseline x86-64 (SSE2), 4 with AVX2,
/// 8 with AVX-512 (-march=native).
using Batch = stdx::native_simd<double>;
inline constexpr int k_width = static_cast<int>(Batch::size());


GRAINLINE_INLINE double sqrt(double x) { return std::sqrt(x); }
GRAINLINE_INLINE double abs(double x) { return std::abs(x); }
GRAINLINE_INLINE double select(bool m, double a, double b) { return m ? a : b; }
GRAINLINE_INLINE bool any(bool m) { return m; }
GRAINLINE_INLINE double min(double a, double b) { return b < a ? b : a; }

template <class Abi>
GRAINLINE_INLINE stdx::simd<double, Abi> sqrt(const stdx::simd<double, Abi>& x) {
  return stdx::sqrt(x);
}
template <class Abi>
GRAINLINE_INLINE stdx::simd<double, Abi> abs(const stdx::simd<double, Abi>& x) {
  return stdx::abs(x);
}
template <class Abi>
GRAINLINE_INLINE stdx::simd<double, Abi> select(const stdx::simd_mask<double, Abi>& m, const stdx::simd<double, Abi>& a,
                               const stdx::simd<double, Abi>& b) {
  auto r = b;
  stdx::where(m, r) = a;
  return r;
}
template <class Abi>
GRAINLINE_INLINE stdx::simd<double, Abi> min(const stdx::simd<double, Abi>& a, const stdx::simd<double, Abi>& b) {
  return stdx::min(a, b);
}
template <class Abi>
GRAINLINE_INLINE bool any(const stdx::simd_mask<double, Abi>& m) {
  return stdx::any_of(m);
}

}  // namespace grainline::lanes
