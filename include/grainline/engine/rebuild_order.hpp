#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// Who stays through a neighbour rebuild, and in what order: a mobile particle past the
// domain's `remove` bounds leaves (a grain that fell out of the box: counted, never lost
// silently), and from time to time the rest is sorted by cell so that neighbours sit close
// in memory (the pair loop's gathers then hit the cache).
#include <cstdint>
#include <optional>
#include <vector>

#include "grainline/boundary/domain.hpp"
#include "grainline/neighbor/cell_order.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

/// keep[k] = the old index of new particle k; nothing when every particle stays where it
/// is (nobody left, no sort). on_leave(i) is called for each leaver, in index order,
/// before it is dropped: what the caller books of it (removed mass, energy).
template <int D, class OnLeave>
std::optional<std::vector<std::uint32_t>> rebuild_order(const ParticleSet<D>& p, const Domain<D>& domain, bool sort, double skin,
                                         OnLeave&& on_leave) {
  const std::size_t n = p.size();
  std::vector<std::uint32_t> keep;
  bool any_left = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.is_fixed(i) && domain.outside(p.x[i])) {
      if (!any_left) {  // the list is written only from the first leaver on
        keep.reserve(n);
        for (std::size_t k = 0; k < i; ++k) keep.push_back(static_cast<std::uint32_t>(k));
        any_left = true;
      }
      on_leave(i);
      continue;
    }
    if (any_left) keep.push_back(static_cast<std::uint32_t>(i));
  }
  if (sort) {
    if (!any_left) {
      keep.resize(n);
      for (std::size_t k = 0; k < n; ++k) keep[k] = static_cast<std::uint32_t>(k);
    }
    neighbor::sort_by_cell(p.x, p.radius, skin, keep);
  }
  if (!any_left && !sort) return std::nullopt;
  return keep;
}

}  // namespace grainline::engine
