#pragma once
// Which particles an integrator has to move. A particle that is fixed (1/m = 1/I = 0) and
// at rest (v = w = 0) is left where it is by every kick and drift, so the steppers skip it:
// a pile's rough base is 6-20 % of the particles of a 2D pour and a fifth of its passes
// over the particles at 1 000 grains. LAMMPS does the same (fix nve/sphere on the mobile
// group, fix freeze on the base). Skipping is exact: x + dt 0 = x and 0 + h 0 f = 0 in
// IEEE arithmetic, so the trajectory is the same bit for bit.
//
// A fixed particle given a velocity (through particles_mut()) moves at that velocity, as
// before: it is a mover.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "grainline/particles/particle_set.hpp"

namespace grainline::integrate {

/// Index run [begin, end).
using IndexRun = std::array<std::uint32_t, 2>;

/// The particles as runs of movers and runs of still ones (both in index order).
struct Movers {
  std::vector<IndexRun> moving;
  std::vector<IndexRun> still;

  template <int D>
  static bool is_still(const ParticleSet<D>& p, std::size_t i) {
    return p.inv_mass[i] == 0.0 && p.inv_inertia[i] == 0.0 && p.v[i].squaredNorm() == 0.0 &&
           DimTraits<D>::spin_norm2(p.w[i]) == 0.0;
  }

  /// A still run shorter than this is moved with its neighbours (moving a still particle
  /// changes none of its bits): a run boundary costs more than a few particles. (A
  /// cell-sorted pile's base is interleaved with the lowest grains: one run each.)
  static constexpr std::uint32_t k_min_still_run = 8;

  template <int D>
  void find(const ParticleSet<D>& p) {
    moving.clear();
    still.clear();
    const auto n = static_cast<std::uint32_t>(p.size());
    for (std::uint32_t b = 0; b < n;) {
      const bool s = is_still(p, b);
      std::uint32_t e = b + 1;
      while (e < n && is_still(p, e) == s) ++e;
      if (s && e - b >= k_min_still_run) still.push_back({b, e});
      else if (!moving.empty() && moving.back()[1] == b) moving.back()[1] = e;  // joins the run before
      else moving.push_back({b, e});
      b = e;
    }
  }
};

/// Calls f(i) for every index of the runs, in order; or f.run(begin, end) for each run,
/// when f has it (a hook that does several particles at a time).
template <class F>
inline void for_each_in(std::span<const IndexRun> runs, F&& f) {
  for (const IndexRun r : runs) {  // (by value: stores through f cannot move the bounds)
    if constexpr (requires { f.run(std::size_t{}, std::size_t{}); }) f.run(r[0], r[1]);
    else
      for (std::size_t i = r[0], e = r[1]; i < e; ++i) f(i);
  }
}

}  // namespace grainline::integrate
