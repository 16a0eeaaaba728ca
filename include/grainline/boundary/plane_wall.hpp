#pragma once
// A flat, infinite wall: smooth silo walls (frictional or frictionless) and flat floors.
// It goes through the same contact kernel as a particle pair, with the wall as an
// infinitely heavy partner of infinite radius at rest (LAMMPS `fix wall/gran`).
#include <cmath>

#include "grainline/contact/contact_params.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline {

template <int D>
struct PlaneWall {
  Vec<D> point = Vec<D>::Zero();
  Vec<D> normal = up<D>();  // unit, pointing into the region where particles live
  contact::ContactParams params = contact::ContactParams::paper_default();
  Role role = Role::wall;  // Role::base for a floor: the analysis treats its load as base load

  /// Signed distance of a point from the plane (positive on the particles' side).
  double distance(const Vec<D>& p) const { return (p - point).dot(normal); }

  static PlaneWall floor(double height, const contact::ContactParams& p) {
    PlaneWall w;
    w.point = height * up<D>();
    w.normal = up<D>();
    w.params = p;
    w.role = Role::base;
    return w;
  }
  /// A vertical wall through `at` whose normal points along +axis (into the region).
  static PlaneWall side(int axis, double at, double direction,
                        const contact::ContactParams& p) {
    PlaneWall w;
    w.point = Vec<D>::Zero();
    w.point[axis] = at;
    w.normal = Vec<D>::Zero();
    w.normal[axis] = direction > 0 ? 1.0 : -1.0;
    w.params = p;
    return w;
  }

  void validate() const {
    require(all_finite<D>(point) && all_finite<D>(normal), "plane wall: point and normal must be finite");
    require(std::abs(normal.norm() - 1.0) < 1e-12, "plane wall: the normal must be a unit vector (|n| = ",
            normal.norm(), ")");
    params.validate("plane wall contact law");
  }
};

}  // namespace grainline
