// The fix-pour inserter (LAMMPS fix pour's protocol): batch size from the largest grain,
// the period nfreq, the insertion velocity, no overlaps, short batches, seeds, 2D and 3D.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "grainline/deposition/fix_pour.hpp"
#include "grainline/deposition/pour.hpp"
#include "grainline/deposition/region.hpp"
#include "grainline/deposition/scenes.hpp"
#include "grainline/simulation.hpp"
#include "../support/scenes.hpp"

using namespace grainline;
using namespace grainline::deposition;
using grainline::test::min_gap;

namespace {
constexpr double d = k_paper_diameter;

template <int D, class Region>
FixPourInserter<D, Region> pour(const Region& r, double fraction, std::uint64_t total, double v0 = 0,
                                SizeDistribution sizes = SizeDistribution::paper()) {
  typename FixPourInserter<D, Region>::Config c;
  c.region = r;
  c.fraction = fraction;
  c.total = total;
  c.vertical_velocity = v0;
  c.sizes = sizes;
  c.warn = [](const std::string&) {};
  return FixPourInserter<D, Region>(c);
}

const BoxRegion<2> paper_a{Vec2(-5 * d, 60 * d), Vec2(5 * d, 110 * d)};  // 10 x 50 d_p at 60 d_p
}  // namespace

TEST_CASE("fix pour: the batch size counts grains of the LARGEST diameter, so 0.2 fills 0.14") {
  // nper = floor(fraction * measure / measure(r_max)), integers: exact. Region (a): 500 d_p^2,
  // r_max = 0.6 d_p: floor(100 / (pi 0.36)) = 88; monodisperse d_p: floor(100 / (pi/4)) = 127.
  CHECK(pour<2>(paper_a, 0.2, 1000).batch_size() == 88);
  CHECK(pour<2>(paper_a, 0.2, 1000, 0, SizeDistribution::monodisperse(d)).batch_size() == 127);
  // 3D: cylinder R 7 d_p, L 60 d_p at 0.1: floor(0.1 pi 49 60 / (4/3 pi 0.216)) = floor(1020.8).
  CHECK(pour<3>(CylinderRegion{0, 0, 7 * d, 50 * d, 110 * d}, 0.1, 5000).batch_size() == 1020);
  // Block 18 x 23 x 100 d_p (the 3D silo's region) at 0.1: floor(4140 / 0.9048) = 4575.
  CHECK(pour<3>(BoxRegion<3>{Vec3(-9 * d, -11.5 * d, 0), Vec3(9 * d, 11.5 * d, 100 * d)}, 0.1, 9000).batch_size() ==
        4575);
  // A first batch into an empty region requests 88; heights are biased to the top (see
  // below), where the grains crowd, so fix pour's pooled 50 attempts a grain may leave a
  // few out (measured: 86 placed at the default seed). Placed + missing = requested,
  // exactly. Their area is about n x the mean grain area pi/4 <d^2> = 0.7958 d_p^2
  // (<d^2> = 1 + 0.2^2/3): 0.140 of the region at 88. n draws of d^2 (sd 0.27 d_p^2) give
  // the sum to +-3 % (one sd), and up to 10 % of the grains may be missing: band 0.12-0.15.
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  auto ins = pour<2>(paper_a, 0.2, 1000);
  const auto n = ins.maybe_insert(sim);
  CHECK(n + ins.missing() == 88);
  CHECK(n >= 80);
  double area = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) area += k_pi * std::pow(sim.particles().radius[i], 2);
  const double phi = area / paper_a.measure();
  MESSAGE("first batch fills ", phi, " of the region (nominal 0.2)");
  CHECK(phi > 0.12);
  CHECK(phi < 0.15);
}

