// The properties the stability chart of docs/speed-accuracy.md relies on (study 2,
// benchmarks/study_stability.cpp): inside the boundaries it shows, the guard is silent
// and the physics holds; beyond the one-contact limit the guard refuses the time step for
// either integrator; and max_dt_fraction_of_limit = 0.65 (the default since the chart)
// moves the refusal below the many-contact boundaries (column 0.43, pour 0.46 t_c in the
// chart), which the run-time checks do not always catch.
#include <doctest/doctest.h>

#include <string>

#include "grainline/boundary/particle_wall.hpp"
#include "grainline/simulation.hpp"
#include "../support/errors.hpp"

using namespace grainline;
using namespace grainline::contact;

namespace {
const double k_d = 0.01;
const double k_m = sphere_mass(0.5 * k_d, 2500);
const ContactParams k_p = ContactParams::paper_default();
const double k_tc = hooke_collision_time(k_p.kn, k_p.gamma_n, 0.5 * k_m);

using grainline::test::error_of;

// The chart probes beyond the default refusal, so these helpers set the fraction to 1.
SimulationOptions<2> one_contact_limit() {
  SimulationOptions<2> o;
  o.max_dt_fraction_of_limit = 1.0;
  return o;
}

template <class Stepper>
double collision_restitution(double dt) {
  SimulationOptions<2> o = one_contact_limit();
  o.gravity.setZero();
  Simulation<2, HookeHistory, Stepper> sim(HookeHistory(k_p), dt, o);
  const double v = 1.5, gap = 2 * v * 3.5 * dt;
  sim.add_particle(Vec2(-0.5 * k_d - 0.5 * gap, 0), 0.5 * k_d, Role::bulk, Vec2(v, 0));
  sim.add_particle(Vec2(0.5 * k_d + 0.5 * gap, 0), 0.5 * k_d, Role::bulk, Vec2(-v, 0));
  sim.run(static_cast<std::uint64_t>(10 * k_tc / dt) + 10);
  return (sim.particles().v[1] - sim.particles().v[0]).x() / (2 * v);
}

// Mechanical energy gained (J) by a column of 10 grains on a fixed one, at rest at the start.
template <class Stepper>
double column_energy_gain(double dt, const SimulationOptions<2>& o = one_contact_limit()) {
  Simulation<2, HookeHistory, Stepper> sim(HookeHistory(k_p), dt, o);
  sim.add_particle(Vec2(0, 0), 0.5 * k_d, Role::base);
  for (int k = 1; k <= 10; ++k) sim.add_particle(Vec2(0, k * k_d), 0.5 * k_d);
  sim.run(0);
  const double e0 = sim.energy().mechanical();
  sim.run(static_cast<std::uint64_t>(0.1 / dt));
  return sim.energy().mechanical() - e0;
}
}  // namespace

TEST_CASE_TEMPLATE("stability map: inside the chart's boundaries the guard is silent and nothing gains energy", S,
                   integrate::VelocityVerlet, integrate::SymplecticEuler) {
  // Collision boundary 0.56 t_c, column 0.43 t_c in the chart: check at 0.5 and 0.4 t_c.
  double e = 0;
  CHECK_NOTHROW(e = collision_restitution<S>(0.5 * k_tc));
  CHECK(e > 0);
  CHECK(e <= 1.0);
  double gain = 1;
  CHECK_NOTHROW(gain = column_energy_gain<S>(0.4 * k_tc));
  // "Nothing gained": below 1e-3 of one grain falling one diameter (m g d = 1.3e-4 J).
  CHECK(gain < 1e-3 * k_m * 9.81 * k_d);
}

TEST_CASE_TEMPLATE("stability map: beyond the one-contact limit (0.634 t_c) both integrators are refused", S,
                   integrate::VelocityVerlet, integrate::SymplecticEuler) {
  Simulation<2, HookeHistory, S> sim(HookeHistory(k_p), 0.65 * k_tc);
  sim.add_particle(Vec2(0, 0), 0.5 * k_d);
  const auto msg = error_of([&] { sim.run(1); });
  CHECK(msg.find("unstable time step") != std::string::npos);
  CHECK(msg.find(S::name) != std::string::npos);
}

TEST_CASE("stability map: between the column boundary and the one-contact limit a column gains energy, "
          "the default max_dt_fraction_of_limit = 0.65 refuses that dt and accepts one inside") {
  // The chart's silent band: at 0.5 t_c the guard's construction check passes, and the
  // column gains energy (the chain's fastest mode is ~sqrt(2) faster than one contact).
  CHECK(column_energy_gain<integrate::VelocityVerlet>(0.5 * k_tc) > 1e-3 * k_m * 9.81 * k_d);
  SimulationOptions<2> strict;  // the default: limit 0.65 x 0.634 = 0.41 t_c
  CHECK(strict.max_dt_fraction_of_limit == 0.65);
  const auto msg = error_of([&] { column_energy_gain<integrate::VelocityVerlet>(0.45 * k_tc, strict); });
  CHECK(msg.find("unstable time step") != std::string::npos);
  double gain = 1;
  CHECK_NOTHROW(gain = column_energy_gain<integrate::VelocityVerlet>(0.4 * k_tc, strict));
  CHECK(gain < 1e-3 * k_m * 9.81 * k_d);
}
