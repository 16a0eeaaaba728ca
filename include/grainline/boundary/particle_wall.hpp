#pragma once
// Rough walls and bases made of fixed particles of diameter d_p (paper Supp. Note 1):
// a close-packed line in 2D, a triangular lattice in 3D. These are the boundary particles
// whose loads the analysis measures.
#include <cmath>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline {

/// Centres of touching spheres of diameter d on the segment a -> b (both ends included
/// when the length is a whole number of diameters; otherwise spread evenly with gaps
/// smaller than d).
template <int D>
std::vector<Vec<D>> particle_line(const Vec<D>& a, const Vec<D>& b, double d) {
  require(d > 0 && std::isfinite(d), "particle_line: diameter must be > 0");
  const double L = (b - a).norm();
  const int n = 1 + static_cast<int>(std::ceil(L / d - 1e-9));
  std::vector<Vec<D>> c;
  c.reserve(n);
  if (n == 1) {
    c.push_back(a);
    return c;
  }
  for (int k = 0; k < n; ++k) c.push_back(a + (b - a) * (static_cast<double>(k) / (n - 1)));
  return c;
}

/// Centres of a horizontal close-packed line at height y, centred on x = 0, of n spheres.
inline std::vector<Vec2> base_line_2d(int n, double d, double y = 0.0) {
  require(n >= 1, "base_line_2d: need at least one particle");
  std::vector<Vec2> c;
  c.reserve(n);
  const double x0 = -0.5 * (n - 1) * d;
  for (int k = 0; k < n; ++k) c.emplace_back(x0 + k * d, y);
  return c;
}

/// Centres of a triangular (hexagonal close-packed) lattice of spacing d in the plane
/// through `origin` spanned by unit vectors u and v (orthogonal), covering [0, lu] x [0, lv].
inline std::vector<Vec3> triangular_lattice(const Vec3& origin, const Vec3& u, const Vec3& v,
                                            double lu, double lv, double d) {
  require(d > 0 && lu >= 0 && lv >= 0, "triangular_lattice: sizes must be >= 0 and d > 0");
  require(std::abs(u.dot(v)) < 1e-9, "triangular_lattice: u and v must be orthogonal");
  std::vector<Vec3> c;
  const double row = d * std::sqrt(3.0) / 2.0;
  const int nrows = 1 + static_cast<int>(std::floor(lv / row + 1e-9));
  for (int r = 0; r < nrows; ++r) {
    const double off = (r % 2) ? 0.5 * d : 0.0;
    for (double s = off; s <= lu + 1e-9 * d; s += d)
      c.push_back(origin + s * u.normalized() + r * row * v.normalized());
  }
  return c;
}

/// A horizontal triangular-lattice base covering the disc of radius R about the z axis
/// at height z (3D piles).
inline std::vector<Vec3> triangular_base_disc(double R, double d, double z = 0.0) {
  std::vector<Vec3> c;
  const double row = d * std::sqrt(3.0) / 2.0;
  const int nr = static_cast<int>(std::ceil(R / row));
  for (int r = -nr; r <= nr; ++r) {
    const double y = r * row;
    const double off = (std::abs(r) % 2) ? 0.5 * d : 0.0;
    const int nx = static_cast<int>(std::ceil(R / d)) + 1;
    for (int k = -nx; k <= nx; ++k) {
      const double x = k * d + off;
      if (x * x + y * y <= R * R) c.emplace_back(x, y, z);
    }
  }
  return c;
}

}  // namespace grainline
