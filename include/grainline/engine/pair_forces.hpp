#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// The pair-force loop, written once over a contact law's kernel (Law::kernel<T, D>, T =
// double or a batch of SIMD lanes), in three passes:
//   1. find the pairs in contact (and reset the histories of those that are not),
//   2. evaluate the contacts in batches of lanes,
//   3. add each batch's forces to the particles in contact order (one fixed summation order).
// The kernel is branch-free, so a lane computes exactly what a scalar would: every lane
// width and instruction set gives the same bits. One thread: a second one inside a run did
// not pay (docs/performance.md); ensembles use the cores instead.
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "grainline/contact/lanes.hpp"
#include "grainline/contact/spring_dashpot.hpp"
#include "grainline/engine/batch.hpp"
#include "grainline/engine/contact_store.hpp"
#include "grainline/engine/records.hpp"
#include "grainline/engine/sleep.hpp"
#include "grainline/neighbor/pair_list.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

/// The deepest overlap of a force pass, relative to the smaller radius, and who made it.
struct OverlapWatch {
  double worst = 0;
  std::size_t i = 0, j = 0;  // j >= particles: a plane wall
  void note(double ratio, std::size_t a, std::size_t b) {
    if (ratio > worst) {
      worst = ratio;
      i = a;
      j = b;
    }
  }
};

/// What one pass reads and writes: the engine's parts, by reference.
template <int D, class Law>
struct PairPass {
  ParticleSet<D>& p;
  ContactStore<D, Law>& store;
  SleepTracker<D>& sleep;
  const Law& law;
  const neighbor::ImageShifts<D>& shifts;
  double dt;                    // 0: evaluate without advancing the histories
  double max_overlap_fraction;  // overlaps above this share of the smaller radius are noted
  contact::DissipationLedger& ledger;
  OverlapWatch& overlap;
  bool rows_set = false;  // the drift pass reset the Accumulator rows (rows_for_drift), not f and torque
};

/// The options a pass's instantiation depends on.
struct PassSwitches {
  bool periodic;  // the domain has a periodic axis (pairs carry an image)
  bool ledger;    // the dissipation is booked (one contact a batch)
  bool sleep;     // settled work is skipped (SleepOptions)
  bool one_lane;  // ContactBatching::scalar
  bool prefetch;  // each contact's data asked for ahead (SimulationOptions::prefetch_from_particles;
                  // the SIMD pass without sleep only)
};

template <int D, class Law>
class PairForceLoop {
 public:
  using State = typename Law::template State<D>;
  static constexpr bool k_has_state = !std::is_empty_v<State>;

  /// The particle records the loop reads (refreshed by the engine's drift pass).
  std::vector<Where<D>> where;
  std::vector<Motion<D>> motion;

  /// Calls f(ContactSlot) for every contact evaluated at the last pass.
  template <class F>
  void for_each_evaluated(const ContactStore<D, Law>& store, F&& f) const {
    for (std::size_t k = 0; k < slot_count_; ++k) f(pair_at(store, slots_[k]));
  }

  /// Whether a pass with these switches adds into Accumulator rows (the instantiation run()
  /// picks for them does).
  static constexpr bool accumulates(const PassSwitches& s) {
    return instantiation_for(s, []<bool Periodic, bool Ledger, bool Sleep, int W, bool Prefetch>() {
      return k_accumulates<D, Law, std::conditional_t<W == 1, double, lanes::Batch>, W, Sleep>;
    });
  }
  /// The rows the drift pass resets for the coming pass (nullptr: it resets f and torque).
  Accumulator* rows_for_drift(std::size_t n, const PassSwitches& s) {
    if (!accumulates(s)) return nullptr;
    if (acc_.size() < n) acc_.resize(n);
    return acc_.data();
  }
  /// The rows' forces and torques to the particles: after the contacts, and before a
  /// rebuild reorders the particles when the drift pass reset the rows.
  void rows_to_forces(ParticleSet<D>& p) const {
#if defined(__AVX__)
    if constexpr (D == 3) {
      double* __restrict f = reinterpret_cast<double*>(p.f.data());
      double* __restrict t = reinterpret_cast<double*>(p.torque.data());
      const double* __restrict r = reinterpret_cast<const double*>(acc_.data());
      for (double* const end = f + 3 * p.size(); f != end; f += 3, t += 3, r += 8) {
        lanes::x86::store3(f, _mm256_load_pd(r));
        lanes::x86::store3(t, _mm256_load_pd(r + 4));
      }
    }
#endif
    (void)p;
  }

