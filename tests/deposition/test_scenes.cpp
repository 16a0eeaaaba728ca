// Small versions of the paper's scenes: they pour, settle, conserve mass, and have sane
// shapes; silo walls carry the tangential forces their kind implies.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "grainline/analysis/pile_metrics.hpp"
#include "grainline/deposition/scenes.hpp"

using namespace grainline;
using namespace grainline::deposition;

TEST_CASE("2D narrow-source (b) pile (400 particles): settles, conserves mass, angle of repose in 8-30 degrees") {
  // Source (b) (10 x 10 d_p at 45 d_p): source (a) drops grains from up to 110 d_p, and on
  // a pile only a few layers high those impacts dig a crater (measured: 7 deg at 600
  // grains); the paper's piles are 10-20 times larger.
  PileConfig c;
  c.particles = 400;
  c.source = PileSource::narrow_b;
  c.seed = 3;
  auto dep = make_pile_2d(c);
  const auto r = pour_and_settle(dep.sim, dep.inserter);
  CHECK(r.reason == StopReason::settled);
  CHECK(r.ke_per_particle < 1e-12);
  CHECK(r.poured == 400);
  CHECK(r.resting + r.removed == r.poured);  // poured = resting + counted leavers
  const auto net = dep.sim.network();
  const auto s = analysis::pile_shape(net, dep.base_top, c.d);
  MESSAGE("H_P = ", s.height / c.d, " d_p, R_P = ", s.radius / c.d, " d_p, angle = ", s.angle_deg,
          " deg, core packing ", s.core_packing, ", Z = ", s.coordination);
  // The paper's 2D piles have 14.6-18.6 deg at ~6000 particles (Supp. Tables 1, 5); a
  // 400-particle pile is 6-8 layers high, its apex and foot are a particle or two off, so
  // its angle is allowed a wide band around that: 8-30 deg (measured: 12 deg). A
  // frictional pile outside it means broken friction (near 0) or broken contacts (steep).
  CHECK(s.angle_deg > 8);
  CHECK(s.angle_deg < 30);
  // Random 2D packings of polydisperse discs: 0.75-0.86. The core of so small a pile is a
  // strip about 1.5 d_p high, and counting particles by their centres there moves the
  // fraction by ~+-0.07, so the band is 0.7-0.95. Mean coordination of a static
  // frictional packing: 3-4.5.
  CHECK(s.core_packing > 0.7);
  CHECK(s.core_packing < 0.95);
  CHECK(s.coordination > 2.5);
  CHECK(s.coordination < 4.5);
}

TEST_CASE("2D narrow source (b), batch inserter: 300 batches at area fraction 0.4, each after the last has just left, all insert") {
  // The batch protocol's fill-to-0.4 (fix pour asks for 0.28 in fact, which always fits).
  // 0.4 is close to the random-insertion limit in the 10 x 10 d_p box, and a batch that has
  // just left (every grain's lowest point below the region) still pokes into its lower
  // strip. A 3000-grain ensemble of 8 piles (~480 batches) once failed with a batch
  // jammed at 0.87 of the target while short batches were accepted only from 0.9. Here each
  // scene gets the previous batch (from another seed) translated down until it has just
  // left, then inserts one batch. Measured: 9 of 300 short, the lowest at 0.94 of the
  // target; the failing batch was a rarer tail, so this checks the mechanism (short
  // batches happen, none stops below the accepted share), not that one draw.
  std::uint64_t short_batches = 0;
  double lowest = 1;
  for (std::uint64_t k = 0; k < 300; ++k) {
    PileConfig c;
    c.particles = 3000;
    c.source = PileSource::narrow_b;
    c.seed = 1000 + k;
    c.inserter = InserterKind::batch;
    auto prev = make_pile_2d(c);
    prev.inserter.batch().insert_batch(prev.sim);
    const double bottom = prev.inserter.region().bottom();
    const auto& pp = prev.sim.particles();
    double top = -1e300;
    for (std::size_t i = 0; i < pp.size(); ++i)
      if (!pp.is_fixed(i)) top = std::max(top, pp.x[i].y() - pp.radius[i]);
    const double drop = top - bottom + 1e-9 * c.d;
    c.seed = 5000 + k;
    auto dep = make_pile_2d(c);
    for (std::size_t i = 0; i < pp.size(); ++i)
      if (!pp.is_fixed(i)) dep.sim.add_particle(Vec2(pp.x[i].x(), pp.x[i].y() - drop), pp.radius[i]);
    REQUIRE_NOTHROW(dep.inserter.batch().insert_batch(dep.sim));
    short_batches += dep.inserter.short_batches();
    lowest = std::min(lowest, dep.inserter.batch().last_fraction() / 0.4);
  }
  MESSAGE(short_batches, " of 300 batches short; the lowest reached ", lowest, " of the target");
  // Accepted short from 0.8 of the target: none may have stopped below that.
  CHECK(lowest >= 0.8);
}

