#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// The AVX backend of engine/batch.hpp: four contacts moved between the engine's records
// and the lanes as whole-record vector loads, 4 x 4 transposes and vector adds
// (contact/lanes_x86.hpp). The same operations in the same order as the element-wise
// backend, so the same bits (tests/engine/test_lanes.cpp checks it). Without AVX this
// header is empty and k_whole_records is false.
#include <cstdint>
#include <type_traits>

#include "grainline/contact/lanes_x86.hpp"
#include "grainline/engine/batch.hpp"

#if defined(__AVX__)
namespace grainline::engine {

// The geometry half of a gather: x_i - x_j and the radii (the pipelined pass issues it a
// batch ahead: what follows from it, a square root and a division, takes longest).
template <int D, class Law, bool Periodic>
GRAINLINE_INLINE void gather_where4(const BatchArrays<D, Law>& a, std::size_t b,
                                    const neighbor::ImageShifts<D>& shifts,
                                    BatchGeometry<lanes::Batch, D>& g) {
  using T = lanes::Batch;
  namespace x86 = lanes::x86;
  const std::uint32_t* __restrict slots = a.slots + b;
  const double* __restrict pk = reinterpret_cast<const double*>(a.where);
  const std::uint8_t* __restrict image = Periodic ? a.image : nullptr;
  constexpr std::size_t where_len = sizeof(Where<D>) / sizeof(double);
  constexpr int r_lane = D;  // the lane of the radius in a Where<D> row
  __m256d e[4];
  [[maybe_unused]] const double* pj[4];
  for (int l = 0; l < 4; ++l) {
    const std::uint32_t q = slots[l], i = a.owner[q], j = a.partner[q];
    const __m256d Pi = _mm256_load_pd(pk + where_len * i);
    const __m256d Pj = _mm256_load_pd(pk + where_len * j);
    if constexpr (D == 3) pj[l] = pk + where_len * j;
    __m256d d = _mm256_sub_pd(Pi, Pj);
    if constexpr (Periodic) d = _mm256_sub_pd(d, _mm256_load_pd(shifts.padded[image[q]]));
    e[l] = _mm256_blend_pd(d, Pi, 1 << r_lane);  // x_i - x_j, r_i
    // 2D: the record's spare fourth lane carries r_j (one blend instead of a column gather).
    if constexpr (D == 2) e[l] = _mm256_blend_pd(e[l], _mm256_movedup_pd(Pj), 1 << 3);
  }
  x86::transpose4(e[0], e[1], e[2], e[3]);
  for (int k = 0; k < D; ++k) g.dx[k] = T(e[k]);
  g.ri = T(e[r_lane]);
  if constexpr (D == 2) g.rj = T(e[3]);
  else g.rj = T(x86::load_column1(pj[0] + r_lane, pj[1] + r_lane, pj[2] + r_lane, pj[3] + r_lane));
}

// The rest of a gather: relative velocities, spins, the pair coefficients and histories.
template <int D, class Law>
GRAINLINE_INLINE void gather_motion4(const BatchArrays<D, Law>& a, std::size_t b,
                                     contact::LaneContact<lanes::Batch, D>& c) {
  using Coefficients = typename Law::Coefficients;
  constexpr bool k_has_state = !std::is_empty_v<typename Law::template State<D>>;
  using T = lanes::Batch;
  namespace x86 = lanes::x86;
  const double* __restrict mo = reinterpret_cast<const double*>(a.motion);
  const double* __restrict coef = reinterpret_cast<const double*>(a.coef);
  const double* __restrict state = k_has_state ? reinterpret_cast<const double*>(a.history) : nullptr;
  constexpr std::size_t motion_len = sizeof(Motion<D>) / sizeof(double);
  constexpr std::size_t coef_len = sizeof(Coefficients) / sizeof(double);
  constexpr int w_lane = D;  // the lane of the (first) spin in a Motion<D> row
  __m256d m[4];
  [[maybe_unused]] __m128d h[4];
  const double *cq[4], *sq[4];
  for (int l = 0; l < 4; ++l) {
    const std::uint32_t q = a.slots[b + l];
    const double* mi = mo + motion_len * a.owner[q];
    const double* mj = mo + motion_len * a.partner[q];
    const __m256d Mi = _mm256_loadu_pd(mi), Mj = _mm256_loadu_pd(mj);
    m[l] = _mm256_blend_pd(_mm256_sub_pd(Mi, Mj), _mm256_add_pd(Mi, Mj), 1 << w_lane);  // v_i - v_j, r w sum
    if constexpr (D == 3) h[l] = _mm_add_pd(_mm_loadu_pd(mi + 4), _mm_loadu_pd(mj + 4));
    cq[l] = coef + coef_len * q;
    sq[l] = k_has_state ? state + D * q : nullptr;
  }
  x86::transpose4(m[0], m[1], m[2], m[3]);
  for (int k = 0; k < D; ++k) c.v[k] = T(m[k]);
  c.w[0] = T(m[w_lane]);
  if constexpr (D == 3) {
    __m256d wy, wz;
    x86::columns2(h[0], h[1], h[2], h[3], wy, wz);
    c.w[1] = T(wy);
    c.w[2] = T(wz);
  }
  __m256d c0, c1;
  x86::load_columns2(cq[0], cq[1], cq[2], cq[3], c0, c1);
  c.cn = T(c0);
  c.ct = T(c1);
  if constexpr (Law::needs_r_eff)
    c.r_eff = T(x86::load_column1(cq[0] + 2, cq[1] + 2, cq[2] + 2, cq[3] + 2));
  else c.r_eff = T(0.0);
  if constexpr (k_has_state) {
    __m256d x0, x1;
    x86::load_columns2(sq[0], sq[1], sq[2], sq[3], x0, x1);
    c.xi[0] = T(x0);
    c.xi[1] = T(x1);
    if constexpr (D == 3) c.xi[2] = T(x86::load_column1(sq[0] + 2, sq[1] + 2, sq[2] + 2, sq[3] + 2));
  } else {
    for (int k = 0; k < D; ++k) c.xi[k] = T(0.0);
  }
}

// Both halves (the pass with sleep, which is not pipelined).
template <int D, class Law, bool Periodic>
GRAINLINE_INLINE void gather4(const BatchArrays<D, Law>& a, std::size_t b, const neighbor::ImageShifts<D>& shifts,
                              BatchGeometry<lanes::Batch, D>& g, contact::LaneContact<lanes::Batch, D>& c) {
  gather_where4<D, Law, Periodic>(a, b, shifts, g);
  gather_motion4<D, Law>(a, b, c);
}

// The write-back of four contacts on one thread (no sleep): the lanes turned back into
// per-contact rows and added to the particles as vectors, in the same order (contact by
// contact: f_i, f_j, the torques, the history) as the element-wise loop. A 3D frictional
// law adds to the pass's Accumulator rows instead (k_accumulates): the same additions and
// subtractions, four lanes at a time (the fourth is 0).
template <int D, class Law, bool Full, class OnDeep>
GRAINLINE_INLINE void scatter4(const BatchArrays<D, Law>& a, std::size_t b, std::size_t count,
                               const lanes::Batch (&fo)[D], const lanes::Batch (&ti)[D == 2 ? 1 : 3],
                               const lanes::Batch (&tj)[D == 2 ? 1 : 3], const lanes::Batch (&xo)[D],
                               const lanes::Batch& ov, const lanes::Batch& rm, bool deep, double frac,
                               OnDeep&& on_deep) {
  constexpr bool k_has_state = !std::is_empty_v<typename Law::template State<D>>;
  namespace x86 = lanes::x86;
  const std::uint32_t* __restrict slots = a.slots + b;
  const std::uint32_t* __restrict owner = a.owner;
  const std::uint32_t* __restrict partner = a.partner;
  double* __restrict fp = reinterpret_cast<double*>(a.force);
  double* __restrict tp = reinterpret_cast<double*>(a.torque);
  [[maybe_unused]] double* __restrict acc = reinterpret_cast<double*>(a.acc);
  double* __restrict state = k_has_state ? reinterpret_cast<double*>(a.history) : nullptr;
  const std::size_t n = Full ? 4 : count;
  // The overlap guard after the write-back, in lane order, and only when some lane is past
  // the limit: inside the loop it cost 6 instructions a contact (GCC packs i and j for it).
  auto overlap_guard = [&] {
    if (!deep) [[likely]]
      return;
    for (std::size_t l = 0; l < n; ++l)
      if (ov[l] > frac * rm[l]) on_deep(ov[l] / rm[l], owner[slots[l]], partner[slots[l]]);
  };
  if constexpr (D == 3) {
    // Columns in, rows (x, y, z, 0) of each contact out.
    auto rows = [](const lanes::Batch (&col)[3], __m256d (&r)[4]) {
      r[0] = static_cast<__m256d>(col[0]);
      r[1] = static_cast<__m256d>(col[1]);
      r[2] = static_cast<__m256d>(col[2]);
      r[3] = _mm256_setzero_pd();
      x86::transpose4(r[0], r[1], r[2], r[3]);
    };
    __m256d F[4], Ti[4], Tj[4], X[4];
    rows(fo, F);
    if constexpr (Law::frictional) {
      rows(ti, Ti);
      rows(tj, Tj);
    }
    if constexpr (k_has_state) rows(xo, X);
    for (std::size_t l = 0; l < n; ++l) {
      const std::uint32_t q = slots[l], i = owner[q], j = partner[q];
      if constexpr (Law::frictional) {
        double* ri = acc + 8 * std::size_t(i);
        double* rj = acc + 8 * std::size_t(j);
        _mm256_store_pd(ri, _mm256_add_pd(_mm256_load_pd(ri), F[l]));
        _mm256_store_pd(ri + 4, _mm256_sub_pd(_mm256_load_pd(ri + 4), Ti[l]));
        _mm256_store_pd(rj, _mm256_sub_pd(_mm256_load_pd(rj), F[l]));
        _mm256_store_pd(rj + 4, _mm256_sub_pd(_mm256_load_pd(rj + 4), Tj[l]));
      } else {
        x86::add3(fp + 3 * i, F[l]);
        x86::sub3(fp + 3 * j, F[l]);
      }
      if constexpr (k_has_state) x86::store3(state + 3 * q, X[l]);
    }
    overlap_guard();
  } else {
    __m128d F[4], X[4];
    x86::rows2(static_cast<__m256d>(fo[0]), static_cast<__m256d>(fo[1]), F);
    if constexpr (k_has_state) x86::rows2(static_cast<__m256d>(xo[0]), static_cast<__m256d>(xo[1]), X);
    for (std::size_t l = 0; l < n; ++l) {
      const std::uint32_t q = slots[l], i = owner[q], j = partner[q];
      _mm_store_pd(fp + 2 * i, _mm_add_pd(_mm_load_pd(fp + 2 * i), F[l]));
      _mm_store_pd(fp + 2 * j, _mm_sub_pd(_mm_load_pd(fp + 2 * j), F[l]));
      if constexpr (Law::frictional) {
        tp[i] -= ti[0][l];
        tp[j] -= tj[0][l];
      }
      if constexpr (k_has_state) _mm_store_pd(state + 2 * q, X[l]);
    }
    overlap_guard();
  }
}

}  // namespace grainline::engine
#endif