  /// One pass, in the instantiation for `s`: each switch gets its own, so the hot loop
  /// carries no test of an option that is off.
  std::size_t run(PairPass<D, Law>& cx, const PassSwitches& s) {
    return instantiation_for(s, [&]<bool Periodic, bool Ledger, bool Sleep, int W, bool Prefetch>() {
      return run<Periodic, Ledger, Sleep, W, Prefetch>(cx);
    });
  }
  /// f.operator()<Periodic, Ledger, Sleep, W, Prefetch>() for the switches: the ledger and
  /// one_lane take one lane a batch, the prefetch applies to the SIMD pass without sleep.
  template <class F>
  static constexpr decltype(auto) instantiation_for(const PassSwitches& s, F&& f) {
    constexpr int simd = lanes::k_width;
    auto with = [&]<bool Periodic>() -> decltype(auto) {
      if (s.ledger)
        return s.sleep ? f.template operator()<Periodic, true, true, 1, false>()
                       : f.template operator()<Periodic, true, false, 1, false>();
      if (s.one_lane)
        return s.sleep ? f.template operator()<Periodic, false, true, 1, false>()
                       : f.template operator()<Periodic, false, false, 1, false>();
      if (s.sleep) return f.template operator()<Periodic, false, true, simd, false>();
      return s.prefetch ? f.template operator()<Periodic, false, false, simd, true>()
                        : f.template operator()<Periodic, false, false, simd, false>();
    };
    return s.periodic ? with.template operator()<true>() : with.template operator()<false>();
  }

  /// One pass over the pair list: adds every pair contact's force and torques to the
  /// particles, advances (dt > 0) or keeps (dt = 0) the histories, and returns the
  /// number of contacts (evaluated and reused). W lanes a batch: 1 (plain doubles; the
  /// ledger needs per-contact energies) or lanes::k_width.
  template <bool Periodic, bool Ledger, bool Sleep, int W, bool Prefetch = false>
  std::size_t run(PairPass<D, Law>& cx) {
    static_assert(W == 1 || W == lanes::k_width, "a batch is one contact or the build's SIMD width");
    static_assert(!Ledger || W == 1, "the ledger books contacts one at a time");
    const std::size_t nc = find_contacts<Periodic, Ledger, Sleep, W, Prefetch>(cx);
    evaluate_contacts<Periodic, Ledger, Sleep, W, Prefetch>(cx, nc);
    return nc + cx.sleep.frozen_used;
  }

