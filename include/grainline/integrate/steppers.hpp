#pragma once
// Time integrators as steppers with two halves around the force evaluation (the HOOMD /
// LAMMPS fix split): initial_integrate before forces, final_integrate after. The
// simulation loop calls only these two and does not know which stepper it runs.
#include <concepts>
#include <span>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "grainline/integrate/movers.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::integrate {

/// Called by initial_integrate for each particle after the drift of all, so the loop can
/// do its per-particle bookkeeping (skin check, force reset) while the arrays are in cache.
struct NoHook {
  void operator()(std::size_t) const {}
};

/// The one run of every particle.
template <int D>
IndexRun all_of(const ParticleSet<D>& p) {
  return {0, static_cast<std::uint32_t>(p.size())};
}

/// v += h F/m, w += h T/I for the particles of the runs (fixed ones have 1/m = 1/I = 0).
template <int D>
inline void kick(ParticleSet<D>& p, double h, std::span<const IndexRun> runs) {
  auto* __restrict v = p.v.data();
  auto* __restrict w = p.w.data();
  const auto* __restrict f = p.f.data();
  const auto* __restrict t = p.torque.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
  for (const IndexRun r : runs)  // (by value: the bounds stay in registers)
    for (std::size_t i = r[0], e = r[1]; i < e; ++i) {
      v[i] += (h * im[i]) * f[i];
      w[i] += (h * ii[i]) * t[i];
    }
}
template <int D>
inline void kick(ParticleSet<D>& p, double h) {
  const IndexRun all = all_of(p);
  kick(p, h, {&all, 1});
}

template <class S, int D>
concept Stepper = requires(S s, ParticleSet<D>& p, double dt) {
  { s.initial_integrate(p, dt, NoHook{}) };
  { s.final_integrate(p, dt) };
  { S::name } -> std::convertible_to<const char*>;
  { S::order } -> std::convertible_to<int>;
};

/// Velocity Verlet as LAMMPS `fix nve/sphere`: half kick, drift, half kick; the forces of
/// step n+1 see x(n+1) and the half-step velocities v(n+1/2), w(n+1/2) (SPEC §3a).
/// Second order for conservative forces.
struct VelocityVerlet {
  static constexpr const char* name = "velocity-verlet";
  static constexpr int order = 2;
  /// Share of the step's kick dt F/m given after the drift (to complete the velocity of a
  /// particle taken out mid-step, e.g. a leaver).
  static constexpr double kick_after_drift = 0.5;

  template <int D, class Hook = NoHook>
  void initial_integrate(ParticleSet<D>& p, double dt, Hook&& after = {}) const {
    const IndexRun all = all_of(p);
    initial_integrate(p, dt, {&all, 1}, after);
  }
  /// Only the particles of the runs (Movers: the others are fixed and at rest).
  template <int D, class Hook = NoHook>
  void initial_integrate(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs, Hook&& after) const {
    drift_pass</*final_kick_first=*/false>(p, dt, runs, after);
  }
  template <int D>
  void final_integrate(ParticleSet<D>& p, double dt) const {
    kick(p, 0.5 * dt);
  }
  template <int D>
  void final_integrate(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs) const {
    kick(p, 0.5 * dt, runs);
  }
  /// final_integrate of the last step and initial_integrate of this one in one pass over
  /// the particles, for a step after which nothing looked at the state. The same
  /// operations in the same order as the two calls, so the same bits; one pass less
  /// through memory (the two half kicks read the same force).
  template <int D, class Hook>
  void final_then_initial(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs, Hook&& after) const {
    drift_pass</*final_kick_first=*/true>(p, dt, runs, after);
  }

