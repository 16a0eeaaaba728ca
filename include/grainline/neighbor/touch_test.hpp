#pragma once
// The contact test of candidate pairs, four pairs per step: |x_i - x_j - s|^2 < (r_i + r_j)^2
// with the four records transposed into x, y, (z,) r rows. Same operations in the same
// order as the one-pair test, so the same answer bit for bit; it only saves instructions
// (about a third of those of the test in 3D; the contact search is IPC-bound).
#include <cstdint>
#include <cstring>

#if defined(__GNUC__) && ((defined(__clang__) && __clang_major__ >= 10) || (!defined(__clang__) && __GNUC__ >= 12))
#define GRAINLINE_HAS_TOUCH4 1
#else
#define GRAINLINE_HAS_TOUCH4 0
#endif

namespace grainline::neighbor {

#if GRAINLINE_HAS_TOUCH4
/// A particle record of 4 doubles: x (D of them), then the radius (and in 2D one unused).
using Rec4 = double __attribute__((vector_size(32)));

// (Out-parameters, not return values: a 32-byte vector returned by value changes the
// ABI between SSE2 and AVX builds, and GCC warns.)
inline void load_rec4(Rec4& v, const void* p) { std::memcpy(&v, p, sizeof v); }

/// The sign pattern that turns the radius lane of particle i's record into -r_i, so that
/// rec_i * sign - rec_j puts -(r_i + r_j) in that lane (exactly: negation is exact).
template <int D>
inline void radius_sign(Rec4& s) {
  s = Rec4{1.0, 1.0, 1.0, 1.0};
  s[D] = -1.0;
}

/// Bit k set when pair k touches; d[k] = rec_i * radius_sign - rec_j - shift (shift with
/// 0 in the radius lane), i.e. (dx, dy, [dz,] -(r_i + r_j)).
template <int D>
inline unsigned touching4(const Rec4 d[4]) {
  const Rec4 t0 = __builtin_shufflevector(d[0], d[1], 0, 4, 2, 6);
  const Rec4 t1 = __builtin_shufflevector(d[0], d[1], 1, 5, 3, 7);
  const Rec4 t2 = __builtin_shufflevector(d[2], d[3], 0, 4, 2, 6);
  const Rec4 t3 = __builtin_shufflevector(d[2], d[3], 1, 5, 3, 7);
  const Rec4 x = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  const Rec4 y = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  const Rec4 z = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  Rec4 rsq, r;
  if constexpr (D == 2) {
    rsq = x * x + y * y;
    r = z;
  } else {
    rsq = x * x + y * y + z * z;
    r = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
  }
  const auto m = rsq < r * r;
  return static_cast<unsigned>((m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8));
}
#endif

}  // namespace grainline::neighbor
