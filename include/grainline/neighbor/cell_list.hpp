#pragma once
// Linked-cell search: cells at least as wide as the largest interaction range, a counting
// sort of particles by cell, and for each particle the 3^D surrounding cells. O(N) per
// build; the simulation rebuilds only when some particle has moved half the skin.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/neighbor/pair_list.hpp"

namespace grainline::neighbor {

template <int D>
class CellList {
 public:
  static constexpr const char* name = "cell-list";

  /// Fills `out` with all pairs i < j within r_i + r_j + skin, except fixed-fixed pairs.
  void build(const SearchInput<D>& in, PairRows& out) {
    const auto& x = *in.x;
    const auto& rad = *in.radius;
    const auto& dom = *in.domain;
    const std::size_t n = x.size();
    const bool periodic = dom.any_periodic();
    out.clear(n);
    if (n == 0) return;

    const double rmax = *std::max_element(rad.begin(), rad.end());
    const double reach = 2 * rmax + in.skin;
    require_periodic_room(dom, reach);
    setup_grid(x, dom, reach, n);

    // Counting sort of particles by cell.
    const std::size_t ncells = total_cells_;
    cell_start_.assign(ncells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = cell_index(x[i]);
      cell_of_[i] = c;
      ++cell_start_[c + 1];
    }
    for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.resize(n);
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

    const ImageShifts<D> shifts(dom);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t first = out.partner.size();
      std::array<int, D> ci;
      unflatten(cell_of_[i], ci);
      for (int s = 0; s < k_stencil; ++s) {
        int code = 0;
        std::size_t cell = 0, stride = 1;
        bool valid = true;
        int rem = s;
        for (int k = 0; k < D; ++k) {
          const int off = rem % 3 - 1;
          rem /= 3;
          int c = ci[k] + off;
          if (c < 0 || c >= ncell_[k]) {
            if (!dom.periodic(k)) { valid = false; break; }
            // Wrapped below: j sits at the top, its nearest image is x_j - L (and v.v.).
            code += ImageShifts<D>::digit_code(k, c < 0 ? -1 : 1);
            c = c < 0 ? c + ncell_[k] : c - ncell_[k];
          }
          cell += stride * static_cast<std::size_t>(c);
          stride *= static_cast<std::size_t>(ncell_[k]);
        }
        if (!valid) continue;
        const Vec<D> xi = x[i] - shifts.shift[code];
        for (std::uint32_t q = cell_start_[cell]; q < cell_start_[cell + 1]; ++q) {
          const std::uint32_t j = sorted_[q];
          if (candidate_pair<D>(i, j, Vec<D>(xi - x[j]), in)) {
            out.partner.push_back(j);
            if (periodic) out.image.push_back(static_cast<std::uint8_t>(code));
          }
        }
      }
      detail::sort_row(out.partner.data() + first, periodic ? out.image.data() + first : nullptr,
                       out.partner.size() - first);
      out.row.push_back(static_cast<std::uint32_t>(out.partner.size()));
    }
  }

  std::size_t cell_count() const { return total_cells_; }

 private:
  static constexpr int k_stencil = D == 2 ? 9 : 27;

  void setup_grid(const std::vector<Vec<D>>& x, const Domain<D>& dom, double reach,
                  std::size_t n) {
    Vec<D> lo, hi;
    lo.setConstant(std::numeric_limits<double>::infinity());
    hi.setConstant(-std::numeric_limits<double>::infinity());
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    double size = reach;
    // A stray particle far away must not make the grid huge: beyond ~16 cells per particle
    // the cells grow (still correct, just more candidates per cell).
    const double limit = 16.0 * static_cast<double>(n) + 65536.0;
    for (int attempt = 0; attempt < 64; ++attempt) {
      double total = 1;
      for (int k = 0; k < D; ++k) {
        if (dom.periodic(k)) {
          const double L = dom.length(k);
          // Bounded before the cast: a periodic axis cannot grow its cells.
          require(L / reach <= limit, "cell list: periodic axis ", k, " is ", L, " m long: with cells of ",
                  reach, " m that is more than ", limit, " cells (16 per particle + 65536)");
          const int nc = static_cast<int>(std::floor(L / reach));  // >= 3: require_periodic_room
          ncell_[k] = nc;
          lo_[k] = dom.lo[k];
          inv_size_[k] = nc / L;
        } else {
          const double span = hi[k] - lo[k];
          ncell_[k] = 1 + static_cast<int>(std::min(span / size, 1e9));
          lo_[k] = lo[k];
          inv_size_[k] = 1.0 / size;
        }
        total *= ncell_[k];
      }
      if (total <= limit) {
        total_cells_ = static_cast<std::size_t>(total);
        return;
      }
      size *= 2;
    }
    fail("cell list: particles spanning ", (hi - lo).transpose(), " m do not fit ", limit,
         " cells (16 per particle + 65536) even with cells of ", size, " m (positions not finite?)");
  }

  std::uint32_t cell_index(const Vec<D>& p) const {
    std::size_t cell = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      // Clamped as a double, then cast: a far or non-finite position is no out-of-range cast.
      const double u = (p[k] - lo_[k]) * inv_size_[k];
      const int c = u >= 0 ? static_cast<int>(std::min(u, static_cast<double>(ncell_[k] - 1))) : 0;
      cell += stride * static_cast<std::size_t>(c);
      stride *= static_cast<std::size_t>(ncell_[k]);
    }
    return static_cast<std::uint32_t>(cell);
  }

  void unflatten(std::uint32_t cell, std::array<int, D>& c) const {
    for (int k = 0; k < D; ++k) {
      c[k] = static_cast<int>(cell % static_cast<std::uint32_t>(ncell_[k]));
      cell /= static_cast<std::uint32_t>(ncell_[k]);
    }
  }

  std::array<int, D> ncell_{};
  std::array<double, D> lo_{}, inv_size_{};
  std::size_t total_cells_ = 0;
  std::vector<std::uint32_t> cell_start_, cell_of_, sorted_, fill_;
};

}  // namespace grainline::neighbor
