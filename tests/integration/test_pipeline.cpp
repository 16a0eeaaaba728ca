// The whole pipeline of the paper on one small pile, end to end: pour a ~150-grain 2D pile
// from a narrow source -> contact network -> R fields -> contact lines -> random walk (exact
// sweep and Monte Carlo) -> base-stress profiles (DEM and RW), and the invariants that must
// hold whatever the pile looks like: weight is conserved, lines stay inside the packing,
// profiles are normalised. Then the same through the ensemble accumulators (PileEnsemble,
// SiloEnsemble) that the paper driver uses. Runs in a few seconds.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "grainline/analysis/silo_ensemble.hpp"
#include "grainline/grainline.hpp"

using namespace grainline;

namespace {

/// Integral of a 2D base-stress profile (1/m) over the base: the sum of value x spacing,
/// each point standing for the half-way marks to its neighbours.
double integral(const std::vector<double>& x, const std::vector<double>& v) {
  double s = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(v[k])) continue;
    const double lo = k > 0 ? 0.5 * (x[k] + x[k - 1]) : x[k] - 0.5 * (x[1] - x[0]);
    const double hi = k + 1 < x.size() ? 0.5 * (x[k] + x[k + 1]) : x[k] + 0.5 * (x[k] - x[k - 1]);
    s += v[k] * (hi - lo);
  }
  return s;
}

/// Sum of the finite entries (profile bins without data are NaN).
double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x;
  return s;
}

struct Poured {
  analysis::ContactNetwork<2> net;
  deposition::PourResult result;
  double base_top = 0;
};

Poured pour_small_pile(std::uint64_t seed) {
  deposition::PileConfig c;
  c.particles = 150;
  c.source = deposition::PileSource::narrow_b;  // (a) drops from 110 d_p and digs a crater in so small a pile
  c.seed = seed;
  auto dep = deposition::make_pile_2d(c);
  Poured p;
  p.result = deposition::pour_and_settle(dep.sim, dep.inserter);
  p.net = dep.sim.network();
  p.base_top = dep.base_top;
  return p;
}

}  // namespace