 private:
  // Pass 1: the candidates in contact go to slots_ (padded for the last batch), the
  // histories of the others are reset; contacts of two still particles reuse their force.
  template <bool Periodic, bool Ledger, bool Sleep, int W, bool Prefetch>
  std::size_t find_contacts(PairPass<D, Law>& cx) {
    const neighbor::ImageShifts<D>& shifts = cx.shifts;
    const Law& law = cx.law;
    // W spare slots: the last batch is padded with copies of the last contact, so the
    // gather needs no bounds test.
    if (slots_.size() < cx.store.pairs.pair_count() + W) slots_.resize(cx.store.pairs.pair_count() + W);
    cx.sleep.frozen_used = 0;
    if constexpr (Sleep) cx.sleep.prepare(cx.store.pairs.pair_count(), Law::frictional);
    std::uint32_t* __restrict slot = slots_.data();
    std::size_t nc = 0;
    // 3D without the ledger: the pairs out of contact are listed, reset after the search.
    constexpr bool list_misses = k_has_state && !(Ledger || D == 2);
    if (list_misses && misses_.size() < cx.store.pairs.pair_count() + 1) misses_.resize(cx.store.pairs.pair_count() + 1);
    [[maybe_unused]] std::uint32_t* __restrict miss = misses_.data();
    [[maybe_unused]] std::size_t nm = 0;
    const Where<D>* __restrict pk = where.data();
    const std::uint32_t* __restrict partner = cx.store.pairs.partner.data();
    const std::uint8_t* __restrict image = Periodic ? cx.store.pairs.image.data() : nullptr;
    // Hoisted: through cx.store.history the compiler reloads its base pointer after every store
    // (10 % of this function's samples in 3D).
    State* __restrict history = k_has_state ? cx.store.history.data() : nullptr;
    // (Testing the candidates four at a time on transposed records cut the instructions by
    // 10 % but not the time: measured, dropped.)
    const std::uint32_t* __restrict row = cx.store.pairs.row.data();
    const std::uint32_t n = static_cast<std::uint32_t>(cx.p.size());
    // Out of cache, the partner's record asked for 48 candidates ahead (as the evaluation
    // below does for its contacts); `pairs` bounds the look-ahead.
    [[maybe_unused]] const std::uint32_t pairs = row[n];
    for (std::uint32_t i = 0; i < n; ++i) {
      const Vec<D> xi = pk[i].x;
      const double ri = pk[i].r;
      for (std::uint32_t q = row[i]; q < row[i + 1]; ++q) {
        if constexpr (Prefetch)
          if (q + k_test_prefetch_ahead < pairs) __builtin_prefetch(pk + partner[q + k_test_prefetch_ahead]);
        const std::uint32_t j = partner[q];
        Vec<D> dx = xi - pk[j].x;
        if constexpr (Periodic) dx -= shifts.shift[image[q]];
        const double rs = ri + pk[j].r;
        const bool touching = dx.squaredNorm() < rs * rs;
        if (Sleep && touching) {
          // Two still particles (asleep or fixed): reuse the force they had.
          if (cx.sleep.still(i, cx.p) && cx.sleep.still(j, cx.p) && cx.sleep.frozen_ok[q]) {
            cx.p.f[i] += cx.sleep.frozen_f[q];
            cx.p.f[j] -= cx.sleep.frozen_f[q];
            if constexpr (Law::frictional) {
              cx.p.torque[i] -= pk[i].r * cx.sleep.frozen_t[q];
              cx.p.torque[j] -= pk[j].r * cx.sleep.frozen_t[q];
            }
            cx.sleep.note_frozen({i, j, q});
            continue;
          }
          cx.sleep.frozen_ok[q] = 0;
        }
        // Measured on the benchmark scenes (docs/performance.md): branch-free pays in 3D
        // (the branch: -18 %), the branch pays in 2D (branch-free: -33 %).
        if constexpr (Ledger || D == 2) {
          if (touching) slot[nc++] = q;
          else if constexpr (k_has_state) {
            // (Booked only with the ledger on: a running sum in memory is a chain of
            // store-to-load waits through every pair out of contact.)
            if constexpr (Ledger) cx.ledger.tangential += law.template released_energy<D>(history[q]);
            history[q] = State{};
          }
        } else {
          // Branch-free: always write the slot, count it only when touching; the pairs out
          // of contact go to a second list, whose histories are reset after the loop (as
          // LAMMPS does on separation). (Multiplying every history by `touching` here read
          // and wrote 24 bytes a candidate: the list is 2-3 % faster, same bits.)
          slot[nc] = q;
          nc += touching;
          if constexpr (list_misses) {
            miss[nm] = q;
            nm += !touching;
          }
        }
      }
    }
    if constexpr (list_misses)
      for (std::size_t k = 0; k < nm; ++k) history[miss[k]] = State{};
    if (nc)
      for (int l = 0; l < W; ++l) slot[nc + l] = slot[nc - 1];
    slot_count_ = nc;
    return nc;
  }

