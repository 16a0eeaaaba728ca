#pragma once
// The displacement field S = r(t + dt) - r(t) and the layering order (SPEC §6, paper
// Supp. Note 4): what the time-evolution videos draw. A Snapshot is the positions of a
// packing at one time, by particle id; two snapshots matched by id give S per particle,
// binned like every other field.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

/// Positions of a packing at one time, keyed by a particle id that is stable across
/// snapshots (the insertion order for grainline's packings, the atom id for LAMMPS).
template <int D>
struct Snapshot {
  double time = 0;  // s
  std::vector<std::uint64_t> ids;
  std::vector<Vec<D>> position;

  std::size_t size() const { return ids.size(); }

  /// Throws grainline::Error on length mismatch, a non-finite time or position, or a
  /// repeated id.
  void validate() const {
    require(std::isfinite(time), "Snapshot: time is not finite");
    require(ids.size() == position.size(), "Snapshot: ", ids.size(), " ids but ",
            position.size(), " positions");
    for (std::size_t i = 0; i < position.size(); ++i)
      require(all_finite<D>(position[i]), "Snapshot: particle ", ids[i],
              " has a non-finite position");
    std::vector<std::uint64_t> sorted(ids);
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    require(dup == sorted.end(), "Snapshot: particle id ", dup == sorted.end() ? 0 : *dup,
            " appears twice; ids must identify particles");
  }

  /// The snapshot of a network at `time`, with the insertion order as the id.
  static Snapshot of(const ContactNetwork<D>& net, double time) {
    Snapshot s;
    s.time = time;
    s.ids = net.order;
    s.position = net.position;
    s.validate();
    return s;
  }
};

/// S = r(after) - r(before) of the particles present in both snapshots, sorted by id.
template <int D>
struct Displacements {
  double dt = 0;  // after.time - before.time
  std::vector<std::uint64_t> ids;
  std::vector<Vec<D>> start;  // r(t)
  std::vector<Vec<D>> end;    // r(t + dt)
  std::vector<Vec<D>> s;      // end - start
  std::size_t only_before = 0;  // particles that left (lost, removed) in between
  std::size_t only_after = 0;   // particles inserted in between
  std::size_t size() const { return ids.size(); }
};

/// Matches two snapshots by id. O(n log n).
template <int D>
Displacements<D> displacement(const Snapshot<D>& before, const Snapshot<D>& after) {
  before.validate();
  after.validate();
  require(after.time >= before.time, "displacement: the 'after' snapshot (t = ", after.time,
          ") is earlier than the 'before' one (t = ", before.time, ")");
  auto by_id = [](const Snapshot<D>& s) {
    std::vector<std::size_t> idx(s.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.ids[a] < s.ids[b]; });
    return idx;
  };
  const auto ib = by_id(before), ia = by_id(after);
  Displacements<D> out;
  out.dt = after.time - before.time;
  std::size_t i = 0, j = 0;
  while (i < ib.size() && j < ia.size()) {
    const std::uint64_t a = before.ids[ib[i]], b = after.ids[ia[j]];
    if (a < b) {
      ++out.only_before;
      ++i;
    } else if (b < a) {
      ++out.only_after;
      ++j;
    } else {
      out.ids.push_back(a);
      out.start.push_back(before.position[ib[i]]);
      out.end.push_back(after.position[ia[j]]);
      out.s.push_back(out.end.back() - out.start.back());
      ++i;
      ++j;
    }
  }
  out.only_before += ib.size() - i;
  out.only_after += ia.size() - j;
  return out;
}

/// Where a displacement is binned [reading: the paper does not say; `start` puts S where
/// the particle was, so the field at a cell says how the material there moved next].
enum class BinAt : std::uint8_t { start, end, midpoint };

/// Bins the displacements as one realization of a vector field, then closes it.
template <class FieldT, int D>
std::size_t bin_displacements(FieldT& field, const Displacements<D>& d, BinAt at = BinAt::start) {
  static_assert(FieldT::space_dim == D && FieldT::value_dim == FieldT::dim,
                "bin_displacements: a vector field over the snapshots' dimension is needed");
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Vec<D> x = at == BinAt::start ? d.start[i]
                     : at == BinAt::end ? d.end[i]
                                        : Vec<D>(0.5 * (d.start[i] + d.end[i]));
    field.add(x, d.s[i]);
  }
  field.end_realization();
  return d.size();
}

/// Layering order of each particle: its insertion order divided by the largest one
/// (paper Supp. Note 4: "time of deposition scaled by the maximum particle ID"), in (0, 1].
template <int D>
std::vector<double> layering_order(const ContactNetwork<D>& net) {
  require(net.order.size() == net.size(), "layering_order: the network has ", net.order.size(),
          " orders for ", net.size(), " particles");
  std::uint64_t top = 0;
  for (auto o : net.order) top = std::max(top, o);
  std::vector<double> out(net.size(), 0.0);
  if (top == 0) return out;  // every order 0: no layering information
  for (std::size_t i = 0; i < net.size(); ++i)
    out[i] = static_cast<double>(net.order[i]) / static_cast<double>(top);
  return out;
}

// ---------------------------------------------------------------------------------------
// Drawing S as in Supp. Note 4: streamlines only where |S| >= 0.01 d_p; the background is
// log10(|S| / d_p) with |S| clipped to [0.01, 100] d_p, i.e. colour values in [-2, 2].

inline constexpr double k_displacement_shown = 0.01;    // |S| / d_p at and above which S is drawn
inline constexpr double k_displacement_clip_lo = 0.01;  // |S| / d_p colour range
inline constexpr double k_displacement_clip_hi = 100.0;

/// True where S is drawn: |S| >= 0.01 d_p.
inline bool displacement_shown(double magnitude, double d_p) {
  return magnitude >= k_displacement_shown * d_p;
}

/// log10(|S| / d_p) with |S| / d_p clipped to [0.01, 100]: in [-2, 2]. NaN stays NaN (an
/// empty cell has no colour).
inline double displacement_colour(double magnitude, double d_p) {
  require(d_p > 0, "displacement_colour: d_p must be > 0");
  if (std::isnan(magnitude)) return magnitude;
  const double r = std::clamp(magnitude / d_p, k_displacement_clip_lo, k_displacement_clip_hi);
  return std::log10(r);
}

/// Per cell of a displacement field: |mean S|, whether it is drawn, and its colour.
struct DisplacementMap {
  std::vector<double> magnitude;  // |mean S| (NaN for empty cells)
  std::vector<std::uint8_t> shown;
  std::vector<double> colour;     // in [-2, 2], NaN for empty cells
};

template <class FieldT>
DisplacementMap displacement_map(const FieldT& field, double d_p) {
  static_assert(FieldT::value_dim == FieldT::dim, "displacement_map: needs a vector field");
  DisplacementMap m;
  m.magnitude.resize(field.size());
  m.shown.resize(field.size());
  m.colour.resize(field.size());
  for (std::size_t c = 0; c < field.size(); ++c) {
    const double mag = field.count(c) > 0 ? field.mean(c).norm()
                                          : std::numeric_limits<double>::quiet_NaN();
    m.magnitude[c] = mag;
    m.shown[c] = !std::isnan(mag) && displacement_shown(mag, d_p);
    m.colour[c] = displacement_colour(mag, d_p);
  }
  return m;
}

}  // namespace grainline::analysis
