// The stepper over the particles that move (engine/integration.hpp). Still particles
// (integrate/movers.hpp): the steppers leave out the particles that are fixed and at rest
// (a pile's base), which no kick or drift changes. The fused kick: a step's final half kick
// is done in the next step's drift pass when nothing looks at the state in between.
// Both, and the vector paths of the drift pass (2D and 3D), are checked against the same stepper
// written out as plain scalar loops, so that the simulation moves every particle in two
// passes a step, one particle at a time: on grains poured onto a fixed
// rough base, in several runs with rebuilds and cell sorts, both give the same bits
// (tolerance zero: both savings must be exact), and the base's forces, which the
// base-stress profiles are read from, are the same too.
#include <doctest/doctest.h>

#include <algorithm>
#include <type_traits>
#include <vector>

#include "grainline/simulation.hpp"

using namespace grainline;

namespace {

constexpr double k_d = 0.01;

// Stepper S written out as plain scalar loops over every particle: the simulation can
// neither skip the still particles, nor fuse the kicks, nor take a vector path (the hook
// is called one particle at a time).
template <class S>
struct EveryParticle {
  static constexpr const char* name = "every particle";
  static constexpr int order = S::order;
  static constexpr double kick_after_drift = S::kick_after_drift;
  static constexpr bool verlet = std::is_same_v<S, integrate::VelocityVerlet>;
  template <int D, class Hook = integrate::NoHook>
  void initial_integrate(ParticleSet<D>& p, double dt, Hook&& after = {}) const {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if constexpr (verlet) {
        p.v[i] += (0.5 * dt * p.inv_mass[i]) * p.f[i];
        p.x[i] += dt * p.v[i];
        p.w[i] += (0.5 * dt * p.inv_inertia[i]) * p.torque[i];
      } else {
        p.x[i] += dt * p.v[i];
      }
    }
    for (std::size_t i = 0; i < p.size(); ++i) after(i);
  }
  template <int D>
  void final_integrate(ParticleSet<D>& p, double dt) const {
    const double h = verlet ? 0.5 * dt : dt;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.v[i] += (h * p.inv_mass[i]) * p.f[i];
      p.w[i] += (h * p.inv_inertia[i]) * p.torque[i];
    }
  }
};

// A base of fixed d-grains 12 d wide (a line in 2D, a square in 3D) and, above it, a
// jittered lattice of grains 0.8-1.2 d released at 0.5 m/s downwards; periodic across.
template <int D, class Stepper>
Simulation<D, contact::HookeHistory, Stepper> pour_on_base() {
  constexpr int w = 12;
  SimulationOptions<D> o;
  o.sort_every_rebuilds = 4;  // reorder often: the runs must follow the particles
  Vec<D> lo = Vec<D>::Constant(0.0), hi = Vec<D>::Constant(w * k_d);
  lo[D - 1] = -2 * k_d;
  hi[D - 1] = 40 * k_d;
  o.domain = Domain<D>::box(lo, hi);
  for (int k = 0; k < D - 1; ++k) o.domain.set(k, Bound::periodic);
  Simulation<D, contact::HookeHistory, Stepper> sim(contact::HookeHistory(contact::ContactParams::paper_default()),
                                                    5e-6, o);
  const int per_layer = D == 2 ? w : w * w;
  for (int s = 0; s < per_layer; ++s) {
    Vec<D> x = Vec<D>::Zero();
    if constexpr (D == 3) x[1] = (s / w + 0.5) * k_d;
    x[0] = (s % w + 0.5) * k_d;
    sim.add_particle(x, 0.5 * k_d, Role::base);
  }
  Rng rng(7);
  const int per_axis = w / 2, layers = D == 2 ? 10 : 4;
  const int total = (D == 2 ? per_axis : per_axis * per_axis) * layers;
  for (int s = 0; s < total; ++s) {
    Vec<D> x;
    int c = s;
    for (int k = 0; k < D - 1; ++k) {
      x[k] = (c % per_axis + 0.5) * 2 * k_d + 0.3 * k_d * (rng.uniform() - 0.5);
      c /= per_axis;
    }
    x[D - 1] = 2 * k_d + 1.5 * k_d * c;
    Vec<D> v = Vec<D>::Zero();
    v[D - 1] = -0.5;
    sim.add_particle(x, k_d * (0.4 + 0.2 * rng.uniform()), Role::bulk, v);
  }
  return sim;
}

template <class A, class B>
void check_same_bits(const A& a, const B& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  REQUIRE(p.size() == q.size());
  CHECK(p.x == q.x);
  CHECK(p.v == q.v);
  CHECK(p.w == q.w);
  CHECK(p.f == q.f);
  CHECK(p.torque == q.torque);
}

}  // namespace

// (Dimension, stepper) pairs: velocity Verlet in 2D and 3D, symplectic Euler in 2D.
template <int D, class S>
struct Case {
  static constexpr int dim = D;
  using stepper = S;
};