  // Out of cache (a box of 1e6 spheres) the partner's records and forces, and the pair's
  // history and coefficients, come from memory at every contact: asked for 32 contacts
  // ahead (eight 4-lane batches), they are there when the batch needs them. Nothing is computed from a prefetch
  // (the same bits); in cache the extra loads only cost (docs/performance.md).
  static constexpr std::size_t k_prefetch_ahead = 32;       // contacts
  static constexpr std::uint32_t k_test_prefetch_ahead = 48;  // candidate pairs (contact test)
  // A record whose size does not divide the cache line may straddle two: both are asked
  // for (the 3D motion record, force and torque; +8 % at 1e6 spheres). RW: 1 = for writing.
  template <int RW, class R>
  GRAINLINE_INLINE static void prefetch_record(const R* r) {
    __builtin_prefetch(r, RW);
    __builtin_prefetch(reinterpret_cast<const char*>(r + 1) - 1, RW);
  }
  template <int W>
  GRAINLINE_INLINE static void prefetch_batch(const BatchArrays<D, Law>& a, std::size_t b) {
    for (int l = 0; l < W; ++l) {
      const std::uint32_t q = a.slots[b + l], j = a.partner[q];
      if constexpr (k_has_state) __builtin_prefetch(a.history + q, 1);
      __builtin_prefetch(a.coef + q);
      __builtin_prefetch(a.where + j);
      prefetch_record<0>(a.motion + j);
      if (a.acc) {
        __builtin_prefetch(a.acc + j, 1);  // aligned to its size: one line
      } else {
        prefetch_record<1>(a.force + j);
        prefetch_record<1>(a.torque + j);
      }
    }
  }

  // Passes 2 and 3: the contacts in batches of W lanes, forces added in contact order.
  template <bool Periodic, bool Ledger, bool Sleep, int W, bool Prefetch>
  void evaluate_contacts(PairPass<D, Law>& cx, std::size_t nc) {
    using T = std::conditional_t<W == 1, double, lanes::Batch>;
    // What every batch reads, as locals (through cx any store of a force could alias them,
    // so the compiler would reload them batch after batch).
    const Law law = cx.law;
    const double dt = cx.dt, frac = cx.max_overlap_fraction;
    constexpr bool accumulates = k_accumulates<D, Law, T, W, Sleep>;
    if constexpr (accumulates)
      if (!cx.rows_set) forces_to_rows(cx.p);
    const BatchArrays<D, Law> arrays = batch_arrays<Periodic, accumulates>(cx);
    // Each batch adds its forces right away, in contact order. Full batches with the lane
    // count known at compile time (the write-back loops unroll without a test per lane),
    // then the short last one.
    std::size_t b = 0;
    if constexpr (k_pipelined<T, W, Sleep>) {
      // Software-pipelined: the geometry of the next batch (gather, square root, division:
      // the longest chain of a batch) is issued before this batch's law, so that the two
      // chains overlap; alone, a batch's law waited on its own square root and division
      // (+21 % particle-steps/s on the settled 2D pile, +8 % on the 3D box; the same bits).
      // Two staging buffers alternate, unrolled twice: copying one into the other went
      // through memory (+20 % instructions).
      Staged<T> A, B;
      if (nc >= W) stage_geometry<Periodic>(arrays, cx.shifts, 0, A);
      for (; b + 2 * W <= nc; b += 2 * W) {
        stage_geometry<Periodic>(arrays, cx.shifts, b + W, B);
        finish_batch<true, Prefetch>(cx, arrays, law, dt, frac, b, W, nc, A);
        if (b + 3 * W <= nc) stage_geometry<Periodic>(arrays, cx.shifts, b + 2 * W, A);
        finish_batch<true, Prefetch>(cx, arrays, law, dt, frac, b + W, W, nc, B);
      }
      if (b + W <= nc) {
        finish_batch<true, Prefetch>(cx, arrays, law, dt, frac, b, W, nc, A);
        b += W;
      }
      if (b < nc) {
        stage_geometry<Periodic>(arrays, cx.shifts, b, A);
        finish_batch<false, false>(cx, arrays, law, dt, frac, b, nc - b, nc, A);
      }
    } else {
      for (; b + W <= nc; b += W) {
        if constexpr (Prefetch)
          if (b + k_prefetch_ahead + W <= nc) prefetch_batch<W>(arrays, b + k_prefetch_ahead);
        evaluate_batch<T, W, Periodic, Ledger, Sleep, true>(cx, arrays, law, dt, frac, b, W);
      }
      if (b < nc) evaluate_batch<T, W, Periodic, Ledger, Sleep, false>(cx, arrays, law, dt, frac, b, nc - b);
    }
    if constexpr (accumulates) rows_to_forces(cx.p);
  }