TEST_CASE("2D pile: source_bottom moves the pouring region to the asked height, keeps its size, bad values refused") {
  // Geometry, so exact up to the rounding of d_p multiples (1e-12 of d_p).
  for (const PileSource src : {PileSource::narrow_a, PileSource::narrow_b, PileSource::rained}) {
    PileConfig c;
    c.particles = 1000;
    c.source = src;
    const auto ref = make_pile_2d(c).inserter.region();
    c.source_bottom = 25;
    const auto dep = make_pile_2d(c);
    const auto r = dep.inserter.region();
    CHECK(r.bottom() == doctest::Approx(25 * c.d).epsilon(1e-12));
    CHECK(r.hi.y() - r.lo.y() == doctest::Approx(ref.hi.y() - ref.lo.y()).epsilon(1e-12));
    CHECK(r.lo.x() == ref.lo.x());
    CHECK(r.hi.x() == ref.hi.x());
    // The domain still ends 5 d_p above the region (nothing poured is removed at once).
    CHECK(dep.sim.options().domain.hi.y() == doctest::Approx(r.hi.y() + 5 * c.d).epsilon(1e-12));
  }
  PileConfig bad;
  bad.particles = 1000;
  bad.source_bottom = 1;  // the region would touch the base line
  CHECK_THROWS_WITH_AS(make_pile_2d(bad), doctest::Contains("source_bottom"), grainline::Error);
  bad.source_bottom = std::nan("");
  CHECK_THROWS_WITH_AS(make_pile_2d(bad), doctest::Contains("source_bottom"), grainline::Error);
  bad.source_bottom = 30;
  CHECK_THROWS_WITH_AS(make_pile_3d(bad), doctest::Contains("2D knob"), grainline::Error);
}

TEST_CASE("scenes: the engine knobs of SceneCommon reach the simulation's options (2D and 3D piles)") {
  // The paired neighbour-search study (docs/speed-accuracy.md, section 5) sets them here.
  PileConfig c;
  c.particles = 1000;
  c.source = PileSource::narrow_b;
  {
    const auto dep = make_pile_2d(c);  // defaults: those of SimulationOptions
    CHECK(dep.sim.options().free_flight == SimulationOptions<2>{}.free_flight);
    CHECK(dep.sim.options().sort_every_rebuilds == SimulationOptions<2>{}.sort_every_rebuilds);
  }
  c.free_flight = false;
  c.sort_every_rebuilds = 0;
  c.skin = 0.4;
  c.neighbor = NeighborMethod::kd_tree;
  c.sleep.enabled = true;
  c.sleep.speed = 3e-3;
  const auto d2 = make_pile_2d(c);
  CHECK_FALSE(d2.sim.options().free_flight);
  CHECK(d2.sim.options().sort_every_rebuilds == 0);
  CHECK(d2.sim.options().skin == doctest::Approx(0.4 * c.d).epsilon(1e-15));
  CHECK(d2.sim.options().neighbor == NeighborMethod::kd_tree);
  CHECK(d2.sim.options().sleep.enabled);
  CHECK(d2.sim.options().sleep.speed == 3e-3);
  c.sort_every_rebuilds = 7;
  c.source = PileSource::narrow_a;  // (b) is a 2D protocol
  const auto d3 = make_pile_3d(c);
  CHECK_FALSE(d3.sim.options().free_flight);
  CHECK(d3.sim.options().sort_every_rebuilds == 7);
}

TEST_CASE("2D silo: the fill height matches N, the width and a packing fraction of 0.82 +- 10 %") {
  SiloConfig c;
  c.width = 10;
  c.particles = 250;
  c.seed = 2;
  auto dep = make_silo_2d(c);
  PourOptions o;
  o.ke_per_particle = 1e-10;  // enough to measure a height
  const auto r = pour_and_settle(dep.sim, dep.inserter, o);
  CHECK(r.removed == 0);
  const auto net = dep.sim.network();
  const double h = analysis::fill_height(net, dep.base_top, c.d) / c.d;
  const double expected = silo_height_for_particles(2, c.width, 0, c.particles, c.sizes, c.d);
  MESSAGE("fill height ", h, " d_p, expected ", expected, " d_p");
  CHECK(h == doctest::Approx(expected).epsilon(0.1));
}

TEST_CASE("2D silo walls: frictionless planes carry no tangential force, rough walls do") {
  auto tangential_on_walls = [](SiloWalls w) {
    SiloConfig c;
    c.width = 8;
    c.particles = 120;
    c.walls = w;
    auto dep = make_silo_2d(c);
    PourOptions o;
    o.ke_per_particle = 1e-9;
    pour_and_settle(dep.sim, dep.inserter, o);
    const auto net = dep.sim.network();
    double ft = 0, fn = 0;
    for (const auto& k : net.contacts) {
      const bool on_wall = k.with_plane() ? net.planes[k.plane_index()].role == Role::wall
                                          : net.role[k.b] == Role::wall || net.role[k.a] == Role::wall;
      if (!on_wall) continue;
      ft += k.ft.norm();
      fn += k.fn;
    }
    return std::pair{ft, fn};
  };
  const auto [ft0, fn0] = tangential_on_walls(SiloWalls::smooth_frictionless);
  CHECK(fn0 > 0);
  CHECK(ft0 == 0.0);
  const auto [ft1, fn1] = tangential_on_walls(SiloWalls::rough);
  CHECK(fn1 > 0);
  CHECK(ft1 > 0.05 * fn1);
  const auto [ft2, fn2] = tangential_on_walls(SiloWalls::smooth_frictional);
  CHECK(ft2 > 0.05 * fn2);
}

