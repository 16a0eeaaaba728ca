#pragma once
// Vectors by dimension. 2D is real 2D: positions and forces have two components and
// the angular velocity is one scalar (about the out-of-plane axis); 3D uses 3-vectors.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cmath>

namespace grainline {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
using Vec2 = Vec<2>;
using Vec3 = Vec<3>;

template <int D>
struct DimTraits;

template <>
struct DimTraits<2> {
  using Spin = double;  // angular velocity / torque: z component only
  static constexpr int up_axis = 1;  // gravity acts along -y
  static Spin zero_spin() { return 0.0; }
  // omega e_z x n
  static Vec2 spin_cross(Spin w, const Vec2& n) { return Vec2(-w * n.y(), w * n.x()); }
  // (a x b) . e_z
  static Spin cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
  static double spin_norm2(Spin w) { return w * w; }
};

template <>
struct DimTraits<3> {
  using Spin = Vec3;
  static constexpr int up_axis = 2;  // gravity acts along -z
  static Spin zero_spin() { return Vec3::Zero(); }
  static Vec3 spin_cross(const Spin& w, const Vec3& n) { return w.cross(n); }
  static Spin cross(const Vec3& a, const Vec3& b) { return a.cross(b); }
  static double spin_norm2(const Spin& w) { return w.squaredNorm(); }
};

template <int D>
using Spin = typename DimTraits<D>::Spin;

/// Unit vector pointing up (against gravity): +y in 2D, +z in 3D.
template <int D>
Vec<D> up() {
  Vec<D> u = Vec<D>::Zero();
  u[DimTraits<D>::up_axis] = 1.0;
  return u;
}

template <int D>
bool all_finite(const Vec<D>& v) {
  for (int k = 0; k < D; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}
inline bool all_finite(double v) { return std::isfinite(v); }

}  // namespace grainline
