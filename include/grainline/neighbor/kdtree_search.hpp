#pragma once
// Pair search with a nanoflann k-d tree: one radius query per particle (plus image
// queries near periodic faces). Gives exactly the rows of the cell list; it is the method
// for static packings and scattered particles, and the reference the cell list is checked
// against.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "grainline/neighbor/kdtree.hpp"
#include "grainline/neighbor/pair_list.hpp"

namespace grainline::neighbor {

template <int D>
class KdTreeSearch {
 public:
  static constexpr const char* name = "kd-tree";

  void build(const SearchInput<D>& in, PairRows& out) {
    const auto started = start_build(in, out);
    if (!started) return;
    const double reach = *started;
    const auto& x = *in.x;
    const auto& dom = *in.domain;
    const std::size_t n = x.size();
    const bool periodic = dom.any_periodic();
    KdTree<D> tree(x);
    const ImageShifts<D> shifts(dom);

    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t first = out.partner.size();
      // Image offsets for this particle: per periodic axis, none, or -L near the top face
      // (its neighbours across it sit near the bottom), +L near the bottom face.
      std::array<int, D> opt{};
      for (int k = 0; k < D; ++k) {
        opt[k] = 0;
        if (!dom.periodic(k)) continue;
        if (dom.hi[k] - x[i][k] < reach) opt[k] = -1;
        else if (x[i][k] - dom.lo[k] < reach) opt[k] = +1;
      }
      constexpr int combos = 1 << D;
      for (int m = 0; m < combos; ++m) {
        bool ok = true;
        Vec<D> q = x[i];
        int code = 0;
        for (int k = 0; k < D; ++k) {
          if (!(m >> k & 1)) continue;
          if (opt[k] == 0) { ok = false; break; }
          q[k] += opt[k] * dom.length(k);
          // query at x_i + s finds j near x_i + s: j's nearest image to i is x_j - s.
          code += ImageShifts<D>::digit_code(k, -opt[k]);
        }
        if (!ok) continue;
        tree.for_each_within(q, reach, [&](std::uint32_t j, double) {
          if (candidate_pair<D>(i, j, Vec<D>(x[i] - (x[j] + shifts.shift[code])), in)) {
            out.partner.push_back(j);
            if (periodic) out.image.push_back(static_cast<std::uint8_t>(code));
          }
        });
      }
      detail::sort_row(out.partner.data() + first, periodic ? out.image.data() + first : nullptr,
                       out.partner.size() - first);
      out.row.push_back(static_cast<std::uint32_t>(out.partner.size()));
    }
  }
};

}  // namespace grainline::neighbor
