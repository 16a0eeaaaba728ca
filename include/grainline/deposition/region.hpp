#pragma once
// Deposition regions (SPEC §5): boxes in 2D and 3D, vertical cylinders in 3D.
#include <cmath>
#include <variant>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::deposition {

/// Axis-aligned box [lo, hi].
template <int D>
struct BoxRegion {
  Vec<D> lo, hi;

  double measure() const { return (hi - lo).prod(); }  // area (2D) or volume (3D)
  /// A point where a sphere of radius r lies wholly inside.
  Vec<D> sample(Rng& rng, double r) const {
    Vec<D> p;
    for (int k = 0; k < D; ++k) p[k] = rng.uniform(lo[k] + r, hi[k] - r);
    return p;
  }
  bool contains_center(const Vec<D>& p) const {
    for (int k = 0; k < D; ++k)
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
    return true;
  }
  /// Whether a sphere of radius r centred at p lies wholly inside (where sample() draws).
  bool fits(const Vec<D>& p, double r) const {
    for (int k = 0; k < D; ++k)
      if (p[k] < lo[k] + r || p[k] > hi[k] - r) return false;
    return true;
  }
  Vec<D> bbox_lo() const { return lo; }
  Vec<D> bbox_hi() const { return hi; }
  double bottom() const { return lo[D - 1]; }
  void validate(double r_max) const {
    for (int k = 0; k < D; ++k)
      require(hi[k] - lo[k] > 2 * r_max, "deposition box is ", hi[k] - lo[k], " m along axis ", k,
              ": narrower than the largest particle (", 2 * r_max, " m)");
  }
};

/// Vertical cylinder (3D): axis along z through (cx, cy), radius R, z in [z0, z1].
struct CylinderRegion {
  double cx = 0, cy = 0, radius = 0, z0 = 0, z1 = 0;

  double measure() const { return k_pi * radius * radius * (z1 - z0); }
  Vec3 sample(Rng& rng, double r) const {
    const double R = radius - r;
    double x, y;
    do {  // rejection keeps it exactly uniform over the disc
      x = rng.uniform(-R, R);
      y = rng.uniform(-R, R);
    } while (x * x + y * y > R * R);
    return {cx + x, cy + y, rng.uniform(z0 + r, z1 - r)};
  }
  bool contains_center(const Vec3& p) const {
    const double dx = p.x() - cx, dy = p.y() - cy;
    return dx * dx + dy * dy <= radius * radius && p.z() >= z0 && p.z() <= z1;
  }
  bool fits(const Vec3& p, double r) const {
    const double dx = p.x() - cx, dy = p.y() - cy, R = radius - r;
    return dx * dx + dy * dy <= R * R && p.z() >= z0 + r && p.z() <= z1 - r;
  }
  Vec3 bbox_lo() const { return {cx - radius, cy - radius, z0}; }
  Vec3 bbox_hi() const { return {cx + radius, cy + radius, z1}; }
  double bottom() const { return z0; }
  void validate(double r_max) const {
    require(radius > r_max && z1 - z0 > 2 * r_max, "deposition cylinder (radius ", radius, ", length ", z1 - z0,
            ") is smaller than the largest particle");
  }
};

}  // namespace grainline::deposition
