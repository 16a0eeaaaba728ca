#pragma once
// Linked-cell search: cells at least as wide as the largest interaction range, a counting
// sort of particles by cell, and for each particle the 3^D surrounding cells. O(N) per
// build; the simulation rebuilds only when some particle has moved half the skin.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "grainline/core/error.hpp"
#include "grainline/neighbor/pair_list.hpp"

namespace grainline::neighbor {

template <int D>
class CellList {
 public:
  static constexpr const char* name = "cell-list";

  /// Lower bounds of each particle's surface gap |x_i - x_j| - r_i - r_j to every particle
  /// it is not listed with (two fixed ones excepted), capped at `horizon` (<= 2 r_max + skin):
  /// what free-flight allowances are made of. `block_limited` marks the particles whose bound
  /// is set by the edge of the searched 3^D block, not by a particle: refine() searches
  /// their 5^D block and makes the bound exact.
  /// `extra` (an input, empty or one per particle, each at most r_max + skin/2) widens the
  /// listing of fast grains: a pair is listed within r_i + r_j + skin + e_i + e_j, so that a
  /// grain falling beside others need not trigger a rebuild every few skins' worth of fall.
  struct Clearances {
    double horizon = 0;
    std::vector<double> extra;
    std::vector<double> gap;
    std::vector<char> block_limited;
  };

  /// Fills `out` with all pairs i < j within r_i + r_j + skin, except fixed-fixed pairs;
  /// with `cl`, also the clearances (domains without periodic axes only: see bounded()).
  void build(const SearchInput<D>& search, PairRows& out, Clearances* cl = nullptr) {
    SearchInput<D> in = search;
    if (cl && !cl->extra.empty()) in.extra = &cl->extra;
    const auto started = start_build(in, out);
    if (!started) return;
    const double reach = *started;
    const auto& x = *in.x;
    const auto& dom = *in.domain;
    const std::size_t n = x.size();
    const bool periodic = dom.any_periodic();
    setup_grid(x, dom, reach, n);
    bounded_ = false;
    require(!periodic || !in.extra, "cell list: extra reach needs a domain without periodic axes");
    if (!periodic) {
      if (cl) build_bounded<true>(in, out, cl);
      else build_bounded<false>(in, out, nullptr);
      return;
    }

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
  /// The last build was of a domain without periodic axes (and filled its Clearances).
  bool bounded() const { return bounded_; }

 private:
  static constexpr int k_stencil = D == 2 ? 9 : 27;

  // No periodic axis: the grid gets two layers of empty cells on every side, so each cell's
  // 3^D (and 5^D, for clearances) neighbours are the cell's index plus one fixed offset per
  // stencil cell (no bounds tests, no index arithmetic per particle). Rows come out as the
  // general loop's.
  template <bool Clear>
  void build_bounded(const SearchInput<D>& in, PairRows& out, Clearances* cl) {
    const auto& x = *in.x;
    const auto& rad = *in.radius;
    const std::size_t n = x.size();
    auto& dim = padded_dim_;
    std::size_t padded = 1;
    for (int k = 0; k < D; ++k) {
      dim[k] = static_cast<std::size_t>(ncell_[k]) + 4;
      padded *= dim[k];
    }
    require(padded < (std::size_t{1} << 32), "cell list: ", padded, " cells do not fit 32-bit cell indices");
    const auto offset = stencil<3>();
    cell_start_.assign(padded + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t cell = 0, stride = 1;
      for (int k = 0; k < D; ++k) {
        const double u = (x[i][k] - lo_[k]) * inv_size_[k];
        const int c = u >= 0 ? static_cast<int>(std::min(u, static_cast<double>(ncell_[k] - 1))) : 0;
        cell += stride * static_cast<std::size_t>(c + 2);
        stride *= dim[k];
      }
      cell_of_[i] = static_cast<std::uint32_t>(cell);
      ++cell_start_[cell + 1];
    }
    for (std::size_t c = 0; c < padded; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.resize(n);
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

    const std::uint32_t* start = cell_start_.data();
    const std::uint32_t* sorted = sorted_.data();
    const double rmax = *std::max_element(rad.begin(), rad.end());
    if constexpr (Clear) {
      cl->gap.assign(n, cl->horizon);
      cl->block_limited.assign(n, 0);
    }
    if (in.extra) find_far_pairs(in);
    std::size_t next_far = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t first = out.partner.size();
      const std::ptrdiff_t ci = cell_of_[i];
      const Vec<D> xi = x[i];
      double best = 0;
      if constexpr (Clear) best = cl->gap[i];
      for (int s = 0; s < k_stencil; ++s) {
        const std::size_t cell = static_cast<std::size_t>(ci + offset[s]);
        for (std::uint32_t q = start[cell]; q < start[cell + 1]; ++q) {
          const std::uint32_t j = sorted[q];
          const Vec<D> dx = xi - x[j];
          if (candidate_pair<D>(i, j, dx, in)) out.partner.push_back(j);
          else if constexpr (Clear) best = lower_gap(i, j, dx, in, best);
        }
      }
      for (; next_far < far_.size() && far_[next_far].first == i; ++next_far) out.partner.push_back(far_[next_far].second);
      if constexpr (Clear) {
        // Anything outside the block is at least the distance to the block's nearest face
        // away (a face with no cells beyond it, in the empty layers, does not count).
        const double edge = block_edge(xi, ci, 1) - rad[i] - rmax;
        if (edge < best) {
          best = edge;
          cl->block_limited[i] = 1;
        }
        cl->gap[i] = best;
      }
      detail::sort_row(out.partner.data() + first, nullptr, out.partner.size() - first);
      out.row.push_back(static_cast<std::uint32_t>(out.partner.size()));
    }
    bounded_ = true;
  }

  // The gap of an unlisted pair, if it lowers `best` (squared test first: the root only
  // when it does).
  static double lower_gap(std::size_t i, std::uint32_t j, const Vec<D>& dx, const SearchInput<D>& in, double best) {
    const auto& im = *in.inv_mass;
    if (j == i || (im[i] == 0.0 && im[j] == 0.0)) return best;
    const double d2 = dx.squaredNorm();
    const double sum = (*in.radius)[i] + (*in.radius)[j];
    const double reach = sum + best;
    if (!(d2 < reach * reach)) return best;
    const double listed = listing_range(i, j, in);
    if (d2 < listed * listed) return best;  // a listed pair (in i's row or in j's)
    return std::min(best, std::sqrt(d2) - sum);
  }

  // The listed pairs that the 3^D block does not reach (a grain with extra reach and a
  // partner two cells away), as (first, second) sorted: the rows take them in order. The
  // 5^D block holds them all: each extra is at most r_max + skin/2 and a cell is at least
  // 2 r_max + skin wide. A pair of two fast grains is found by both; the lower index keeps it.
  void find_far_pairs(const SearchInput<D>& in) {
    const auto& x = *in.x;
    const auto& e = *in.extra;
    const auto offset = stencil<5>();
    far_.clear();
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (e[i] == 0.0) continue;
      const std::ptrdiff_t ci = cell_of_[i];
      for (std::size_t s = 0; s < offset.size(); ++s) {
        if (inner_block(s)) continue;  // the rows' own search
        const std::size_t cell = static_cast<std::size_t>(ci + offset[s]);
        for (std::uint32_t q = cell_start_[cell]; q < cell_start_[cell + 1]; ++q) {
          const std::uint32_t j = sorted_[q];
          if (e[j] != 0.0 && j < i) continue;  // j's own scan lists it
          const std::uint32_t a = static_cast<std::uint32_t>(std::min<std::size_t>(i, j));
          const std::uint32_t b = static_cast<std::uint32_t>(std::max<std::size_t>(i, j));
          if (candidate_pair<D>(a, b, Vec<D>(x[a] - x[b]), in)) far_.emplace_back(a, b);
        }
      }
    }
    std::sort(far_.begin(), far_.end());
  }