TEST_CASE("fix pour: batches come every nfreq = round(t_fall / dt) steps, t_fall from the closed form") {
  // From rest through H: t = sqrt(2 H / g); with v0 < 0: t = (v0 + sqrt(v0^2 + 2 g H)) / g.
  const double g = k_standard_gravity, H = 50 * d, dt = 5.1137e-6;
  CHECK(fall_time(H, 0, g) == doctest::Approx(std::sqrt(2 * H / g)).epsilon(1e-15));
  CHECK(fall_time(H, -1.0, g) == doctest::Approx((-1 + std::sqrt(1 + 2 * g * H)) / g).epsilon(1e-15));
  const auto nfreq = fix_pour_period(H, 0, g, dt);
  CHECK(nfreq == static_cast<std::uint64_t>(std::llround(std::sqrt(2 * H / g) / dt)));
  MESSAGE("region (a): nfreq = ", nfreq, " steps (", std::sqrt(2 * H / g), " s)");
  // A run inserts exactly on those steps: integers, exact. Region (b) (10 d_p tall) keeps
  // the run short.
  const BoxRegion<2> b{Vec2(-5 * d, 45 * d), Vec2(5 * d, 55 * d)};
  Simulation<2> sim(contact::HookeHistory{}, dt);
  auto ins = pour<2>(b, 0.4, 120);
  std::vector<std::uint64_t> at;
  while (!ins.done()) {
    if (ins.maybe_insert(sim) > 0) at.push_back(sim.step());
    sim.run(std::max<std::uint64_t>(1, ins.steps_to_next_insertion(sim)));
  }
  const auto nb = fix_pour_period(10 * d, 0, g, dt);
  // 35 a batch: 4 batches if none is short (35 + 35 + 35 + 15), more otherwise.
  REQUIRE(at.size() >= 4);
  for (std::size_t k = 0; k < at.size(); ++k) CHECK(at[k] == k * nb);
  CHECK(ins.inserted() == 120);
}

TEST_CASE("fix pour: a grain enters with v = -sqrt(v0^2 + 2 g (top - y)), lateral speeds in their range") {
  // The closed form of a fall from the top of the region; same operations, so equal to
  // rounding (1e-14 relative).
  for (double v0 : {0.0, -0.5}) {
    Simulation<2> sim(contact::HookeHistory{}, 5e-6);
    typename FixPourInserter<2, BoxRegion<2>>::Config c;
    c.region = paper_a;
    c.total = 300;
    c.vertical_velocity = v0;
    c.lateral_lo = {-0.1};
    c.lateral_hi = {0.2};
    FixPourInserter<2, BoxRegion<2>> ins(c);
    ins.maybe_insert(sim);
    const auto& p = sim.particles();
    REQUIRE(p.size() == ins.inserted());
    REQUIRE(p.size() >= 80);
    double lowest = 1e300, highest = -1e300;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double expect = -std::sqrt(v0 * v0 + 2 * k_standard_gravity * (paper_a.hi.y() - p.x[i].y()));
      CHECK(p.v[i].y() == doctest::Approx(expect).epsilon(1e-14));
      CHECK(p.v[i].x() >= -0.1);
      CHECK(p.v[i].x() <= 0.2);
      // Centres anywhere in the region, as fix pour draws them (no inset by the radius).
      CHECK(paper_a.contains_center(p.x[i]));
      lowest = std::min(lowest, p.x[i].y());
      highest = std::max(highest, p.x[i].y());
    }
    // Heights are biased up (h = top - u^2 H): the median height is top - H/4.
    std::vector<double> y;
    for (std::size_t i = 0; i < p.size(); ++i) y.push_back(p.x[i].y());
    const std::size_t mid = y.size() / 2;
    std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(mid), y.end());
    // ~88 draws: the median's u is 0.5 +- 0.053 (one sd), so top - u^2 H within 0.16-0.36 H
    // (about 2 sd each way; the seed is fixed, so this is a check of the law, not luck).
    CHECK(y[mid] > paper_a.hi.y() - 0.36 * 50 * d);
    CHECK(y[mid] < paper_a.hi.y() - 0.16 * 50 * d);
  }
}

TEST_CASE("fix pour: no overlaps with the grains already near the region, nor within a batch (2D and 3D)") {
  // Two batches with no time between them (the worst case), over a fixed obstacle: the
  // second, in a region overlapping the first's lower half, must avoid the first batch
  // and the obstacle. Strict gaps (touching counts as overlap in fix pour).
  {
    Simulation<2> sim(contact::HookeHistory{}, 5e-6);
    sim.add_particle(Vec2(0, 80 * d), 2 * d, Role::base);
    auto ins = pour<2>(paper_a, 0.2, 1000);
    ins.maybe_insert(sim);
    auto again = pour<2>(BoxRegion<2>{Vec2(-5 * d, 40 * d), Vec2(5 * d, 90 * d)}, 0.2, 1000);
    again.maybe_insert(sim);
    CHECK(again.inserted() > 40);
    CHECK(sim.particles().size() == 1 + ins.inserted() + again.inserted());
    CHECK(min_gap(sim) > 0);
  }
  {
    Simulation<3> sim(contact::HookeHistory{}, 5e-6);
    const CylinderRegion cyl{0, 0, 7 * d, 50 * d, 60 * d};
    auto ins = pour<3>(cyl, 0.1, 2000);
    ins.maybe_insert(sim);
    FixPourInserter<3, CylinderRegion> again(ins.config());
    again.maybe_insert(sim);
    CHECK(sim.particles().size() == 2 * ins.batch_size());
    CHECK(min_gap(sim) > 0);
    for (std::size_t i = 0; i < sim.particles().size(); ++i) CHECK(cyl.contains_center(sim.particles().x[i]));
  }
}

