// Free flight (SimulationOptions::free_flight): a grain with nothing within the skin may
// move up to half its clearance before the neighbour list is rebuilt, instead of half the
// skin. It must be exact: no contact may ever be missed. Checked three ways on a rain of
// sparse grains falling onto a bed in a walled box (the pour that the option is for):
//  - with the cell sort off, the trajectory is the same to the last bit as with the skin
//    rule (only non-touching candidates differ), while the rebuilds drop;
//  - with the sort on, at every step the engine's contact count equals a brute-force count
//    of touching pairs and wall contacts (fails if the allowances are too large: checked
//    by doubling them);
//  - a checkpoint mid-fall resumes to the same bits (the allowances are rebuilt on load).
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "../support/scenes.hpp"

using namespace grainline;

namespace {

constexpr double k_d = 0.01;

constexpr int k_bed = 10;                 // bed grains per horizontal axis
constexpr double k_box = k_bed * 1.3 * k_d;  // inner width of the walled box

// A box of plane walls k_box wide; removal bounds 5 d outside the walls.
template <int D>
Simulation<D> walled_box(bool free_flight, std::uint32_t sort_every) {
  const auto p = contact::ContactParams::paper_default();
  SimulationOptions<D> o;
  o.free_flight = free_flight;
  o.sort_every_rebuilds = sort_every;
  o.domain = Domain<D>::box(Vec<D>::Constant(-5 * k_d), Vec<D>::Constant(k_box + 40 * k_d));
  Simulation<D> sim(contact::HookeHistory(p), 5e-6, o);
  test::box_walls(sim, k_box, p);
  return sim;
}

// The bed: k_bed^(D-1) x 3 grains at rest on a 1.3 d lattice, jittered.
template <int D>
void add_bed(Simulation<D>& sim, Rng& rng) {
  int bed = 1;
  for (int k = 0; k < D - 1; ++k) bed *= k_bed;
  for (int s = 0; s < bed * 3; ++s) {
    Vec<D> x;
    int c = s;
    for (int k = 0; k < D - 1; ++k) {
      x[k] = (c % k_bed + 0.5) * 1.3 * k_d + 0.04 * k_d * (rng.uniform() - 0.5);
      c /= k_bed;
    }
    x[D - 1] = (c + 0.5) * 1.3 * k_d;
    sim.add_particle(x, k_d * (0.4 + 0.2 * rng.uniform()), Role::bulk, Vec<D>::Zero());
  }
}

// The bed and, above it, a sparse rain (3 d apart) released at 1 m/s downwards.
template <int D>
Simulation<D> rain(bool free_flight, std::uint32_t sort_every) {
  auto sim = walled_box<D>(free_flight, sort_every);
  Rng rng(11);
  const int per_axis = 4;  // rain grains per horizontal axis, 3 d apart
  const int layers = D == 2 ? 8 : 4;
  int total = 1;
  for (int k = 0; k < D - 1; ++k) total *= per_axis;
  for (int s = 0; s < total * layers; ++s) {
    Vec<D> x;
    int c = s;
    for (int k = 0; k < D - 1; ++k) {
      x[k] = (c % per_axis + 0.6) * 3 * k_d + 0.2 * k_d * rng.uniform();
      c /= per_axis;
    }
    x[D - 1] = 8 * k_d + 3 * k_d * c + 0.2 * k_d * rng.uniform();
    // released moving down, as fix pour releases grains (v = -sqrt(2 g h) from the top)
    Vec<D> v = Vec<D>::Zero();
    v[D - 1] = -1.0;
    sim.add_particle(x, k_d * (0.4 + 0.2 * rng.uniform()), Role::bulk, v);
  }
  add_bed(sim, rng);
  return sim;
}

// The case the extra reach of fast grains is for: a dense block of grains (gaps 0.1-0.25 d)
// falling together at ~3 m/s, jostling (+-0.3 m/s), onto the same bed. At 3 m/s a grain's
// extra reach is ~0.5 d, so its listed partners reach past the search's 3^D block.
template <int D>
Simulation<D> stream(bool free_flight, std::uint32_t sort_every) {
  auto sim = walled_box<D>(free_flight, sort_every);
  Rng rng(5);
  const int per_axis = 3, layers = D == 2 ? 8 : 4;
  int total = 1;
  for (int k = 0; k < D - 1; ++k) total *= per_axis;
  for (int s = 0; s < total * layers; ++s) {
    Vec<D> x, v;
    int c = s;
    for (int k = 0; k < D - 1; ++k) {
      x[k] = 0.5 * k_box + (c % per_axis - 1) * 1.1 * k_d;
      v[k] = 0.3 * (2 * rng.uniform() - 1);
      c /= per_axis;
    }
    x[D - 1] = 6 * k_d + 1.1 * k_d * c;
    v[D - 1] = -3.0 + 0.3 * (2 * rng.uniform() - 1);
    sim.add_particle(x, k_d * (0.45 + 0.05 * rng.uniform()), Role::bulk, v);
  }
  add_bed(sim, rng);
  return sim;
}

// Touching pairs (overlap > 0, two fixed ones excepted) and wall contacts, by brute force.
template <int D>
std::size_t brute_force_contacts(const Simulation<D>& sim) {
  const auto& p = sim.particles();
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.is_fixed(i) && p.is_fixed(j)) continue;
      const double r = p.radius[i] + p.radius[j];
      if ((p.x[i] - p.x[j]).squaredNorm() < r * r) ++n;
    }
    if (p.is_fixed(i)) continue;
    for (const auto& w : sim.walls())
      if (w.distance(p.x[i]) < p.radius[i]) ++n;
  }
  return n;
}

}  // namespace

