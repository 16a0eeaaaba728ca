#pragma once
// Model no stiffer than the scene needs (docs/speed-accuracy.md, section 3): given how far
// each candidate contact set moves the observables a user cares about (measured against
// the stiffest set), pick the softest set whose deviation is within the user's tolerance.
// Softer contacts allow a longer time step (dt = t_coll/50), so the softest acceptable set
// is also the cheapest.
//
// The measured deviations of the docs come from paired runs (the same poured grains for
// every set): per set, the largest over the observables of paired_bound(delta, SE, tol),
// the ~97.5 % bound on the difference in units of its tolerance (scripts/paired_stats.py
// writes them to docs/speed-accuracy/paired/stiffness_deviation.csv). The tolerance given
// to choose_stiffness is then in the same units: 1 = every observable bounded within its
// tolerance, 2 = within twice it.
#include <cmath>
#include <cstddef>
#include <span>
#include <sstream>
#include <string>

#include "grainline/contact/collision_time.hpp"
#include "grainline/contact/contact_params.hpp"
#include "grainline/core/error.hpp"

namespace grainline::contact {

/// One candidate set: a name for messages, its collision time (longer = softer; it sets
/// dt), and its measured deviation (any non-negative measure, the same for all candidates,
/// e.g. the relative L2 distance of the base-stress profile to the stiffest set's).
struct StiffnessOption {
  std::string name;
  double collision_time = 0;  // s
  double deviation = 0;
  ContactParams params{};
};

/// (|delta| + 2 se) / tolerance: how far a paired difference delta with standard error se
/// may lie from zero (at ~97.5 %), in units of the observable's tolerance; <= 1 means the
/// difference is bounded within the tolerance. Throws unless delta is finite, se >= 0 and
/// tolerance > 0.
inline double paired_bound(double delta, double se, double tolerance) {
  require(std::isfinite(delta) && std::isfinite(se) && se >= 0, "paired_bound: delta ", delta, " and SE ", se,
          " must be finite, SE >= 0");
  require(std::isfinite(tolerance) && tolerance > 0, "paired_bound: tolerance ", tolerance, " must be > 0");
  return (std::abs(delta) + 2 * se) / tolerance;
}

/// A linear-spring candidate: the collision time is that of two grains of mass m (SPEC §3).
inline StiffnessOption hooke_option(std::string name, const ContactParams& p, double grain_mass, double deviation) {
  return {std::move(name), hooke_collision_time(p.kn, p.gamma_n, 0.5 * grain_mass), deviation, p};
}

/// The softest candidate (longest collision time) with deviation <= tolerance. Monotone:
/// a larger tolerance never gives a stiffer set. Throws grainline::Error if no candidate
/// qualifies (naming the closest one and what tolerance it would need), if the list is
/// empty, or if a tolerance, deviation or collision time is not a finite non-negative number.
inline const StiffnessOption& choose_stiffness(std::span<const StiffnessOption> options, double tolerance) {
  require(!options.empty(), "choose_stiffness: no candidate sets given");
  require(std::isfinite(tolerance) && tolerance >= 0, "choose_stiffness: tolerance ", tolerance,
          " must be finite and >= 0");
  const StiffnessOption* best = nullptr;
  const StiffnessOption* closest = nullptr;
  for (const auto& o : options) {
    require(std::isfinite(o.deviation) && o.deviation >= 0, "choose_stiffness: set '", o.name, "' has deviation ",
            o.deviation, "; measure it first (a finite number >= 0)");
    require(std::isfinite(o.collision_time) && o.collision_time > 0, "choose_stiffness: set '", o.name,
            "' has collision time ", o.collision_time, " s (must be finite and > 0)");
    if (!closest || o.deviation < closest->deviation) closest = &o;
    if (o.deviation <= tolerance && (!best || o.collision_time > best->collision_time)) best = &o;
  }
  if (!best) {
    std::ostringstream all;
    for (const auto& o : options) all << (&o == options.data() ? "" : ", ") << o.name << ' ' << o.deviation;
    fail("choose_stiffness: no set is within the tolerance ", tolerance, " (deviations: ", all.str(),
         "). The closest is '", closest->name, "' at ", closest->deviation,
         ": raise the tolerance to at least that, or add a stiffer set.");
  }
  return *best;
}

}  // namespace grainline::contact