TEST_CASE("2D silos of every wall type come to rest by the paper's criterion (1e-12 J per grain)") {
  // The frictionless-walled silo settles slowest (its grains slide along the walls, damped
  // only by grain-grain contacts; docs/deposition.md): the paper's W_s 20 / 12 W_s silo
  // needs 32 s. This small one must still reach the paper's criterion, not a relaxed one,
  // well inside a limit of 20 s (12x the slowest of the three, 1.7 s, when this was written).
  for (const auto w : {SiloWalls::rough, SiloWalls::smooth_frictional, SiloWalls::smooth_frictionless}) {
    SiloConfig c;
    c.width = 8;
    c.particles = 120;
    c.walls = w;
    c.seed = 3;
    auto dep = make_silo_2d(c);
    PourOptions o;
    o.time_limit = 20;
    const auto r = pour_and_settle(dep.sim, dep.inserter, o);
    MESSAGE(std::string(to_string(w)), ": at rest at ", r.sim_time, " s");
    CHECK(r.reason == StopReason::settled);
    CHECK(r.removed == 0);
  }
}

TEST_CASE("scene builders check their sizes before any cast or allocation (naming the size and the bound)") {
  // Each of these used to be undefined behaviour (an out-of-range double cast to int: a
  // base of one particle) or a std::bad_alloc.
  PileConfig p;
  p.particles = 10;
  p.base_half_width = 1e10;
  CHECK_THROWS_WITH_AS(make_pile_2d(p), doctest::Contains("2D pile: a base half width of 1e+10 d_p needs ~2e+10 fixed grains"),
                       grainline::Error);
  CHECK_THROWS_WITH_AS(make_pile_3d(p), doctest::Contains("3D pile: a base radius of 1e+10 d_p"), grainline::Error);
  p.base_half_width = 1e6;  // 3.6e12 lattice sites
  CHECK_THROWS_WITH_AS(make_pile_3d(p), doctest::Contains("at most 2e+07"), grainline::Error);
  p.base_half_width = std::nan("");
  CHECK_THROWS_WITH_AS(make_pile_2d(p), doctest::Contains("base half width must be a finite number >= 0"),
                       grainline::Error);
  p.base_half_width = -1;
  CHECK_THROWS_WITH_AS(make_pile_3d(p), doctest::Contains("base radius must be a finite number >= 0"), grainline::Error);
  p.base_half_width = 0;
  p.particles = 1000000000;  // beyond k_max_poured
  CHECK_THROWS_WITH_AS(make_pile_2d(p), doctest::Contains("at most 1e+08"), grainline::Error);

  SiloConfig s;
  s.width = 1e9;  // filled to 12 widths: ~1e19 grains, once cast to uint64 unchecked
  CHECK_THROWS_WITH_AS(make_silo_2d(s), doctest::Contains("2D silo: width 1e+09 d_p filled to 1.2e+10 d_p takes"),
                       grainline::Error);
  s.particles = 10;  // few grains, but a base of 1e9
  CHECK_THROWS_WITH_AS(make_silo_2d(s), doctest::Contains("2D silo: a width of 1e+09 d_p needs"), grainline::Error);
  s.width = 1e5;
  s.depth = 1e5;
  CHECK_THROWS_WITH_AS(make_silo_3d(s), doctest::Contains("3D silo: a width of 100000 d_p needs"), grainline::Error);
  s.width = std::nan("");
  CHECK_THROWS_WITH_AS(make_silo_2d(s), doctest::Contains("2D silo: width must be a finite number > 0"),
                       grainline::Error);
  s.width = 20;
  s.fill_height = -5;
  CHECK_THROWS_WITH_AS(make_silo_2d(s), doctest::Contains("fill height must be a finite number >= 0"), grainline::Error);

  HopperConfig h;
  h.particles = 10;
  h.base_half_width = 1e10;
  CHECK_THROWS_WITH_AS(make_hopper_2d(h), doctest::Contains("2D hopper: a base half width of 1e+10 d_p"),
                       grainline::Error);
  h.base_half_width = 0;
  h.l1 = std::nan("");
  CHECK_THROWS_WITH_AS(make_hopper_2d(h), doctest::Contains("2D hopper: l1 must be a finite number > 0"),
                       grainline::Error);
}

TEST_CASE("scene builders: the paper's sizes are inside the bounds") {
  PileConfig p;
  p.particles = 350000;  // the paper's 3D pile: a base of ~60 000 spheres
  CHECK_NOTHROW(deposition::detail::check_fixed("3D pile", "a base radius", 1.25 * expected_heap_radius(3, p.source, p.particles) + 10,
                                                k_pi * 130 * 130 / (std::sqrt(3.0) / 2)));
  SiloConfig s;
  s.width = 40;
  s.particles = 100;
  CHECK_NOTHROW(make_silo_2d(s));
}