TEST_CASE_TEMPLATE("free flight: the same trajectory as the skin rule, with fewer rebuilds", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // The cell sort off: it runs every k rebuilds, so with fewer rebuilds it would reorder
  // the particles at other steps and change the order in which forces are summed.
  auto on = rain<D>(true, 0);
  auto off = rain<D>(false, 0);
  // 0.03 s: the bed settles, the rain falls 3.4 cm and has not reached it yet ...
  on.run(6000);
  off.run(6000);
  const double in_flight = static_cast<double>(on.rebuild_count()) / static_cast<double>(off.rebuild_count());
  // ... then 0.225 s: the rain lands and bounces on the bed
  on.run(54000);
  off.run(54000);
  CHECK(on.contact_count() > 20u);
  // Bit for bit: every contact the skin rule sees, free flight sees, with the same history.
  CHECK(on.particles().x == off.particles().x);
  CHECK(on.particles().v == off.particles().v);
  // The point of it: falling grains trigger most rebuilds under the skin rule. Measured:
  // in flight 0.12 (2D) and 0.14 (3D; the bed settling meanwhile rebuilds both), overall
  // 0.13 and 0.23 (with reaches for 200 steps of flight and refines within 200: 0.41/0.43
  // and 0.31/0.44; before fast grains got their extra reach 0.42 and 0.60); asked: below
  // 0.6 and 0.8.
  const double overall = static_cast<double>(on.rebuild_count()) / static_cast<double>(off.rebuild_count());
  MESSAGE("rebuilds, free flight / skin rule: in flight ", in_flight, ", overall ", overall);
  CHECK(in_flight < 0.6);
  CHECK(overall < 0.8);
}

TEST_CASE_TEMPLATE("free flight: no contact is ever missed (brute force at every step)", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  auto sim = rain<D>(true, 5);  // the sort on, often
  std::size_t mismatches = 0, checked = 0;
  sim.add_observer(1, [&](const Simulation<D>& s) {
    ++checked;
    if (s.contact_count() != brute_force_contacts(s)) ++mismatches;
  });
  sim.run(D == 2 ? 40000 : 20000);
  CHECK(checked > 0u);
  CHECK(mismatches == 0u);
}

