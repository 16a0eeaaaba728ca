// The pair contacts are evaluated in SIMD batches (with AVX: records read as whole vectors
// and transposed into lanes, forces transposed back); with options.batching = scalar, or
// with the energy ledger on, they are evaluated one contact at a time in plain doubles. Both must be the same arithmetic, so
// the same trajectory to the last bit: any slip in the gather or the write-back (a lane
// mixed up, a shift, a torque sign, a history written to the wrong pair) shows here.
// The prefetch of each contact's data ahead (SimulationOptions::prefetch_from_particles,
// off below 64 000 particles, forced on here) must change nothing either.
#include <doctest/doctest.h>

#include <type_traits>

#include "../support/scenes.hpp"

using namespace grainline;

namespace {

// A dense, jostling polydisperse gas in a box (walls) or, with `periodic`, in a box
// periodic along every axis but the vertical, run long enough for contacts to load,
// slide and open.
enum class Path { simd, scalar, ledger, prefetch };

template <int D, class Law>
std::vector<Vec<D>> run(const contact::ContactParams& p, Path path, bool periodic) {
  SimulationOptions<D> o;
  o.track_energy = path == Path::ledger;
  o.batching = path == Path::scalar ? ContactBatching::scalar : ContactBatching::simd;
  if (path == Path::prefetch) o.prefetch_from_particles = 0;
  const int n = D == 2 ? 16 : 7;
  const double L = n * 1.3 * 0.01;
  if (periodic) {
    o.domain.lo = Vec<D>::Zero();
    o.domain.hi = Vec<D>::Constant(L);
    o.domain.hi[D - 1] = 10 * L;
    for (int k = 0; k < D - 1; ++k) o.domain.set(k, Bound::periodic);
  }
  Simulation<D, Law> sim(Law(p), 5e-6, o);  // walls: the same law and parameters
  if (periodic) sim.add_wall(PlaneWall<D>::floor(0.0, p));
  else test::box_walls(sim, L, p);
  test::lattice_gas(sim, n, 0.01, 7, 0.8);
  sim.run(20000);
  // The comparison is about contacts: dozens at the end (full and part-filled batches),
  // thousands made and broken on the way down.
  CHECK(sim.contact_count() > 15u);
  // Prefetching starts 32 contacts ahead of the batch: the Hooke runs end with enough
  // contacts that it ran (the stiffer Hertz runs end with 20-31).
  if (path == Path::prefetch && std::is_same_v<Law, contact::HookeHistory>) CHECK(sim.contact_count() > 40u);
  return sim.particles().x;
}

template <int D, class Law>
void check_law(const contact::ContactParams& p) {
  for (bool periodic : {false, true}) {
    CAPTURE(periodic);
    const auto batched = run<D, Law>(p, Path::simd, periodic);
    // The lane width chosen directly, and the ledger's path (which must also be one lane).
    CHECK(batched == run<D, Law>(p, Path::scalar, periodic));
    CHECK(batched == run<D, Law>(p, Path::ledger, periodic));
    CHECK(batched == run<D, Law>(p, Path::prefetch, periodic));
  }
}

}  // namespace

TEST_CASE_TEMPLATE("lanes: contacts in SIMD batches give the bits of one contact at a time", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  const auto p = contact::ContactParams::paper_default();
  SUBCASE("Hooke with history (tangential spring, slider)") { check_law<D, contact::HookeHistory>(p); }
  SUBCASE("Hertz with history (R_eff per pair)") {
    // k_n sqrt(R_eff delta) at a typical overlap of 1e-5 m is ~1e5 N/m, the linear k_n.
    check_law<D, contact::HertzHistory>(contact::ContactParams::from_kn(2e8, 2750));
  }
  SUBCASE("frictionless (no per-contact state)") { check_law<D, contact::HookeFrictionless>(p); }
}