TEST_CASE("pipeline: 150-grain 2D pile -> network -> fields -> lines -> RW -> base stress, invariants hold") {
  const Poured p = pour_small_pile(7);
  const auto& net = p.net;
  const double d = k_paper_diameter;
  REQUIRE(p.result.reason == deposition::StopReason::settled);
  REQUIRE(p.result.resting + p.result.removed == 150);
  net.validate();
  const double tw = net.total_weight(Role::bulk);
  REQUIRE(tw > 0);

  // Fields and lines. Field over the packing's extent, d_p cells.
  const auto R = analysis::contact_vectors(net);
  const auto grid = analysis::grid_covering(analysis::Cartesian<2>{}, net, d);
  analysis::VectorField<analysis::Cartesian<2>> field(grid);
  CHECK(analysis::bin_vectors(field, net, std::span<const Vec2>(R.r)) == p.result.resting);
  const analysis::GridSampler<2> sampler(field, 1);
  const auto seeds = analysis::seeds_along_top(sampler, 1);
  const auto lines = analysis::trace_streamlines<2>(sampler, std::span<const Vec2>(seeds));
  REQUIRE(!lines.lines.empty());
  // Every line point inside the packing's bounding box: the box of the particle centres
  // grown by one cell (d_p), because lines start at the centres of the cells those
  // particles fall in and interpolate between valid cell centres only.
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& x : net.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  std::size_t points = 0, outside = 0;
  for (const auto& l : lines.lines)
    for (const auto& x : l.points) {
      ++points;
      outside += (x.array() < lo.array() - d).any() || (x.array() > hi.array() + d).any();
    }
  CHECK(points > lines.lines.size());
  CHECK(outside == 0);

  // Random walk, exact expectation: every newton of bulk weight ends on the base, on a
  // plane or stranded on a dead end. Rounding only: the sweep adds ~1e3 numbers of ~1e-2 N.
  const auto rw = analysis::random_walk_exact(net);
  CHECK(rw.source_weight == doctest::Approx(tw).epsilon(1e-12));
  CHECK(std::abs(rw.balance()) < 1e-12 * tw);
  CHECK(rw.absorbed_by_particles() + rw.absorbed_by_planes() + rw.stranded_weight() ==
        doctest::Approx(tw).epsilon(1e-12));
  CHECK(rw.stranded_weight() < 0.2 * tw);  // rattlers and dead ends: a few percent at most (measured: 0 on this pile)
  MESSAGE("stranded weight fraction (exact RW): ", rw.stranded_weight() / tw);

  // Monte Carlo (RW^i = 25): conserves weight too (fixed-point tallies, exact sums), and
  // its base loads scatter about the exact ones.
  analysis::MonteCarloOptions mo;
  mo.walks_per_source = 25;
  mo.seed = 11;
  const auto mc = analysis::random_walk_monte_carlo(net, mo);
  CHECK(std::abs(mc.balance()) < 1e-9 * tw);
  CHECK(mc.stranded_own == doctest::Approx(rw.stranded_own).epsilon(1e-12));
  // The total reaching the base differs from the exact one only through the walkers that
  // end on dead ends (random): within 5 % of T_W (measured: 0 here, no dead ends).
  CHECK(std::abs(mc.absorbed_by_particles() - rw.absorbed_by_particles()) < 0.05 * tw);

  // DEM: at rest the base carries the weight. The settled criterion (KE/particle < 1e-12 J)
  // leaves residual accelerations of ~1e-6 g; 1 % is a generous margin that still catches a
  // sign or a factor error.
  const auto dem = analysis::dem_boundary_load(net);
  CHECK(sum(dem) == doctest::Approx(tw).epsilon(0.01));

  // Base-stress profiles over T_W: integrate to the fraction of T_W each method puts on the
  // base. The ±3 d_p running average preserves the integral wherever the load is zero near
  // the ends of the base (the pile is far narrower than the base); tolerance 2 % of T_W
  // (the average over windows of 7 discs of unequal spacing near the foot).
  const auto coords = analysis::base_profile_coords(net);
  const auto pd = analysis::base_stress_profile(net, std::span<const double>(dem), coords);
  const auto pr = analysis::base_stress_profile(net, std::span<const double>(rw.boundary_load), coords);
  const auto pm = analysis::base_stress_profile(net, std::span<const double>(mc.boundary_load), coords);
  const double id = integral(pd.coord, pd.value), ir = integral(pr.coord, pr.value), im = integral(pm.coord, pm.value);
  MESSAGE("integral of the base stress over T_W: DEM ", id, ", RW exact ", ir, " (absorbed ",
          rw.absorbed_by_particles() / tw, "), RW MC ", im);
  CHECK(id == doctest::Approx(1.0).epsilon(0.02));
  CHECK(ir == doctest::Approx(rw.absorbed_by_particles() / tw).epsilon(0.02));
  CHECK(im == doctest::Approx(mc.absorbed_by_particles() / tw).epsilon(0.02));
}

TEST_CASE("pipeline: the ensemble accumulators give the single-pile numbers, and merge like one ensemble") {
  const Poured a = pour_small_pile(21), b = pour_small_pile(22);
  const double d = k_paper_diameter;
  analysis::PileEnsembleConfig<2> ec;
  ec.half_width = 0.5;
  ec.height = 0.15;
  analysis::PileEnsemble<2> both(ec), one(ec), two(ec);
  both.add(a.net);
  both.add(b.net);
  one.add(a.net);
  two.add(b.net);
  // Base profiles sampled at the first pile's base particles; the piles share the base.
  one.merge(two);
  CHECK(one.realizations() == 2);
  // Each field counts one realization per pile (it once counted two: closed twice).
  for (const auto* e : {&both, &one}) {
    CHECK(e->contact_field().realizations() == 2);
    CHECK(e->force_field().realizations() == 2);
    CHECK(e->rw_field().realizations() == 2);
    CHECK(e->layering_field().realizations() == 2);
  }
  const auto m1 = both.base_stress_dem().mean(), m2 = one.base_stress_dem().mean();
  REQUIRE(m1.size() == m2.size());
  for (std::size_t k = 0; k < m1.size(); ++k)
    if (std::isfinite(m1[k])) CHECK(m2[k] == doctest::Approx(m1[k]).epsilon(1e-12));
  // The mean profile integrates to ~1 (DEM) as each realization does (2 %, as above).
  CHECK(integral(both.base_stress_dem().coord(), m1) == doctest::Approx(1.0).epsilon(0.02));
  const auto lines = analysis::trace_streamlines<2>(analysis::GridSampler<2>(both.contact_field(), 1),
                                                    std::span<const Vec2>(analysis::seeds_along_top(
                                                        analysis::GridSampler<2>(both.contact_field(), 1), 1)));
  CHECK(!lines.lines.empty());
  for (const auto& l : lines.lines)
    for (const auto& x : l.points) {
      CHECK(std::abs(x.x()) <= ec.half_width + d);
      CHECK(x.y() >= ec.base_top - d);
    }
}