TEST_CASE("free flight: a checkpoint mid-fall resumes to the same bits") {
  constexpr int D = 2;
  auto a = rain<D>(true, 5);
  a.run(15000);  // grains in flight, some landed
  const std::string path = "test_free_flight.ckpt";
  a.save_checkpoint(path);
  auto b = Simulation<D>::load_checkpoint(path);
  std::remove(path.c_str());
  a.run(20000);
  b.run(20000);
  CHECK(a.rebuild_count() == b.rebuild_count());
  CHECK(a.particles().x == b.particles().x);
}

TEST_CASE_TEMPLATE("free flight: a dense stream at 3 m/s misses no contact, the same bits, fewer rebuilds", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // Brute force at every step with the sort on (the fast grains' widened listing and
  // clearances at work in a crowd; the partners two cells away are checked head on below) ...
  auto sim = stream<D>(true, 5);
  std::size_t mismatches = 0, checked = 0;
  sim.add_observer(1, [&](const Simulation<D>& s) {
    ++checked;
    if (s.contact_count() != brute_force_contacts(s)) ++mismatches;
  });
  sim.run(D == 2 ? 16000 : 10000);  // the stream lands at ~5 000 steps and splashes
  CHECK(checked > 0u);
  CHECK(mismatches == 0u);
  // ... and, with the sort off, the same trajectory as the skin rule with fewer rebuilds.
  // Measured: 0.13 (2D) and 0.19 (3D) of the skin rule's rebuilds (0.24 and 0.27 with
  // reaches for 200 steps of flight); asked: below 0.5.
  auto on = stream<D>(true, 0);
  auto off = stream<D>(false, 0);
  on.run(12000);
  off.run(12000);
  MESSAGE("contacts at the end: ", on.contact_count());
  CHECK(on.contact_count() > 5u);  // landed on the bed
  CHECK(on.particles().x == off.particles().x);
  const double ratio = static_cast<double>(on.rebuild_count()) / static_cast<double>(off.rebuild_count());
  MESSAGE("dense stream: rebuilds, free flight / skin rule ", ratio);
  CHECK(ratio < 0.5);
}

TEST_CASE_TEMPLATE("free flight: two fast grains two cells apart, head on, meet on time", Dim,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = Dim::value;
  // r = 0.5 d, 2 d apart, +-3 m/s: each grain's extra reach is at its cap r_max + skin/2 =
  // 0.55 d, so the pair is listed (range 2.2 d) though its cells are two apart: the rows'
  // 3^D search does not see it, the far-pair pass must. Missed, each grain's clearance
  // would be the 1.1 d horizon and the list rebuilt after ~370 steps, past the contact at
  // ~330 (checked by dropping the pass: both dimensions fail).
  SimulationOptions<D> o;
  o.gravity = Vec<D>::Zero();
  o.sort_every_rebuilds = 0;
  o.domain = Domain<D>::box(Vec<D>::Constant(-10 * k_d), Vec<D>::Constant(10 * k_d));
  Simulation<D> sim(contact::HookeHistory(contact::ContactParams::paper_default()), 5e-6, o);
  Vec<D> x = Vec<D>::Zero(), v = Vec<D>::Zero();
  x[0] = -1.0 * k_d;
  v[0] = 3.0;
  sim.add_particle(x, 0.5 * k_d, Role::bulk, v);
  sim.add_particle(Vec<D>(-x), 0.5 * k_d, Role::bulk, Vec<D>(-v));
  // Two grains at rest far away span the grid (cells of 1.1 d from x = -8 d): the movers
  // sit in cells 6 and 8 along x.
  x[0] = -8 * k_d;
  sim.add_particle(x, 0.5 * k_d);
  sim.add_particle(Vec<D>(-x), 0.5 * k_d);
  std::size_t mismatches = 0, touching = 0;
  sim.add_observer(1, [&](const Simulation<D>& s) {
    if (s.contact_count() != brute_force_contacts(s)) ++mismatches;
    touching += s.contact_count();
  });
  sim.run(600);
  CHECK(touching > 0u);
  CHECK(mismatches == 0u);
  CHECK(sim.particles().v[0][0] < 0.0);  // bounced
}
