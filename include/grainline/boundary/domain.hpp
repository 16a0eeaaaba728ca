#pragma once
// The simulation box, per axis: unbounded, bounded with leavers removed (and counted), or
// periodic.
#include <array>
#include <cmath>

#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline {

enum class Bound : unsigned char {
  open,      // no bound on this axis
  remove,    // a mobile particle outside [lo, hi) is removed and counted, never lost
  periodic,  // positions wrap into [lo, hi); contacts see the nearest image
};

template <int D>
struct Domain {
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Zero();
  std::array<Bound, D> bound{};  // all open by default

  static Domain unbounded() { return Domain{}; }
  /// A box whose every axis removes leavers.
  static Domain box(const Vec<D>& lo, const Vec<D>& hi) {
    Domain d;
    d.lo = lo;
    d.hi = hi;
    d.bound.fill(Bound::remove);
    return d;
  }
  Domain& set(int axis, Bound b) {
    bound[axis] = b;
    return *this;
  }

  bool periodic(int axis) const { return bound[axis] == Bound::periodic; }
  bool any_periodic() const {
    for (auto b : bound)
      if (b == Bound::periodic) return true;
    return false;
  }
  double length(int axis) const { return hi[axis] - lo[axis]; }

  /// True if a mobile particle at p has left the domain through a `remove` bound.
  bool outside(const Vec<D>& p) const {
    for (int k = 0; k < D; ++k)
      if (bound[k] == Bound::remove && !(p[k] >= lo[k] && p[k] < hi[k])) return true;
    return false;
  }
  /// Wraps p into the box along periodic axes.
  void wrap(Vec<D>& p) const {
    for (int k = 0; k < D; ++k) {
      if (bound[k] != Bound::periodic) continue;
      const double L = hi[k] - lo[k];
      double t = p[k] - lo[k];
      if (t < 0 || t >= L) {
        t -= L * std::floor(t / L);
        if (t >= L) t -= L;  // floor rounding at t = -tiny
        p[k] = lo[k] + t;
      }
    }
  }

  void validate() const {
    for (int k = 0; k < D; ++k)
      if (bound[k] != Bound::open)
        require(std::isfinite(lo[k]) && std::isfinite(hi[k]) && hi[k] > lo[k], "domain axis ",
                k, ": a bounded or periodic axis needs finite lo < hi (got ", lo[k], ", ",
                hi[k], ")");
  }
};

}  // namespace grainline
