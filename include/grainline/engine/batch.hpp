#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// Moving a batch of contacts between the engine's arrays and the law's SIMD lanes
// (contact::LaneContact<T, D>, T = double for one contact or lanes::Batch for W of them).
// Two backends with the same arithmetic in the same order, so the same bits:
//   - element by element (any width: the scalar path, SSE2, AVX-512, sleep, threads);
//   - whole records with AVX and 4 lanes (engine/batch_x86.hpp).
// `k_whole_records<...>` picks the second where it applies.
#include <cstdint>
#include <type_traits>

#include "grainline/contact/lanes.hpp"
#include "grainline/contact/lanes_x86.hpp"
#include "grainline/contact/spring_dashpot.hpp"
#include "grainline/engine/records.hpp"
#include "grainline/neighbor/pair_list.hpp"

namespace grainline::engine {

/// The arrays a force pass reads and writes, as raw pointers (the hot loops must not
/// reload a vector's base pointer after every store).
template <int D, class Law>
struct BatchArrays {
  using State = typename Law::template State<D>;
  using Coefficients = typename Law::Coefficients;
  const std::uint32_t* slots;    // pair index of each contact of the pass
  const std::uint32_t* owner;    // first particle of each pair
  const std::uint32_t* partner;  // second particle of each pair
  const std::uint8_t* image;     // periodic image code of each pair (periodic domains)
  const Where<D>* where;
  const Motion<D>* motion;
  const Coefficients* coef;
  State* history;                // nullptr for a law without state
  Vec<D>* force;
  Spin<D>* torque;
  Accumulator* acc;              // where the AVX write-back adds (k_accumulates), else nullptr
};

/// What a batch gathers besides the law's inputs: the branch vector x_i - x_j and the radii.
template <class T, int D>
struct BatchGeometry {
  T dx[D], ri, rj;
};

/// True where the AVX backend moves whole records (its layout assumptions hold).
template <int D, class Law, class T, int W>
inline constexpr bool k_whole_records =
    lanes::x86::k_enabled && W == 4 && std::is_same_v<T, lanes::Batch> && sizeof(Where<D>) == 32 &&
    sizeof(Motion<D>) == (D == 2 ? 32 : 48) &&
    (std::is_empty_v<typename Law::template State<D>> ||
     sizeof(typename Law::template State<D>) == D * sizeof(double));

/// True where the AVX write-back adds a contact's force and torque to Accumulator rows
/// (3D frictional laws: engine/records.hpp).
template <int D, class Law, class T, int W, bool Sleep>
inline constexpr bool k_accumulates = D == 3 && k_whole_records<D, Law, T, W> && !Sleep && Law::frictional;

/// Element by element: contacts b .. b+W-1 to the lanes of T (through staging arrays).
template <int D, class Law, class T, int W, bool Periodic>
GRAINLINE_INLINE void gather_elementwise(const BatchArrays<D, Law>& a, std::size_t b,
                                         const neighbor::ImageShifts<D>& shifts, BatchGeometry<T, D>& g,
                                         contact::LaneContact<T, D>& c) {
  using State = typename Law::template State<D>;
  constexpr bool has_state = !std::is_empty_v<State>;
  constexpr int S = contact::LaneContact<T, D>::spin_dim;
  alignas(64) double dx[D][W], vr[D][W], wr[S][W], ra[W], rb[W], cn[W], ct[W], re[W], xi[D][W];
  const std::uint32_t* __restrict slots = a.slots;
  const Where<D>* __restrict pk = a.where;
  const Motion<D>* __restrict mo = a.motion;
  const auto* __restrict coef = a.coef;
  const State* __restrict state = a.history;
  for (int l = 0; l < W; ++l) {
    const std::uint32_t q = slots[b + l], i = a.owner[q], j = a.partner[q];
    const Where<D>& pi = pk[i];
    const Where<D>& pj = pk[j];
    const Motion<D>& mi = mo[i];
    const Motion<D>& mj = mo[j];
    Vec<D> d = pi.x - pj.x;
    if constexpr (Periodic) d -= shifts.shift[a.image[q]];
    const Vec<D> vv = mi.v - mj.v;
    for (int k = 0; k < D; ++k) {
      dx[k][l] = d[k];
      vr[k][l] = vv[k];
    }
    if constexpr (D == 2) wr[0][l] = mi.rw + mj.rw;
    else {
      const Vec3 ws = mi.rw + mj.rw;
      for (int k = 0; k < 3; ++k) wr[k][l] = ws[k];
    }
    ra[l] = pi.r;
    rb[l] = pj.r;
    const auto& cf = coef[q];
    cn[l] = cf.cn;
    ct[l] = cf.ct;
    if constexpr (Law::needs_r_eff) re[l] = cf.r_eff;
    else re[l] = 0;
    for (int k = 0; k < D; ++k) {
      if constexpr (has_state) xi[k][l] = state[q][k];
      else xi[k][l] = 0;
    }
  }
  auto load = [](const double* p) {
    if constexpr (std::is_same_v<T, double>) return *p;
    else return T(p, lanes::stdx::vector_aligned);
  };
  for (int k = 0; k < D; ++k) {
    g.dx[k] = load(dx[k]);
    c.v[k] = load(vr[k]);
    c.xi[k] = load(xi[k]);
  }
  for (int k = 0; k < S; ++k) c.w[k] = load(wr[k]);
  g.ri = load(ra);
  g.rj = load(rb);
  c.cn = load(cn);
  c.ct = load(ct);
  c.r_eff = load(re);
}

}  // namespace grainline::engine

#include "grainline/engine/batch_x86.hpp"