TEST_CASE("pipeline: silo ensemble (tiny 2D silos): wall loads by wall kind, profiles, merge, Janssen summary") {
  // 120 grains in a 6 d_p wide silo (fill ~20 d_p): enough to have contacts in 4 depth bins.
  auto pour = [](deposition::SiloWalls w, std::uint64_t seed) {
    deposition::SiloConfig c;
    c.width = 6;
    c.particles = 120;
    c.walls = w;
    c.seed = seed;
    auto dep = deposition::make_silo_2d(c);
    const auto r = deposition::pour_and_settle(dep.sim, dep.inserter);
    REQUIRE(r.reason == deposition::StopReason::settled);
    return dep.sim.network();
  };
  analysis::SiloEnsembleConfig ec;
  ec.half_width = 0.05;
  ec.height = 0.4;
  const double d = ec.d_p;
  {
    // Frictionless walls take no vertical load: DEM exactly 0 (no tangential force), RW 0
    // (a frictionless wall is outside every friction cone).
    analysis::SiloEnsemble<2> e(ec);
    e.add(pour(deposition::SiloWalls::smooth_frictionless, 3));
    const auto wd = e.wall_load_dem().mean(), wr = e.wall_load_rw().mean();
    for (std::size_t k = 0; k < wd.size(); ++k) {
      if (std::isfinite(wd[k])) CHECK(std::abs(wd[k]) < 1e-12);
      if (std::isfinite(wr[k])) CHECK(std::abs(wr[k]) < 1e-12);
    }
  }
  const auto n1 = pour(deposition::SiloWalls::rough, 4), n2 = pour(deposition::SiloWalls::rough, 5);
  analysis::SiloEnsemble<2> both(ec), one(ec), two(ec);
  both.add(n1);
  both.add(n2);
  one.add(n1);
  two.add(n2);
  one.merge(two);
  CHECK(one.realizations() == 2);
  CHECK(one.contact_field().realizations() == 2);
  CHECK(both.layering_field().realizations() == 2);
  CHECK(one.mean_fill_height() == doctest::Approx(both.mean_fill_height()).epsilon(1e-12));
  // Fill height of 120 grains in W_s = 6 at packing 0.82: ~20 d_p (scenes test: +-10 %; here 25 %).
  const double expect = deposition::silo_height_for_particles(2, 6, 0, 120, SizeDistribution::paper(), d);
  CHECK(both.mean_fill_height() / d == doctest::Approx(expect).epsilon(0.25));
  const auto fa = both.mean_force_dem().mean(), fb = one.mean_force_dem().mean();
  std::size_t finite = 0;
  for (std::size_t k = 0; k < fa.size(); ++k)
    if (std::isfinite(fa[k])) {
      ++finite;
      CHECK(fb[k] == doctest::Approx(fa[k]).epsilon(1e-12));
      CHECK(fa[k] > 0);
    }
  CHECK(finite >= 4);
  // Rough walls carry load in the RW: the absorbed wall loads are positive and, with the
  // base, account for the weight (what is not on walls or stranded is on the base).
  CHECK(sum(both.wall_load_rw().mean()) > 0);
  CHECK(sum(both.wall_load_rw().mean()) < 1.0);
  const auto s = both.summary(both.mean_force_dem());
  CHECK(s.depth.size() >= 3);
  CHECK(std::isfinite(s.janssen.lambda));
}