TEST_CASE_TEMPLATE("still particles: skipping the fixed base gives the bits of moving every particle", C,
                   Case<2, integrate::VelocityVerlet>, Case<3, integrate::VelocityVerlet>,
                   Case<2, integrate::SymplecticEuler>) {
  constexpr int D = C::dim;
  using S = typename C::stepper;
  auto skip = pour_on_base<D, S>();
  auto every = pour_on_base<D, EveryParticle<S>>();
  std::vector<Vec<D>> base_x;
  for (std::size_t i = 0; i < skip.particles().size(); ++i)
    if (skip.particles().is_fixed(i)) base_x.push_back(skip.particles().x[i]);
  for (int run = 0; run < 4; ++run) {  // several runs: the runs are found again at each start
    skip.run(6000);
    every.run(6000);
    check_same_bits(skip, every);
  }
  CHECK(skip.rebuild_count() > 20);  // the runs were found again after many rebuilds and sorts
  // The grains landed: the base carries them (the forces the base-stress profile reads).
  double base_load = 0;
  std::vector<Vec<D>> after;
  for (std::size_t i = 0; i < skip.particles().size(); ++i)
    if (skip.particles().is_fixed(i)) {
      after.push_back(skip.particles().x[i]);
      base_load += -skip.particles().f[i][D - 1];
    }
  CHECK(base_load > 0);
  auto by_place = [](const Vec<D>& a, const Vec<D>& b) {
    return std::lexicographical_compare(a.data(), a.data() + D, b.data(), b.data() + D);
  };
  std::sort(base_x.begin(), base_x.end(), by_place);  // (the cell sort reorders the base)
  std::sort(after.begin(), after.end(), by_place);
  CHECK(after == base_x);  // and it never moved
}

TEST_CASE("still particles: a base grain set moving through particles_mut() moves, in both steppers alike") {
  // A fixed grain with a velocity is not still: it drifts at that velocity (a moving
  // boundary), and its neighbours feel it. The edit is picked up at the next run().
  auto skip = pour_on_base<2, integrate::VelocityVerlet>();
  auto every = pour_on_base<2, EveryParticle<integrate::VelocityVerlet>>();
  skip.run(8000);
  every.run(8000);
  std::size_t k = 0;  // the first base grain
  for (; k < skip.particles().size(); ++k)
    if (skip.particles().is_fixed(k)) break;
  REQUIRE(k < skip.particles().size());
  const Vec2 x0 = skip.particles().x[k];
  skip.particles_mut().v[k] = Vec2(0.0, 0.05);
  every.particles_mut().v[k] = Vec2(0.0, 0.05);
  skip.run(2000);
  every.run(2000);
  check_same_bits(skip, every);
  // The only fixed grain that moves (rebuilds may have sorted it to another index).
  bool found = false;
  for (std::size_t q = 0; q < skip.particles().size(); ++q)
    if (skip.particles().is_fixed(q) && skip.particles().v[q][1] != 0.0) {
      found = true;
      // 2000 steps at 0.05 m/s: 0.5 mm up (to rounding: 2000 additions of dt v)
      CHECK(skip.particles().x[q][1] - x0[1] == doctest::Approx(2000 * 5e-6 * 0.05).epsilon(1e-9));
      CHECK(skip.particles().x[q][0] == x0[0]);
    }
  CHECK(found);
}

TEST_CASE_TEMPLATE("fused kick: what an observer, a stop check and the end of a run see is the state of two passes a step",
                   C, Case<2, integrate::VelocityVerlet>, Case<3, integrate::VelocityVerlet>,
                   Case<2, integrate::SymplecticEuler>) {
  // Between observed steps the final kick waits for the next drift pass; at an observer's
  // step, the energy guard's, a run_until check and the last step of a run it may not. An
  // observer every 7 steps records the kinetic energy and a velocity: the sequences must
  // equal those of the unfused stepper bit for bit (a pending kick would show as a
  // missing half kick of gravity), and so must the state after each run.
  constexpr int D = C::dim;
  using S = typename C::stepper;
  auto fused = pour_on_base<D, S>();
  auto plain = pour_on_base<D, EveryParticle<S>>();
  std::vector<double> seen_fused, seen_plain;
  fused.add_observer(7, [&](auto& s) {
    seen_fused.push_back(s.kinetic_energy());
    seen_fused.push_back(s.particles().v.back()[D - 1]);
  });
  plain.add_observer(7, [&](auto& s) {
    seen_plain.push_back(s.kinetic_energy());
    seen_plain.push_back(s.particles().v.back()[D - 1]);
  });
  fused.run(4001);
  plain.run(4001);
  check_same_bits(fused, plain);
  CHECK(seen_fused.size() == 2 * 571);
  CHECK(seen_fused == seen_plain);
  // run_until: the state the predicate sees (every 250 steps) is whole.
  std::vector<double> ke_fused, ke_plain;
  auto settled_fused = [&](const auto& s) {
    ke_fused.push_back(s.kinetic_energy());
    return ke_fused.back() < 1e-9;
  };
  auto settled_plain = [&](const auto& s) {
    ke_plain.push_back(s.kinetic_energy());
    return ke_plain.back() < 1e-9;
  };
  fused.run_until(settled_fused, 3000, 250);
  plain.run_until(settled_plain, 3000, 250);
  CHECK(ke_fused.size() == 12);
  CHECK(ke_fused == ke_plain);
  check_same_bits(fused, plain);
}
