#pragma once
// Contacts from geometry alone: when a packing comes with positions and radii but no
// contact list (an atom dump without a local dump, a packing from elsewhere), the contacts
// are the pairs that overlap (SPEC §3: delta = R_a + R_b - |x_ab| > 0), found with the
// k-d tree. Forces are unknown then; a normal-force law may estimate F_n from the overlap.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/neighbor/kdtree.hpp"

namespace grainline::analysis {

/// The normal-force law used to estimate F_n from the overlap (SPEC §3, elastic part only:
/// a static packing has no normal velocity, so the dashpot contributes nothing).
enum class NormalLaw : std::uint8_t {
  linear,  // F_n = k_n delta
  hertz,   // F_n = k_n delta sqrt(delta R_eff), R_eff = R_a R_b / (R_a + R_b) (plane: R_a)
};

struct ContactDetection {
  /// A pair is a contact when its overlap exceeds this (m, >= 0). 0 is the definition;
  /// a small positive value drops pairs that touch only to round-off (a close-packed base
  /// line whose spheres are exactly d_p apart).
  double overlap_tolerance = 0;
  /// k_n (N/m): when set, F_n is estimated from the overlap with `law`; when not, F_n = 0
  /// (the contacts are known, their forces are not).
  std::optional<double> normal_stiffness;
  NormalLaw law = NormalLaw::linear;
  /// Keep contacts between two boundary (base / wall) particles. Both are held fixed, so
  /// such a contact carries nothing about the packing; LAMMPS users usually exclude them
  /// (`neigh_modify exclude type 2 2`) and set this to false to compare with their dumps.
  bool boundary_pairs = true;
  /// Also find contacts with `net.planes` (overlap R_a - distance from the plane).
  bool planes = true;
};

/// Replaces `net.contacts` with the contacts found from positions and radii, each pair
/// stored once with a < b, ordered by (a, b), plane contacts of a after its pair contacts.
/// Normals point from a to b (to the plane), overlaps are exact to double round-off.
/// Returns the number of contacts. Not periodic: images across periodic boundaries of the
/// source simulation are not searched.
template <int D>
std::size_t detect_contacts(ContactNetwork<D>& net, const ContactDetection& opt = {}) {
  require(std::isfinite(opt.overlap_tolerance) && opt.overlap_tolerance >= 0,
          "detect_contacts: overlap_tolerance must be finite and >= 0 (got ",
          opt.overlap_tolerance, ")");
  if (opt.normal_stiffness)
    require(std::isfinite(*opt.normal_stiffness) && *opt.normal_stiffness > 0,
            "detect_contacts: normal_stiffness must be finite and > 0 (got ",
            *opt.normal_stiffness, "); leave it unset for F_n = 0");
  net.contacts.clear();
  net.validate();
  const std::size_t n = net.size();
  require(n <= static_cast<std::size_t>(INT32_MAX), "detect_contacts: ", n,
          " particles exceed the 32-bit contact indices of ContactNetwork");
  for (std::size_t k = 0; k < net.planes.size(); ++k)
    require(std::abs(net.planes[k].normal.norm() - 1.0) < 1e-9,
            "detect_contacts: plane ", k, " has a normal that is not a unit vector");

  auto force_of = [&](double overlap, double reff) {
    if (!opt.normal_stiffness) return 0.0;
    const double f = *opt.normal_stiffness * overlap;
    return opt.law == NormalLaw::hertz ? f * std::sqrt(overlap * reff) : f;
  };

  if (n == 0) return 0;
  double r_max = 0;
  for (double r : net.radius) r_max = std::max(r_max, r);
  const neighbor::KdTree<D> tree(net.position);
  std::vector<std::uint32_t> partners;  // reused: no allocation per particle once warm
  for (std::size_t a = 0; a < n; ++a) {
    const Vec<D>& xa = net.position[a];
    const double ra = net.radius[a];
    partners.clear();
    // Every partner with d < R_a + R_b - tol lies within R_a + R_max of a.
    tree.for_each_within(xa, ra + r_max, [&](std::uint32_t b, double) {
      if (b > a) partners.push_back(b);
    });
    std::sort(partners.begin(), partners.end());
    for (std::uint32_t b : partners) {
      if (!opt.boundary_pairs && is_boundary(net.role[a]) && is_boundary(net.role[b])) continue;
      const Vec<D> xab = net.position[b] - xa;
      const double d = xab.norm();
      const double overlap = ra + net.radius[b] - d;
      if (!(overlap > opt.overlap_tolerance)) continue;
      require(d > 0, "detect_contacts: particles ", a, " and ", b,
              " sit at the same position; their contact normal is undefined");
      NetworkContact<D> c;
      c.a = static_cast<std::int32_t>(a);
      c.b = static_cast<std::int32_t>(b);
      c.normal = xab / d;
      c.overlap = overlap;
      c.fn = force_of(overlap, ra * net.radius[b] / (ra + net.radius[b]));
      net.contacts.push_back(c);
    }
    if (!opt.planes) continue;
    for (std::size_t k = 0; k < net.planes.size(); ++k) {
      const auto& p = net.planes[k];
      const double dist = (xa - p.point).dot(p.normal);  // > 0 on the packing side
      const double overlap = ra - dist;
      if (!(overlap > opt.overlap_tolerance)) continue;
      NetworkContact<D> c;
      c.a = static_cast<std::int32_t>(a);
      c.b = NetworkContact<D>::plane_code(static_cast<int>(k));
      c.normal = -p.normal;  // from a towards the wall (SPEC §6)
      c.overlap = overlap;
      c.fn = force_of(overlap, ra);
      net.contacts.push_back(c);
    }
  }
  return net.contacts.size();
}

}  // namespace grainline::analysis