  // The particles' forces and torques (their resets, so far) into the Accumulator rows
  // (k_accumulates: 3D with AVX; rows_to_forces, above, is the way back). Walking pointers:
  // with indices GCC spent most of these loops on addresses.
  void forces_to_rows(const ParticleSet<D>& p) {
    if (acc_.size() < p.size()) acc_.resize(p.size());
#if defined(__AVX__)
    if constexpr (D == 3) {
      const double* __restrict f = reinterpret_cast<const double*>(p.f.data());
      const double* __restrict t = reinterpret_cast<const double*>(p.torque.data());
      double* __restrict r = reinterpret_cast<double*>(acc_.data());
      for (const double* const end = f + 3 * p.size(); f != end; f += 3, t += 3, r += 8) {
        _mm256_store_pd(r, lanes::x86::load3(f));
        _mm256_store_pd(r + 4, lanes::x86::load3(t));
      }
    }
#endif
  }
  // What a batch hands back to the particles: the force on i, the torques r_i n x F_t and
  // r_j n x F_t (subtracted from both), and n x F_t (what a frozen contact keeps).
  template <class T>
  struct BatchResults {
    static constexpr int S = contact::LaneContact<T, D>::spin_dim;
    T force[D], torque_i[S], torque_j[S], n_cross_ft[S];
  };

  // Contacts b .. b+count-1 of slots_ in the lanes of T (count <= W; missing lanes read
  // the padding copies of the last contact and are not written back): the passes that
  // are not pipelined (one lane, the ledger, sleep, no AVX).
  template <class T, int W, bool Periodic, bool Ledger, bool Sleep, bool Full>
  GRAINLINE_INLINE void evaluate_batch(PairPass<D, Law>& cx, const BatchArrays<D, Law>& arrays, const Law& law,
                                       double dt, double frac, std::size_t b, std::size_t count_) {
    const std::size_t count = Full ? W : count_;
    BatchGeometry<T, D> g;
    contact::LaneContact<T, D> c;
    if constexpr (k_whole_records<D, Law, T, W>) gather4<D, Law, Periodic>(arrays, b, cx.shifts, g, c);
    else gather_elementwise<D, Law, T, W, Periodic>(arrays, b, cx.shifts, g, c);
    normal_and_overlap(g, c);
    [[maybe_unused]] double u_before = 0;
    if constexpr (Ledger) u_before = law.template tangential_spring_energy<D>(c);
    BatchResults<T> res;
    T rmin;
    const bool deep = law_and_forces(law, c, dt, frac, g.ri, g.rj, res, rmin);
    write_back_elementwise<T, W, Sleep>(cx, arrays, b, count, c, res, rmin, deep, frac);
    if constexpr (Ledger) law.template book_dissipation<D>(c, u_before, dt, cx.ledger);
  }