TEST_CASE("fix pour: a short batch inserts what fits and warns, the rest is not carried to the next batch") {
  // A fixed sphere of radius 2.5 d_p at the centre of a 4 x 4 d_p region covers it (every
  // centre is within 2.83 d_p of it): the first batch places nothing. Once it is removed,
  // the next batches request nper = floor(0.2 x 16 / (pi/4)) = 4 each, not 4 + 4.
  Simulation<2> sim(contact::HookeHistory{}, 5e-6);
  const BoxRegion<2> box{Vec2(-2 * d, 10 * d), Vec2(2 * d, 14 * d)};
  sim.add_particle(Vec2(0, 12 * d), 2.5 * d, Role::base);
  typename FixPourInserter<2, BoxRegion<2>>::Config c;
  c.region = box;
  c.total = 10;
  c.sizes = SizeDistribution::monodisperse(d);
  std::vector<std::string> warnings;
  c.warn = [&](const std::string& m) { warnings.push_back(m); };
  FixPourInserter<2, BoxRegion<2>> ins(c);
  REQUIRE(ins.batch_size() == 4);
  CHECK(ins.maybe_insert(sim) == 0);
  CHECK(ins.short_batches() == 1);
  CHECK(ins.missing() == 4);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("placed 0 of 4") != std::string::npos);
  sim.remove_particles_if([](const auto& p, std::size_t i) { return p.is_fixed(i); });
  std::vector<std::size_t> per_batch;
  while (!ins.done()) {
    const auto n = ins.maybe_insert(sim);
    if (n > 0) per_batch.push_back(n);
    sim.run(std::max<std::uint64_t>(1, ins.steps_to_next_insertion(sim)));
  }
  CHECK(per_batch == std::vector<std::size_t>{4, 4, 2});  // 10 in all, after 4 batches
  CHECK(ins.batches() == 4);
  CHECK(ins.missing() == 4);
  CHECK(warnings.size() == 1);
}

TEST_CASE("fix pour: a scene poured with the same seed is the same bit for bit, another seed differs") {
  auto poured = [](std::uint64_t seed) {
    PileConfig c;
    c.particles = 100;
    c.source = PileSource::narrow_b;
    c.seed = seed;
    auto dep = make_pile_2d(c);
    REQUIRE(dep.inserter.kind() == InserterKind::pour);  // the scenes' default
    PourOptions o;
    o.time_limit = 0.2;
    pour_and_settle(dep.sim, dep.inserter, o);
    std::vector<double> out;
    const auto& p = dep.sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      out.push_back(p.x[i].x());
      out.push_back(p.x[i].y());
      out.push_back(p.v[i].y());
    }
    return out;
  };
  const auto a = poured(7), b = poured(7), c = poured(8);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("fix pour: refusals name the problem") {
  using Pour2 = FixPourInserter<2, BoxRegion<2>>;
  Pour2::Config c;
  c.region = paper_a;
  c.total = 10;
  c.vertical_velocity = 1.0;
  CHECK_THROWS_WITH_AS(Pour2{c}, doctest::Contains("must be <= 0"), grainline::Error);
  c.vertical_velocity = 0;
  c.fraction = 1e-4;  // less than one grain of the largest size
  CHECK_THROWS_WITH_AS(Pour2{c}, doctest::Contains("no grain"), grainline::Error);
  c.fraction = 0.2;
  SimulationOptions<2> o;
  o.gravity = Vec2(1.0, -9.81);
  Simulation<2> sim(contact::HookeHistory{}, 5e-6, o);
  FixPourInserter<2, BoxRegion<2>> ins(c);
  CHECK_THROWS_WITH_AS(ins.maybe_insert(sim), doctest::Contains("straight down"), grainline::Error);
  CHECK_THROWS_WITH_AS(parse_inserter("rain"), doctest::Contains("unknown inserter"), grainline::Error);
}
