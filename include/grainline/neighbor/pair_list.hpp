#pragma once
// Candidate contact pairs within the interaction range plus a skin, as rows (CSR): row i
// lists partners j > i in increasing order. The same sorted rows come out of every search
// method, so the simulation does not depend on which search built them.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "grainline/boundary/domain.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::neighbor {

/// Periodic images: a pair stores a small code c; the image of j nearest to i is
/// x_j + shift(c). Code digits in base 3 per axis: 0 -> 0, 1 -> +L, 2 -> -L.
template <int D>
struct ImageShifts {
  static constexpr int count = D == 2 ? 9 : 27;
  std::array<Vec<D>, count> shift{};
  // The same shifts as four doubles each (the rest 0), for whole-vector loads.
  alignas(32) double padded[count][4] = {};

  explicit ImageShifts(const Domain<D>& dom = {}) {
    for (int c = 0; c < count; ++c) {
      int code = c;
      Vec<D> s = Vec<D>::Zero();
      for (int k = 0; k < D; ++k) {
        const int digit = code % 3;
        code /= 3;
        const double L = dom.periodic(k) ? dom.length(k) : 0.0;
        s[k] = digit == 1 ? L : (digit == 2 ? -L : 0.0);
      }
      shift[c] = s;
      for (int k = 0; k < D; ++k) padded[c][k] = s[k];
    }
  }
  static int digit_code(int axis, int offset) {  // offset in {-1, 0, +1}
    int p = 1;
    for (int k = 0; k < axis; ++k) p *= 3;
    return p * (offset == 1 ? 1 : (offset == -1 ? 2 : 0));
  }
};

struct PairRows {
  std::vector<std::uint32_t> row{0};  // row[i] .. row[i+1]: pairs of particle i
  std::vector<std::uint32_t> partner;
  std::vector<std::uint8_t> image;    // periodic image code per pair (empty if none)

  std::size_t pair_count() const { return partner.size(); }
  void clear(std::size_t n) {
    row.assign(1, 0);
    row.reserve(n + 1);
    partner.clear();
    image.clear();
  }
};

/// What a search needs to know: where the particles are, how far they reach, which
/// pairs to leave out (two fixed particles never interact), and the domain.
template <int D>
struct SearchInput {
  const std::vector<Vec<D>>* x;
  const std::vector<double>* radius;
  const std::vector<double>* inv_mass;  // 0 = fixed
  double skin;
  const Domain<D>* domain;
  // Optional per-particle extra reach (m, >= 0; nullptr: none): a pair is listed within
  // r_i + r_j + skin + e_i + e_j. The cell list only: free flight gives fast grains one
  // (engine/move_allowance.hpp).
  const std::vector<double>* extra = nullptr;
};

/// Centre distance below which i and j are listed: r_i + r_j + skin (+ e_i + e_j).
template <int D>
inline double listing_range(std::size_t i, std::size_t j, const SearchInput<D>& in) {
  double range = (*in.radius)[i] + (*in.radius)[j] + in.skin;
  if (in.extra) range += (*in.extra)[i] + (*in.extra)[j];
  return range;
}

/// Both searches accept a candidate j of particle i by this one rule: j after i, not two
/// fixed particles (they never interact), and centres within listing_range (dx is
/// x_i minus the image of x_j that i sees).
template <int D>
inline bool candidate_pair(std::size_t i, std::size_t j, const Vec<D>& dx, const SearchInput<D>& in) {
  if (j <= i) return false;
  if ((*in.inv_mass)[i] == 0.0 && (*in.inv_mass)[j] == 0.0) return false;
  const double range = listing_range(i, j, in);
  return dx.squaredNorm() < range * range;
}

/// Surface gap between two spheres (negative when they overlap), one expression for
/// every search so that clearances come out the same bits.
template <int D>
inline double surface_gap(const Vec<D>& xi, const Vec<D>& xj, double ri, double rj) {
  return std::sqrt(Vec<D>(xi - xj).squaredNorm()) - ri - rj;
}

/// Both searches need the same room along a periodic axis: at least 3 interaction ranges
/// (2 r_max + skin), so that a particle meets one image of each neighbour and the cell
/// list has 3 cells. One rule for both, so a scene valid for one is valid for the other.
template <int D>
inline void require_periodic_room(const Domain<D>& dom, double reach) {
  for (int k = 0; k < D; ++k)
    if (dom.periodic(k))
      require(std::floor(dom.length(k) / reach) >= 3, "periodic axis ", k, " is ", dom.length(k),
              " m long: it must be at least 3 interaction ranges (3 x (2 r_max + skin) = ", 3 * reach, " m)");
}

/// The start every search shares: the rows cleared for the particles, and the reach
/// 2 r_max + skin checked against the periodic axes. No value without particles.
template <int D>
inline std::optional<double> start_build(const SearchInput<D>& in, PairRows& out) {
  const auto& rad = *in.radius;
  out.clear(rad.size());
  if (rad.empty()) return std::nullopt;
  const double reach = 2 * *std::max_element(rad.begin(), rad.end()) + in.skin;
  require_periodic_room(*in.domain, reach);
  return reach;
}

namespace detail {
// Insertion sort of one short row by partner index (rows hold ~10 entries).
inline void sort_row(std::uint32_t* j, std::uint8_t* img, std::size_t n) {
  for (std::size_t a = 1; a < n; ++a) {
    const std::uint32_t kj = j[a];
    const std::uint8_t ki = img ? img[a] : 0;
    std::size_t b = a;
    while (b > 0 && j[b - 1] > kj) {
      j[b] = j[b - 1];
      if (img) img[b] = img[b - 1];
      --b;
    }
    j[b] = kj;
    if (img) img[b] = ki;
  }
}
}  // namespace detail

}  // namespace grainline::neighbor
