#pragma once
// Two-body experiments shared by the engine tests: a head-on collision measured to
// second order in dt (zero crossings of the overlap are interpolated linearly).
#include <cmath>

#include "grainline/simulation.hpp"

namespace grainline::test {

struct CollisionResult {
  double restitution;    // -(v2 - v1)_after / (v2 - v1)_before along the line of centres
  double contact_time;   // s, from interpolated touch to interpolated separation
};

/// Head-on collision of two equal spheres of radius r (or a sphere on a fixed one if
/// fixed_partner), no gravity, approach speed 2 v0 (v0 on the fixed partner case). The run
/// starts `k + 1/2` steps before touch: SPEC §3a notes that at dt = t_c/50 the result
/// depends by +-1 % on where in a step the first touch falls, so tests fix it mid-step.
template <int D, class Law, class Stepper = integrate::VelocityVerlet>
CollisionResult head_on(const Law& law, double dt, double r = 0.005, double v0 = 1.0,
                        bool fixed_partner = false, int k = 20) {
  SimulationOptions<D> o;
  o.gravity.setZero();
  o.energy_check_every = 0;
  Simulation<D, Law, Stepper> sim(law, dt, o);
  const double vrel = fixed_partner ? v0 : 2 * v0;
  const double gap = vrel * (k + 0.5) * dt;
  Vec<D> e0 = Vec<D>::Zero();
  e0[0] = 1;
  sim.add_particle(-(r + (fixed_partner ? gap : gap / 2)) * e0, r, Role::bulk, v0 * e0);
  sim.add_particle((r + (fixed_partner ? 0 : gap / 2)) * e0, r, fixed_partner ? Role::base : Role::bulk,
                   fixed_partner ? Vec<D>(Vec<D>::Zero()) : Vec<D>(-v0 * e0));
  auto overlap = [&] {
    const auto& p = sim.particles();
    return 2 * r - (p.x[1] - p.x[0]).norm();
  };
  double prev = overlap(), t_prev = sim.time();
  double t_touch = -1, t_sep = -1;
  while (t_sep < 0 && sim.step() < 1000000) {
    sim.run(1);
    const double ov = overlap();
    if (t_touch < 0 && prev <= 0 && ov > 0) t_touch = t_prev + (sim.time() - t_prev) * (-prev) / (ov - prev);
    if (t_touch >= 0 && prev > 0 && ov <= 0) t_sep = t_prev + (sim.time() - t_prev) * prev / (prev - ov);
    prev = ov;
    t_prev = sim.time();
  }
  sim.run(2);  // the last half kick of the separating step is in; nothing acts after
  const auto& p = sim.particles();
  const double after = (p.v[1] - p.v[0])[0];
  return {after / vrel, t_sep - t_touch};
}

}  // namespace grainline::test
