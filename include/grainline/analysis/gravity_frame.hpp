#pragma once
// Coordinates relative to gravity: height against ĝ and the D-1 lateral coordinates
// perpendicular to it. Profiles (base stress, silo depth) and the continuum limit (where
// depth plays the role of time, paper Methods 2) all need this split, and all of them
// must agree on it, so it lives here once.
#include <cmath>

#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

template <int D>
using Lateral = Eigen::Matrix<double, D - 1, 1>;

/// Orthonormal frame (e_1 .. e_{D-1}, -ĝ). For the default ĝ = -y (2D) or -z (3D) the
/// lateral axes are x (2D) and x, y (3D), so lateral coordinates are the usual ones.
template <int D>
class GravityFrame {
 public:
  explicit GravityFrame(const Vec<D>& gravity_direction) : g_(gravity_direction) {
    require(std::abs(g_.norm() - 1.0) < 1e-9, "GravityFrame: gravity direction must be a unit vector");
    if constexpr (D == 2) {
      e_[0] = Vec<2>(-g_.y(), g_.x());  // ĝ = (0,-1) gives e_1 = (1, 0)
    } else {
      // e_1: x projected off ĝ (y if ĝ is along x); e_2 = e_1 × ĝ (= y for ĝ = -z).
      Vec<3> ref = std::abs(g_.x()) < 0.9 ? Vec<3>(1, 0, 0) : Vec<3>(0, 1, 0);
      e_[0] = (ref - ref.dot(g_) * g_).normalized();
      e_[1] = e_[0].cross(g_);
    }
  }

  const Vec<D>& gravity() const { return g_; }
  const Vec<D>& axis(int k) const { return e_[k]; }

  /// Height above the origin, against gravity.
  double height(const Vec<D>& x) const { return -x.dot(g_); }
  /// Lateral coordinates (components perpendicular to ĝ).
  Lateral<D> lateral(const Vec<D>& x) const {
    Lateral<D> l;
    for (int k = 0; k < D - 1; ++k) l[k] = x.dot(e_[k]);
    return l;
  }

 private:
  Vec<D> g_;
  Vec<D> e_[D - 1];
};

}  // namespace grainline::analysis