 private:
  // v += h F/m (twice with final_kick_first: the last step's final half kick, then this
  // step's initial one), x += dt v, w += h T/I likewise; then after(i) for each particle.
  template <bool final_kick_first, int D, class Hook>
  static void drift_pass(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs, Hook&& after) {
    const double h = 0.5 * dt;
    // Raw restrict pointers: through the vectors the compiler reloads every base pointer
    // after each store (measured: ~10 % of this loop's instructions).
    auto* __restrict x = p.x.data();
    auto* __restrict v = p.v.data();
    auto* __restrict w = p.w.data();
    const auto* __restrict f = p.f.data();
    const auto* __restrict t = p.torque.data();
    const double* __restrict im = p.inv_mass.data();
    const double* __restrict ii = p.inv_inertia.data();
    for (const IndexRun r : runs) {
      std::size_t i = r[0];
#if defined(__AVX2__)
      if constexpr (D == 2)  // (a Vec2 is two contiguous doubles)
        i = drift_pass_2d_avx2<final_kick_first>(h, dt, r[0], r[1], reinterpret_cast<double*>(x),
                                                 reinterpret_cast<double*>(v), w, reinterpret_cast<const double*>(f),
                                                 t, im, ii);
      else  // (a Vec3 is three contiguous doubles)
        i = drift_pass_3d_avx2<final_kick_first>(h, dt, r[0], r[1], reinterpret_cast<double*>(x),
                                                 reinterpret_cast<double*>(v), reinterpret_cast<double*>(w),
                                                 reinterpret_cast<const double*>(f), reinterpret_cast<const double*>(t),
                                                 im, ii);
#endif
      for (const std::size_t e = r[1]; i < e; ++i) {
        const Vec<D> dv = (h * im[i]) * f[i];
        if constexpr (final_kick_first) v[i] += dv;
        v[i] += dv;
        x[i] += dt * v[i];
        const Spin<D> dw = (h * ii[i]) * t[i];
        if constexpr (final_kick_first) w[i] += dw;
        w[i] += dw;
      }
    }
    // The bookkeeping in a loop of its own: the integration loop stays short (measured:
    // 0.5-0.7 % fewer instructions than calling the hook in it, and again with the fused
    // kick).
    for_each_in(runs, after);
  }

#if defined(__AVX2__)
  // drift_pass's loop for 2D particles b .. e-1, two a turn (lanes x_i, y_i, x_j, y_j);
  // the same operations as the scalar loop. Returns where the scalar tail starts.
  template <bool final_kick_first>
  static std::size_t drift_pass_2d_avx2(double h, double dt, std::size_t b, std::size_t e, double* __restrict x,
                                             double* __restrict v, double* __restrict w, const double* __restrict f,
                                             const double* __restrict t, const double* __restrict im,
                                             const double* __restrict ii) {
    const __m128d H = _mm_set1_pd(h);
    const __m256d DT = _mm256_set1_pd(dt);
    std::size_t i = b;
    for (; i + 2 <= e; i += 2) {
      const __m128d him = _mm_mul_pd(H, _mm_loadu_pd(im + i));
      const __m256d dv = _mm256_mul_pd(_mm256_permute4x64_pd(_mm256_castpd128_pd256(him), 0b01010000),
                                       _mm256_loadu_pd(f + 2 * i));
      __m256d vi = _mm256_loadu_pd(v + 2 * i);
      if constexpr (final_kick_first) vi = _mm256_add_pd(vi, dv);
      vi = _mm256_add_pd(vi, dv);
      _mm256_storeu_pd(v + 2 * i, vi);
      _mm256_storeu_pd(x + 2 * i, _mm256_add_pd(_mm256_loadu_pd(x + 2 * i), _mm256_mul_pd(DT, vi)));
      const __m128d dw = _mm_mul_pd(_mm_mul_pd(H, _mm_loadu_pd(ii + i)), _mm_loadu_pd(t + i));
      __m128d wi = _mm_loadu_pd(w + i);
      if constexpr (final_kick_first) wi = _mm_add_pd(wi, dw);
      _mm_storeu_pd(w + i, _mm_add_pd(wi, dw));
    }
    return i;
  }

