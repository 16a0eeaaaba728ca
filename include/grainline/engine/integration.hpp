#pragma once
// Internal to the engine (Simulation); not a public interface.
//
// The stepper's two halves applied to the particles that move. Two savings, both exact
// (the same operations on the same values in the same order):
//   - still particles (fixed and at rest: a pile's base) are left out of the kicks and
//     the drift (integrate/movers.hpp), when the stepper takes index runs;
//   - a step's final half kick is left to the next step's drift pass when nothing looks
//     at the state in between (Stepper::final_then_initial): one pass over the particles
//     less per step.
#include <span>

#include "grainline/integrate/movers.hpp"
#include "grainline/integrate/steppers.hpp"
#include "grainline/particles/particle_set.hpp"

namespace grainline::engine {

template <int D, class Stepper>
class Integration {
  using Runs = std::span<const integrate::IndexRun>;

 public:
  static constexpr bool k_takes_runs =
      requires(Stepper s, ParticleSet<D>& p, Runs r) { s.final_integrate(p, 0.0, r); };
  static constexpr bool k_fuses =
      k_takes_runs && requires(Stepper s, ParticleSet<D>& p, Runs r) { s.final_then_initial(p, 0.0, r, integrate::NoHook{}); };

  Stepper stepper{};

  /// The runs of movers found again (after a rebuild, an edit, a restored checkpoint).
  void find_movers(const ParticleSet<D>& p) {
    if constexpr (k_takes_runs) {
      movers_.find(p);
      current_ = true;
    }
  }
  /// After particles_mut() (a fixed particle may be set moving): everyone moves until the
  /// runs are found again.
  void forget_movers() { current_ = false; }
  bool movers_stale() const { return k_takes_runs && !current_; }

  /// initial_integrate of every particle, hook(i) for each (the list is to be rebuilt).
  template <class Hook>
  void initial_all(ParticleSet<D>& p, double dt, Hook&& hook) {
    if (pending_) final_now(p, dt);
    stepper.initial_integrate(p, dt, hook);
  }

  /// initial_integrate of the movers, after the last step's final kick if it was left
  /// pending, hook(i) for each; still(i) for each particle left where it is.
  template <class Hook, class Still>
  void initial(ParticleSet<D>& p, double dt, Hook&& hook, Still&& still) {
    if constexpr (k_takes_runs) {
      const integrate::IndexRun all = integrate::all_of(p);
      if constexpr (k_fuses) {
        if (pending_) stepper.final_then_initial(p, dt, runs(all), hook);
        else stepper.initial_integrate(p, dt, runs(all), hook);
      } else {
        stepper.initial_integrate(p, dt, runs(all), hook);
      }
      pending_ = false;
      if (current_) integrate::for_each_in(movers_.still, still);
    } else {
      stepper.initial_integrate(p, dt, hook);
    }
  }

  /// final_integrate now, or, when `defer` (nothing looks at the state before the next
  /// initial()) and the stepper can, in the next initial() pass.
  void final(ParticleSet<D>& p, double dt, bool defer) {
    pending_ = k_fuses && defer;
    if (!pending_) final_now(p, dt);
  }

 private:
  // The movers' runs, or `all` (the one run of everyone) when they are not current.
  Runs runs(const integrate::IndexRun& all) const { return current_ ? Runs(movers_.moving) : Runs(&all, 1); }

  void final_now(ParticleSet<D>& p, double dt) {
    if constexpr (k_takes_runs) {
      const integrate::IndexRun all = integrate::all_of(p);
      stepper.final_integrate(p, dt, runs(all));
    } else {
      stepper.final_integrate(p, dt);
    }
    pending_ = false;
  }

  integrate::Movers movers_;
  bool current_ = false;  // movers_ describes the particles as they are
  bool pending_ = false;  // the last step's final kick is left to the next initial()
};

}  // namespace grainline::engine
