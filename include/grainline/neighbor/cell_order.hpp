#pragma once
// A spatial order of particles: row-major order of cells one interaction range wide, so
// that neighbours end up close in memory (the engine sorts by it every few rebuilds).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "grainline/core/vec.hpp"

namespace grainline::neighbor {

/// Reorders `order` (particle indices) by cell of size 2 r_max + skin; stable, so equal
/// cells keep their order.
template <int D>
void sort_by_cell(const std::vector<Vec<D>>& x, const std::vector<double>& radius, double skin,
                  std::vector<std::uint32_t>& order) {
  if (order.empty()) return;
  double rmax = 0;
  Vec<D> lo;
  lo.setConstant(std::numeric_limits<double>::infinity());
  for (auto i : order) {
    rmax = std::max(rmax, radius[i]);
    lo = lo.cwiseMin(x[i]);
  }
  const double inv = 1.0 / (2 * rmax + skin);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key;
  key.reserve(order.size());
  for (auto i : order) {
    std::uint64_t k = 0;
    for (int d = D - 1; d >= 0; --d)
      k = (k << 21) | std::min<std::uint64_t>((1u << 21) - 1, static_cast<std::uint64_t>((x[i][d] - lo[d]) * inv));
    key.emplace_back(k, i);
  }
  std::stable_sort(key.begin(), key.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = key[k].second;
}

}  // namespace grainline::neighbor