  // The same for 3D particles, four a turn: their x (v, w, F, T) are twelve contiguous
  // doubles, three vectors, and the particle's factor h/m (h/I) is spread over them as
  // (a a a b) (b b c c) (c d d d). The same operations as the scalar loop.
  template <bool final_kick_first>
  static std::size_t drift_pass_3d_avx2(double h, double dt, std::size_t b, std::size_t e, double* __restrict x,
                                        double* __restrict v, double* __restrict w, const double* __restrict f,
                                        const double* __restrict t, const double* __restrict im,
                                        const double* __restrict ii) {
    const __m256d H = _mm256_set1_pd(h);
    const __m256d DT = _mm256_set1_pd(dt);
    auto spread = [](__m256d s, __m256d (&out)[3]) {
      out[0] = _mm256_permute4x64_pd(s, 0b01000000);
      out[1] = _mm256_permute4x64_pd(s, 0b10100101);
      out[2] = _mm256_permute4x64_pd(s, 0b11111110);
    };
    std::size_t i = b;
    for (; i + 4 <= e; i += 4) {
      __m256d hm[3], hi[3];
      spread(_mm256_mul_pd(H, _mm256_loadu_pd(im + i)), hm);
      spread(_mm256_mul_pd(H, _mm256_loadu_pd(ii + i)), hi);
      const std::size_t o = 3 * i;
      for (int k = 0; k < 3; ++k) {
        const __m256d dv = _mm256_mul_pd(hm[k], _mm256_loadu_pd(f + o + 4 * k));
        __m256d vk = _mm256_loadu_pd(v + o + 4 * k);
        if constexpr (final_kick_first) vk = _mm256_add_pd(vk, dv);
        vk = _mm256_add_pd(vk, dv);
        _mm256_storeu_pd(v + o + 4 * k, vk);
        _mm256_storeu_pd(x + o + 4 * k, _mm256_add_pd(_mm256_loadu_pd(x + o + 4 * k), _mm256_mul_pd(DT, vk)));
        const __m256d dw = _mm256_mul_pd(hi[k], _mm256_loadu_pd(t + o + 4 * k));
        __m256d wk = _mm256_loadu_pd(w + o + 4 * k);
        if constexpr (final_kick_first) wk = _mm256_add_pd(wk, dw);
        _mm256_storeu_pd(w + o + 4 * k, _mm256_add_pd(wk, dw));
      }
    }
    return i;
  }
#endif
};

/// Symplectic (semi-implicit) Euler: x(n+1) = x(n) + dt v(n), then
/// v(n+1) = v(n) + dt F(x(n+1), v(n))/m. First order; same cost per step as Verlet.
struct SymplecticEuler {
  static constexpr const char* name = "symplectic-euler";
  static constexpr int order = 1;
  static constexpr double kick_after_drift = 1.0;

  template <int D, class Hook = NoHook>
  void initial_integrate(ParticleSet<D>& p, double dt, Hook&& after = {}) const {
    const IndexRun all = all_of(p);
    initial_integrate(p, dt, {&all, 1}, after);
  }
  template <int D, class Hook = NoHook>
  void initial_integrate(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs, Hook&& after) const {
    for_each_in(runs, [&](std::size_t i) {
      p.x[i] += dt * p.v[i];
      after(i);
    });
  }
  template <int D>
  void final_integrate(ParticleSet<D>& p, double dt) const {
    kick(p, dt);
  }
  template <int D>
  void final_integrate(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs) const {
    kick(p, dt, runs);
  }
  /// The last step's kick and this step's drift in one pass (same bits as the two calls).
  template <int D, class Hook>
  void final_then_initial(ParticleSet<D>& p, double dt, std::span<const IndexRun> runs, Hook&& after) const {
    for_each_in(runs, [&](std::size_t i) {
      p.v[i] += (dt * p.inv_mass[i]) * p.f[i];
      p.w[i] += (dt * p.inv_inertia[i]) * p.torque[i];
      p.x[i] += dt * p.v[i];
      after(i);
    });
  }
};

}  // namespace grainline::integrate