  // Whether stencil<5> cell s is in the central 3^D block.
  static bool inner_block(std::size_t s) {
    for (int k = 0; k < D; ++k, s /= 5) {
      const int off = static_cast<int>(s % 5) - 2;
      if (off < -1 || off > 1) return false;
    }
    return true;
  }

  // Distance from x (in padded cell ci) to the nearest face of the (2 layers + 1)^D block
  // of cells around it that has real cells beyond it; +inf if none has.
  double block_edge(const Vec<D>& x, std::ptrdiff_t ci, int layers) const {
    double edge = std::numeric_limits<double>::infinity();
    std::size_t c = static_cast<std::size_t>(ci);
    for (int k = 0; k < D; ++k) {
      const int ck = static_cast<int>(c % padded_dim_[k]) - 2;  // real cell coordinate
      c /= padded_dim_[k];
      const double size = 1.0 / inv_size_[k];
      if (ck - layers > 0) edge = std::min(edge, x[k] - (lo_[k] + (ck - layers) * size));
      if (ck + layers < ncell_[k] - 1) edge = std::min(edge, lo_[k] + (ck + layers + 1) * size - x[k]);
    }
    return edge - 1e-9 / inv_size_[0];  // margin for the rounding of the binning
  }

  // Offsets of the W^D cells centred on a cell of the padded grid (W = 3 or 5).
  template <int W>
  std::array<std::ptrdiff_t, (W == 3 ? k_stencil : (D == 2 ? 25 : 125))> stencil() const {
    std::array<std::ptrdiff_t, (W == 3 ? k_stencil : (D == 2 ? 25 : 125))> offset{};
    for (std::size_t s = 0; s < offset.size(); ++s) {
      std::ptrdiff_t off = 0, stride = 1;
      int rem = static_cast<int>(s);
      for (int k = 0; k < D; ++k) {
        off += (rem % W - W / 2) * stride;
        rem /= W;
        stride *= static_cast<std::ptrdiff_t>(padded_dim_[k]);
      }
      offset[s] = off;
    }
    return offset;
  }

 public:
  /// Makes particle i's clearance exact up to the horizon: the 5^D block around it holds
  /// every particle within 2 r_max + skin of its surface, and the horizon is no more.
  /// Uses the grid of the last build (same positions; bounded() must be true).
  void refine(const SearchInput<D>& search, std::size_t i, Clearances& cl) const {
    SearchInput<D> in = search;
    if (!cl.extra.empty()) in.extra = &cl.extra;
    const auto& x = *in.x;
    const auto offset = stencil<5>();
    const std::uint32_t* start = cell_start_.data();
    const std::ptrdiff_t ci = cell_of_[i];
    double best = cl.horizon;
    for (const auto off : offset) {
      const std::size_t cell = static_cast<std::size_t>(ci + off);
      for (std::uint32_t q = start[cell]; q < start[cell + 1]; ++q) {
        const std::uint32_t j = sorted_[q];
        best = lower_gap(i, j, Vec<D>(x[i] - x[j]), in, best);
      }
    }
    cl.gap[i] = best;
    cl.block_limited[i] = 0;
  }

 private:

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
  std::vector<std::pair<std::uint32_t, std::uint32_t>> far_;  // find_far_pairs
  std::array<std::size_t, D> padded_dim_{};  // the bounded grid with its empty layers
  bool bounded_ = false;                     // the last build used the bounded grid
};

}  // namespace grainline::neighbor
