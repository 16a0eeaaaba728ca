#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// How far each particle may move before the neighbour list must be rebuilt. The skin rule
// allows half the skin to everyone. With free flight (SimulationOptions::free_flight) a
// particle may move half its clearance: the smallest gap to a particle or wall it is not
// listed with (>= skin by the list's definition) and to a removal bound, capped at one
// interaction range 2 r_max + skin. Exact: an unlisted pair's two clearances are each at
// most its gap, so the two moves together cannot close it; listed pairs are evaluated every
// step anyway. Cell list in a domain without periodic axes only (the skin rule elsewhere).
// A fast grain also gets an extra reach (request()): it is listed with everything within
// its skin plus that reach, so a grain falling a skin from its neighbours (a pour's stream)
// may still fly ~k_flight_steps steps; listing more pairs cannot miss a contact.
#include <algorithm>
#include <cmath>
#include <vector>

#include "grainline/engine/options.hpp"
#include "grainline/neighbor/cell_list.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

template <int D>
class MoveAllowance {
 public:
  using Clearances = typename neighbor::CellList<D>::Clearances;

  static bool applies(const SimulationOptions<D>& o, const ParticleSet<D>& p) {
    return o.free_flight && o.neighbor == NeighborMethod::cell_list && !o.domain.any_periodic() && !p.empty();
  }

  /// One interaction range, 2 r_max + skin: how far a clearance is searched.
  static double horizon(const SimulationOptions<D>& o, const ParticleSet<D>& p) {
    return 2 * *std::max_element(p.radius.begin(), p.radius.end()) + o.skin;
  }
  /// The largest extra reach, r_max + skin/2: the search's 5^D block holds its partners.
  static double extra_cap(const SimulationOptions<D>& o, const ParticleSet<D>& p) {
    return *std::max_element(p.radius.begin(), p.radius.end()) + 0.5 * o.skin;
  }

  /// Steps of flight at its current speed that a fast grain's extra reach is sized for
  /// (2 000-grain pour (a), seed 1: 800 with the refine below at 2 000 took the rebuilds
  /// from 10 810 to 7 263; docs/performance.md, "Longer flight").
  static constexpr double k_flight_steps = 800;
  /// A grain whose bound is the searched block's edge is searched further (refine) when it
  /// would reach that bound within this many steps at its current speed (at 200, every fast
  /// grain left unrefined triggered a rebuild after ~200 steps).
  static constexpr double k_refine_steps = 2000;

  /// What the coming cell-list build should fill (nullptr: the skin rule needs nothing),
  /// with each grain's extra reach: a grain that would cross half the skin in fewer than
  /// k_flight_steps steps lists its neighbours up to 2 k_flight_steps |v| dt - skin further
  /// (at most r_max + skin/2, what the search's 5^D block holds), so that its clearance, and
  /// its allowance, cover that many steps of flight beside the grains it falls with.
  Clearances* request(const SimulationOptions<D>& o, const ParticleSet<D>& p, double dt) {
    if (!applies(o, p)) return nullptr;
    clearances_.horizon = horizon(o, p);
    const double cap = extra_cap(o, p);
    auto& e = clearances_.extra;
    e.assign(p.size(), 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.is_fixed(i)) continue;
      const double want = 2 * k_flight_steps * dt * p.v[i].norm() - o.skin;
      if (want > 0) e[i] = std::min(want, cap);
    }
    return &clearances_;
  }

  /// The extra reaches of the last build (a checkpoint keeps them: the list was made with them).
  const std::vector<double>& extra_reach() const { return clearances_.extra; }
  std::vector<double>& extra_reach() { return clearances_.extra; }

  /// After the build at positions `at` (the rebuild positions): the squared allowances.
  template <class Walls>
  void set(const ParticleSet<D>& p, const std::vector<Vec<D>>& at, const SimulationOptions<D>& o, double dt,
           const neighbor::CellList<D>& cells, const Walls& walls) {
    const std::size_t n = p.size();
    const double skin = o.skin;
    allow2_.assign(n, 0.25 * skin * skin);
    if (!applies(o, p) || !cells.bounded()) return;
    auto& cl = clearances_;
    walls.lower_to_clearance(p, at, cl.gap);
    const neighbor::SearchInput<D> in{&at, &p.radius, &p.inv_mass, skin, &o.domain};
    for (std::size_t i = 0; i < n; ++i) {
      if (p.is_fixed(i) && p.v[i].squaredNorm() == 0) continue;  // never moves
      // Where the searched block, not a neighbour, set the bound, search further, but
      // only for a grain fast enough to use it (within k_refine_steps of its bound).
      if (cl.block_limited[i]) {
        if (k_refine_steps * dt * p.v[i].norm() > 0.5 * cl.gap[i]) cells.refine(in, i, cl);
        if (walls.size()) walls.lower_one(p, at, static_cast<std::uint32_t>(i), cl.gap);
      }
      double c = cl.gap[i];
      // A leaver is removed at a rebuild: never let a grain fly far past a removal bound.
      for (int k = 0; k < D; ++k)
        if (o.domain.bound[k] == Bound::remove)
          c = std::min(c, std::max(skin, std::min(at[i][k] - o.domain.lo[k], o.domain.hi[k] - at[i][k])));
      if (c > skin) allow2_[i] = 0.25 * c * c;
    }
  }

  /// A checkpoint stores no allowances (they derive from the list and its positions): the
  /// search's grid is remade on `at` and they are set again, the same bits as at the save.
  template <class Walls>
  void restore(const ParticleSet<D>& p, const std::vector<Vec<D>>& at, const SimulationOptions<D>& o, double dt,
               neighbor::CellList<D>& cells, const Walls& walls) {
    if (applies(o, p)) {
      Clearances* cl = &clearances_;
      cl->horizon = horizon(o, p);
      neighbor::PairRows scratch;
      const neighbor::SearchInput<D> in{&at, &p.radius, &p.inv_mass, o.skin, &o.domain};
      cells.build(in, scratch, cl);
    }
    set(p, at, o, dt, cells, walls);
  }

  /// Squared move allowed to each particle since the last rebuild.
  const double* squared() const { return allow2_.data(); }
  std::size_t size() const { return allow2_.size(); }

 private:
  std::vector<double> allow2_;
  Clearances clearances_;  // of the last build
};

}  // namespace grainline::engine
