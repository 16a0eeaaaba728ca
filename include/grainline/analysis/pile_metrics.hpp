#pragma once
// Shape of a pile (paper Supp. Table 1): free-surface height profile h(x) in 2D or h(r) in
// 3D (axisymmetric), apex height H_P, radius R_P (the smallest distance from the centre
// where the mean height is 1 d_p +- d_p/4), angle of repose atan(H_P / R_P), the packing
// fraction of the core and the mean coordination number. Silo: fill height.
#include <algorithm>
#include <cmath>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/profiles.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"

namespace grainline::analysis {

/// Free-surface height above the base surface, sampled every bin (d_p by default) from
/// the pile axis outwards: h[k] at distance (k + 1/2) bin from the axis. 2D: mean of the
/// two sides of columns of one bin; 3D: rings of one bin, each the mean over azimuthal
/// sectors about one bin long of the highest particle top in the sector.
struct HeightProfile {
  double bin = k_paper_diameter;
  std::vector<double> distance;  // bin centres, m from the axis
  std::vector<double> height;    // m above the base surface (0 where no grain)
};

struct PileShape {
  double height = 0;       // H_P, m
  double radius = 0;       // R_P, m
  double angle_deg = 0;    // phi_r = atan(H_P/R_P), degrees
  double core_packing = 0; // area (2D) / volume (3D) fraction in the core
  double coordination = 0; // mean contacts per bulk particle
  double coordination_non_rattlers = 0;  // the same over bulk particles with >= 2 contacts
  std::size_t bulk = 0;    // bulk particles
};

namespace detail {
template <int D>
double lateral_distance(const Vec<D>& x, const Vec<D>& axis_point) {
  if constexpr (D == 2) return std::abs(x.x() - axis_point.x());
  else return std::hypot(x.x() - axis_point.x(), x.y() - axis_point.y());
}
}  // namespace detail

/// Height profile of the bulk particles of a pile whose axis passes through axis_point
/// (vertical), over a base surface at height base_top.
template <int D>
HeightProfile height_profile(const ContactNetwork<D>& net, double base_top, const Vec<D>& axis_point,
                             double bin = k_paper_diameter, double max_distance = 0) {
  require(bin > 0, "height_profile: bin must be > 0");
  double rmax = max_distance;
  if (rmax <= 0)
    for (std::size_t i = 0; i < net.size(); ++i)
      if (net.role[i] == Role::bulk) rmax = std::max(rmax, detail::lateral_distance<D>(net.position[i], axis_point) + bin);
  const int nb = std::max(1, static_cast<int>(std::ceil(rmax / bin)));
  HeightProfile hp;
  hp.bin = bin;
  hp.distance.resize(nb);
  hp.height.assign(nb, 0.0);
  for (int k = 0; k < nb; ++k) hp.distance[k] = (k + 0.5) * bin;
  if constexpr (D == 2) {
    // Two columns (left, right) per bin.
    std::vector<double> left(nb, 0.0), right(nb, 0.0);
    for (std::size_t i = 0; i < net.size(); ++i) {
      if (net.role[i] != Role::bulk) continue;
      const double dx = net.position[i].x() - axis_point.x();
      const int k = static_cast<int>(std::abs(dx) / bin);
      if (k >= nb) continue;
      const double top = net.position[i].y() + net.radius[i] - base_top;
      auto& col = dx < 0 ? left : right;
      col[k] = std::max(col[k], top);
    }
    for (int k = 0; k < nb; ++k) hp.height[k] = 0.5 * (left[k] + right[k]);
  } else {
    // Ring k split into sectors of about one bin of arc.
    std::vector<std::vector<double>> sectors(nb);
    for (int k = 0; k < nb; ++k) sectors[k].assign(std::max(1, static_cast<int>(std::round(2 * k_pi * (k + 0.5)))), 0.0);
    for (std::size_t i = 0; i < net.size(); ++i) {
      if (net.role[i] != Role::bulk) continue;
      const double dx = net.position[i].x() - axis_point.x(), dy = net.position[i].y() - axis_point.y();
      const int k = static_cast<int>(std::hypot(dx, dy) / bin);
      if (k >= nb) continue;
      auto& s = sectors[k];
      const double a = std::atan2(dy, dx) + k_pi;
      const int m = std::min(static_cast<int>(s.size()) - 1, static_cast<int>(a / (2 * k_pi) * s.size()));
      s[m] = std::max(s[m], net.position[i].z() + net.radius[i] - base_top);
    }
    for (int k = 0; k < nb; ++k) {
      double sum = 0;
      for (double h : sectors[k]) sum += h;
      hp.height[k] = sum / sectors[k].size();
    }
  }
  return hp;
}

/// H_P, R_P and phi_r from a (possibly ensemble-averaged) height profile. H_P is the mean
/// height of the innermost bin; R_P is the first distance at which the mean height falls
/// to 1 d_p + d_p/4 or less (Supp. Table 1: "1 d_p +- d_p/4"), linearly interpolated
/// within the bin.
inline void shape_from_profile(const HeightProfile& hp, double d_p, PileShape& s) {
  require(!hp.height.empty(), "pile shape: empty height profile");
  s.height = hp.height.front();
  const double level = 1.25 * d_p;
  s.radius = hp.distance.back();
  for (std::size_t k = 1; k < hp.height.size(); ++k) {
    if (hp.height[k] <= level) {
      const double h0 = hp.height[k - 1], h1 = hp.height[k];
      const double t = h0 > h1 ? (h0 - level) / (h0 - h1) : 1.0;
      s.radius = hp.distance[k - 1] + std::clamp(t, 0.0, 1.0) * (hp.distance[k] - hp.distance[k - 1]);
      break;
    }
  }
  s.angle_deg = std::atan2(s.height, s.radius) * 180.0 / k_pi;
}

/// Mean number of contacts of bulk particles (pair and plane contacts alike).
template <int D>
void coordination(const ContactNetwork<D>& net, PileShape& s) {
  std::vector<int> z(net.size(), 0);
  for (const auto& c : net.contacts) {
    if (c.overlap <= 0) continue;
    ++z[c.a];
    if (!c.with_plane()) ++z[c.b];
  }
  double sum = 0, sum_nr = 0;
  std::size_t n = 0, nr = 0;
  for (std::size_t i = 0; i < net.size(); ++i) {
    if (net.role[i] != Role::bulk) continue;
    sum += z[i];
    ++n;
    if (z[i] >= 2) {
      sum_nr += z[i];
      ++nr;
    }
  }
  s.bulk = n;
  s.coordination = n ? sum / n : 0;
  s.coordination_non_rattlers = nr ? sum_nr / nr : 0;
}

/// Everything of Supp. Table 1 and a little more, for one packing. The core is |x| (or r)
/// < 0.3 R_P (the paper's core, Fig. 2f), between 2 d_p above the base and half of H_P;
/// its packing fraction counts particles by their centres.
template <int D>
PileShape pile_shape(const ContactNetwork<D>& net, double base_top, double d_p = k_paper_diameter,
                     const Vec<D>& axis_point = Vec<D>::Zero()) {
  PileShape s;
  shape_from_profile(height_profile(net, base_top, axis_point, d_p), d_p, s);
  coordination(net, s);
  const double rc = 0.3 * s.radius, z0 = base_top + 2 * d_p, z1 = base_top + 0.5 * s.height;
  if (z1 > z0 && rc > 0) {
    double filled = 0;
    for (std::size_t i = 0; i < net.size(); ++i) {
      if (net.role[i] != Role::bulk) continue;
      const double h = net.position[i][D - 1];
      if (h < z0 || h > z1 || detail::lateral_distance<D>(net.position[i], axis_point) > rc) continue;
      const double r = net.radius[i];
      filled += D == 2 ? k_pi * r * r : 4.0 / 3.0 * k_pi * r * r * r;
    }
    const double region = D == 2 ? 2 * rc * (z1 - z0) : k_pi * rc * rc * (z1 - z0);
    s.core_packing = filled / region;
  }
  return s;
}

/// Fill height of a silo above the base surface: the free surface (mean top of the highest
/// bulk particle in columns of one d_p, profiles.hpp) minus the base's top.
template <int D>
double fill_height(const ContactNetwork<D>& net, double base_top, double d_p = k_paper_diameter) {
  return free_surface_height(net, d_p) - base_top;
}

}  // namespace grainline::analysis