  // The pipelined pass (AVX whole records, no sleep, no ledger): a batch in two halves.
  template <class T, int W, bool Sleep>
  static constexpr bool k_pipelined = k_whole_records<D, Law, T, W> && !Sleep;
  // What the first half hands to the second: the unit normal, the overlap and the radii
  // (the branch vector is not needed after the normal).
  template <class T>
  struct Staged {
    T n[D], overlap, ri, rj;
  };
  template <bool Periodic, class T>
  GRAINLINE_INLINE static void stage_geometry(const BatchArrays<D, Law>& arrays, const neighbor::ImageShifts<D>& shifts,
                                              std::size_t b, Staged<T>& s) {
    BatchGeometry<T, D> g;
    gather_where4<D, Law, Periodic>(arrays, b, shifts, g);
    contact::LaneContact<T, D> c;
    normal_and_overlap(g, c);
    for (int a = 0; a < D; ++a) s.n[a] = c.n[a];
    s.overlap = c.overlap;
    s.ri = g.ri;
    s.rj = g.rj;
  }
  // The second half: the rest of the gather, the law, the write-back (count contacts).
  template <bool Full, bool Prefetch, class T>
  GRAINLINE_INLINE void finish_batch(PairPass<D, Law>& cx, const BatchArrays<D, Law>& arrays, const Law& law,
                                     double dt, double frac, std::size_t b, std::size_t count, std::size_t nc,
                                     const Staged<T>& s) {
    if constexpr (Prefetch)
      if (b + k_prefetch_ahead + 4 <= nc) prefetch_batch<4>(arrays, b + k_prefetch_ahead);
    contact::LaneContact<T, D> c;
    for (int a = 0; a < D; ++a) c.n[a] = s.n[a];
    c.overlap = s.overlap;
    gather_motion4<D, Law>(arrays, b, c);
    BatchResults<T> res;
    T rmin;
    const bool deep = law_and_forces(law, c, dt, frac, s.ri, s.rj, res, rmin);
    scatter4<D, Law, Full>(arrays, b, count, res.force, res.torque_i, res.torque_j, c.xi, c.overlap, rmin, deep, frac,
                           [&](double ratio, std::uint32_t i, std::uint32_t j) { cx.overlap.note(ratio, i, j); });
  }

  // The unit normal (from j to i) and the overlap r_i + r_j - |x_i - x_j| of every lane.
  template <class T>
  GRAINLINE_INLINE static void normal_and_overlap(const BatchGeometry<T, D>& g, contact::LaneContact<T, D>& c) {
    T rsq = T(0.0);
    for (int a = 0; a < D; ++a) rsq += g.dx[a] * g.dx[a];
    const T r = lanes::sqrt(rsq);
    const T rinv = T(1.0) / r;
    for (int a = 0; a < D; ++a) c.n[a] = g.dx[a] * rinv;
    c.overlap = (g.ri + g.rj) - r;
  }

  // The law on a gathered batch and the force and torques it gives (both passes); rmin the
  // smaller radius of each lane. True when some lane is past the overlap limit: the guard
  // then looks at single contacts.
  template <class T>
  GRAINLINE_INLINE static bool law_and_forces(const Law& law, contact::LaneContact<T, D>& c, double dt, double frac,
                                              const T& ri, const T& rj, BatchResults<T>& res, T& rmin) {
    law.template kernel<T, D>(c, dt);
    forces_and_torques(c, ri, rj, res);
    rmin = lanes::min(ri, rj);
    return lanes::any(c.overlap > T(frac) * rmin);
  }

  // The kernel's normal and tangential forces turned into the force on i and the torques.
  template <class T>
  GRAINLINE_INLINE static void forces_and_torques(const contact::LaneContact<T, D>& c, const T& ri, const T& rj,
                                                  BatchResults<T>& out) {
    constexpr int S = BatchResults<T>::S;
    if constexpr (D == 2) out.n_cross_ft[0] = c.n[0] * c.ft[1] - c.n[1] * c.ft[0];
    else {
      out.n_cross_ft[0] = c.n[1] * c.ft[2] - c.n[2] * c.ft[1];
      out.n_cross_ft[1] = c.n[2] * c.ft[0] - c.n[0] * c.ft[2];
      out.n_cross_ft[2] = c.n[0] * c.ft[1] - c.n[1] * c.ft[0];
    }
    for (int a = 0; a < D; ++a) out.force[a] = c.fn * c.n[a] + c.ft[a];
    if constexpr (Law::frictional)
      for (int a = 0; a < S; ++a) {
        out.torque_i[a] = ri * out.n_cross_ft[a];
        out.torque_j[a] = rj * out.n_cross_ft[a];
      }
  }

  // Element by element: the batch's results through staging arrays to each contact, in
  // lane order (forces, torques, history; a frozen contact's force when sleep is on).
  template <class T, int W, bool Sleep>
  GRAINLINE_INLINE void write_back_elementwise(PairPass<D, Law>& cx, const BatchArrays<D, Law>& arrays, std::size_t b,
                                               std::size_t count, const contact::LaneContact<T, D>& c,
                                               const BatchResults<T>& res, const T& rmin, bool deep, double frac) {
    constexpr int S = BatchResults<T>::S;
    const std::uint32_t* __restrict slots = arrays.slots;
    const std::uint32_t* __restrict owner = arrays.owner;
    const std::uint32_t* __restrict partner = arrays.partner;
    State* __restrict state = arrays.history;
    alignas(64) double fo[D][W], ti[S][W], tj[S][W], xo[D][W], ov[W], rm[W];
    auto store = [](const T& v, double* p) {
      if constexpr (std::is_same_v<T, double>) *p = v;
      else v.copy_to(p, lanes::stdx::vector_aligned);
    };
    for (int a = 0; a < D; ++a) {
      store(res.force[a], fo[a]);
      store(c.xi[a], xo[a]);
    }
    [[maybe_unused]] alignas(64) double tn[S][W];
    if constexpr (Law::frictional)
      for (int a = 0; a < S; ++a) {
        store(res.torque_i[a], ti[a]);
        store(res.torque_j[a], tj[a]);
        if constexpr (Sleep) store(res.n_cross_ft[a], tn[a]);
      }
    store(c.overlap, ov);
    store(rmin, rm);
    Vec<D>* __restrict fp = arrays.force;
    Spin<D>* __restrict tp = arrays.torque;
    for (std::size_t l = 0; l < count; ++l) {
      const ContactSlot sl{owner[slots[b + l]], partner[slots[b + l]], slots[b + l]};
      Vec<D> fv;
      for (int a = 0; a < D; ++a) fv[a] = fo[a][l];
      Spin<D> tvi, tvj;
      if constexpr (D == 2) {
        tvi = ti[0][l];
        tvj = tj[0][l];
      } else {
        tvi = Vec3(ti[0][l], ti[1][l], ti[2][l]);
        tvj = Vec3(tj[0][l], tj[1][l], tj[2][l]);
      }
      if constexpr (Sleep) {
        if (cx.sleep.still(sl.i, cx.p) && cx.sleep.still(sl.j, cx.p)) {
          cx.sleep.frozen_f[sl.q] = fv;
          if constexpr (Law::frictional) {
            if constexpr (D == 2) cx.sleep.frozen_t[sl.q] = tn[0][l];
            else cx.sleep.frozen_t[sl.q] = Vec3(tn[0][l], tn[1][l], tn[2][l]);
          }
          cx.sleep.frozen_ok[sl.q] = 1;
        }
      }
      fp[sl.i] += fv;
      fp[sl.j] -= fv;
      if constexpr (Law::frictional) {
        tp[sl.i] -= tvi;
        tp[sl.j] -= tvj;
      }
      if constexpr (k_has_state)
        for (int a = 0; a < D; ++a) state[sl.q][a] = xo[a][l];
      if (deep && ov[l] > frac * rm[l]) cx.overlap.note(ov[l] / rm[l], sl.i, sl.j);
    }
  }

  static ContactSlot pair_at(const ContactStore<D, Law>& store, std::uint32_t q) {
    return {store.owner[q], store.pairs.partner[q], q};
  }
  template <bool Periodic, bool Accumulates>
  BatchArrays<D, Law> batch_arrays(PairPass<D, Law>& cx) {
    return {slots_.data(),
            cx.store.owner.data(),
            cx.store.pairs.partner.data(),
            Periodic ? cx.store.pairs.image.data() : nullptr,
            where.data(),
            motion.data(),
            cx.store.coef.data(),
            k_has_state ? cx.store.history.data() : nullptr,
            cx.p.f.data(),
            cx.p.torque.data(),
            Accumulates ? acc_.data() : nullptr};
  }

  // Pair index q of each contact of the pass (one word per contact: its i and j are
  // owner[q] and partner[q]; writing the three of them cost 9 instructions a candidate).
  std::vector<std::uint32_t> slots_;
  std::vector<std::uint32_t> misses_;  // 3D: candidate pairs out of contact this pass
  std::vector<Accumulator> acc_;       // the write-back's rows (k_accumulates)
  std::size_t slot_count_ = 0;         // contacts evaluated at the last pass
};

}  // namespace grainline::engine
