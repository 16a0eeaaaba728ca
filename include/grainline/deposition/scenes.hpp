#pragma once
// The paper's scenes (SPEC §5), ready-made with a size knob: 2D piles poured from a narrow
// source (a), (b) or rained, 2D hopper piles, 3D piles (narrow source, rained), 2D and 3D
// silos with rough, smooth frictional or smooth frictionless walls. Each builder returns a
// Deposit: the configured simulation and its inserter, ready for pour_and_settle().
//
// Lengths are in units of d_p (the mean diameter, 1 cm by default) in the configs; all
// geometry follows Supp. Note 2 with the readings of SPEC §5.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "grainline/boundary/particle_wall.hpp"
#include "grainline/boundary/plane_wall.hpp"
#include "grainline/contact/spring_dashpot.hpp"
#include "grainline/deposition/inserter.hpp"
#include "grainline/deposition/pour.hpp"
#include "grainline/deposition/region.hpp"
#include "grainline/deposition/scene_inserter.hpp"
#include "grainline/particles/size_distribution.hpp"
#include "grainline/simulation.hpp"

namespace grainline::deposition {

/// Settings common to every scene.
struct SceneCommon {
  std::uint64_t particles = 6000;                       // N poured
  SizeDistribution sizes = SizeDistribution::paper();   // diameters
  contact::ContactParams contact = contact::ContactParams::paper_default();
  double d = k_paper_diameter;                          // d_p, m: unit of the geometry
  /// dt = t_coll / steps_per_collision, t_coll of two d_p particles (paper: 50).
  double steps_per_collision = 50;
  std::uint64_t seed = 1;
  NeighborMethod neighbor = NeighborMethod::cell_list;
  double skin = 0.1;                                     // in d_p
  SleepOptions sleep{};  // skipping settled work: off unless asked (it moves results a little)
  bool free_flight = true;                               // SimulationOptions::free_flight
  std::uint32_t sort_every_rebuilds = 50;                // SimulationOptions::sort_every_rebuilds
  /// How grains enter: LAMMPS fix pour's protocol (default; the paper poured with LAMMPS)
  /// or the batch protocol (fill to the fraction once the region is clear).
  InserterKind inserter = InserterKind::pour;
};

/// dt of the paper: t_coll of two d_p particles / 50, paper eq. (8).
inline double paper_dt(const contact::ContactParams& p, double d, double density, double steps_per_collision) {
  const double m = sphere_mass(0.5 * d, density);
  return contact::hooke_collision_time(p.kn, p.gamma_n, 0.5 * m) / steps_per_collision;
}

template <int D, class Region, class Law, class Stepper = integrate::VelocityVerlet>
struct Deposit {
  Simulation<D, Law, Stepper> sim;
  SceneInserter<D, Region> inserter;
  double base_top = 0;  // height of the base surface (top of the base particles), m
  double d = k_paper_diameter;
  std::string description;
};

namespace detail {
template <int D, class Law, class Stepper = integrate::VelocityVerlet>
Simulation<D, Law, Stepper> make_sim(const SceneCommon& c, const Domain<D>& dom) {
  SimulationOptions<D> o;
  o.skin = c.skin * c.d;
  o.neighbor = c.neighbor;
  o.domain = dom;
  o.sleep = c.sleep;
  o.free_flight = c.free_flight;
  o.sort_every_rebuilds = c.sort_every_rebuilds;
  Simulation<D, Law, Stepper> sim(Law(c.contact), paper_dt(c.contact, c.d, o.density, c.steps_per_collision), o);
  sim.rng().reseed(c.seed);
  return sim;
}
/// The scene's inserter: fix pour (grains at rest at the top of the region, nper from the
/// largest grain, every nfreq steps) or the batch protocol, on the same region, sizes,
/// fraction and total. accept_short_batch is the batch protocol's (fix pour always
/// accepts a short batch and warns).
template <int D, class Region>
SceneInserter<D, Region> make_inserter(const SceneCommon& c, const Region& region, double fraction,
                                       double accept_short_batch = 0.9) {
  if (c.inserter == InserterKind::pour) {
    typename FixPourInserter<D, Region>::Config pc;
    pc.region = region;
    pc.sizes = c.sizes;
    pc.fraction = fraction;
    pc.total = c.particles;
    return SceneInserter<D, Region>(FixPourInserter<D, Region>(pc));
  }
  typename BatchInserter<D, Region>::Config bc;
  bc.region = region;
  bc.sizes = c.sizes;
  bc.fraction = fraction;
  bc.total = c.particles;
  bc.accept_short_batch = accept_short_batch;
  return SceneInserter<D, Region>(BatchInserter<D, Region>(bc));
}
/// Sizes a scene builder accepts, checked before any cast or allocation (a base of
/// 1e10 d_p used to be an out-of-range double-to-int cast and a base of one particle; a
/// silo 1e9 d_p wide a std::bad_alloc): at most k_max_poured grains poured and at most
/// k_max_fixed fixed grains (base and rough walls). The paper's largest scene (the 3D
/// pile: ~350 000 grains on a base of ~60 000) is far inside both; 2e7 fixed grains take a
/// few GB before a single grain is poured.
inline constexpr double k_max_poured = 1e8;
inline constexpr double k_max_fixed = 2e7;

/// A length of the geometry, d_p: finite and > 0 (or >= 0 where 0 means "the default").
inline void check_length(const char* scene, const char* what, double v, bool zero_ok = false) {
  require(std::isfinite(v) && (v > 0 || (zero_ok && v == 0)), scene, ": ", what, " must be a finite number ",
          zero_ok ? ">= 0" : "> 0", " (d_p), got ", v);
}
/// The fixed grains a geometry needs (a double, computed before any cast), within k_max_fixed.
inline void check_fixed(const char* scene, const char* what, double extent, double count) {
  require(std::isfinite(count) && count <= k_max_fixed, scene, ": ", what, " of ", extent,
          " d_p needs ~", count, " fixed grains of d_p; at most ", k_max_fixed,
          " are built (deposition::detail::k_max_fixed)");
}
inline void check_common(const SceneCommon& c) {
  require(c.particles > 0, "scene: number of particles must be > 0");
  require(static_cast<double>(c.particles) <= k_max_poured, "scene: ", c.particles,
          " grains to pour; at most ", k_max_poured, " (deposition::detail::k_max_poured)");
  require(c.d > 0 && std::isfinite(c.d), "scene: d_p must be > 0");
  require(c.steps_per_collision >= 1, "scene: steps_per_collision must be >= 1 (the paper uses 50)");
}
}  // namespace detail

// ------------------------------------------------------------------------------ piles

enum class PileSource {
  narrow_a,  // 10 x 50 d_p region, lower edge 60 d_p above the base, fraction 0.2 (3D: cylinder R 7, L 60 at 50)
  narrow_b,  // 10 x 10 d_p region at 45 d_p, fraction 0.4 (2D only)
  rained,    // region as wide as the heap radius (2D), cylinder R 90 d_p, L 10 d_p (3D)
};

inline const char* to_string(PileSource s) {
  switch (s) {
    case PileSource::narrow_a: return "narrow source (a)";
    case PileSource::narrow_b: return "narrow source (b)";
    case PileSource::rained: return "rained";
  }
  return "?";
}

struct PileConfig : SceneCommon {
  PileSource source = PileSource::narrow_a;
  /// Half width of the rough base, d_p; 0 = 1.25 x the expected heap radius + 10.
  double base_half_width = 0;
  /// Width (2D) or radius (3D) of the raining region, d_p; 0 = from the expected heap
  /// radius (2D: its radius, as in the paper; 3D: 0.96 of it, 90 d_p at the paper's size).
  double rain_size = 0;
  /// Height of the pouring region's lower edge above the base, d_p (2D); 0 = the
  /// protocol's (60 for narrow source (a) and rained, 45 for (b)). The region keeps its
  /// size and moves: a knob for the drop height, which sets how hard the grains land.
  double source_bottom = 0;
};

/// Heap radius (d_p) expected for N particles, scaled from the paper's piles (Supp. Table
/// 1: 2D narrow source 144.5 d_p at ~6000 particles, rained 125; 3D 94 at ~350 000): area
/// (2D) or volume (3D) grows like N at a fixed slope.
inline double expected_heap_radius(int dim, PileSource s, std::uint64_t n) {
  if (dim == 2) return (s == PileSource::rained ? 125.0 : 144.5) * std::sqrt(n / 6000.0);
  return (s == PileSource::rained ? 90.0 : 94.0) * std::cbrt(n / 350000.0);
}

/// A 2D pile on a rough base (a close-packed line of fixed d_p spheres at y = 0). The
/// integrator is a template argument so studies can compare steppers on the same scene.
template <class Law = contact::HookeHistory, class Stepper = integrate::VelocityVerlet>
Deposit<2, BoxRegion<2>, Law, Stepper> make_pile_2d(const PileConfig& c) {
  detail::check_common(c);
  const double d = c.d;
  const double R = expected_heap_radius(2, c.source, c.particles);
  detail::check_length("2D pile", "base half width", c.base_half_width, true);
  const double hw = c.base_half_width > 0 ? c.base_half_width : 1.25 * R + 10;
  detail::check_fixed("2D pile", "a base half width", hw, 2 * std::ceil(hw) + 1);
  BoxRegion<2> region{Vec2::Zero(), Vec2::Zero()};
  double fraction = 0.2;
  switch (c.source) {
    case PileSource::narrow_a: region = {Vec2(-5 * d, 60 * d), Vec2(5 * d, 110 * d)}; break;
    case PileSource::narrow_b:
      region = {Vec2(-5 * d, 45 * d), Vec2(5 * d, 55 * d)};
      fraction = 0.4;
      break;
    case PileSource::rained: {
      const double w = c.rain_size > 0 ? c.rain_size : R;
      region = {Vec2(-0.5 * w * d, 60 * d), Vec2(0.5 * w * d, 70 * d)};
      break;
    }
  }
  require(std::isfinite(c.source_bottom) && (c.source_bottom == 0 || c.source_bottom >= 2),
          "2D pile: source_bottom (the pouring region's lower edge, d_p above the base) must be 0 (the "
          "protocol's) or at least 2, got ", c.source_bottom);
  if (c.source_bottom > 0) {
    const double shift = c.source_bottom * d - region.lo.y();
    region.lo.y() += shift;
    region.hi.y() += shift;
  }
  const Domain<2> dom = Domain<2>::box(Vec2(-(hw + 5) * d, -5 * d), Vec2((hw + 5) * d, region.hi.y() + 5 * d));
  // Batch protocol, (b): 0.4 in a 10 x 10 d_p box is close to what random insertion can
  // reach there (the jamming limit of random disks is ~0.55 in the plane, and the box's
  // edges keep the centres out of ~19 % of it): batches jam at 0.87-1 of the target (one
  // in ~500 below 0.9 in 3000-grain piles), and are poured short. Fix pour asks for 0.4
  // counted with the largest grain, 0.28 in fact, which fits.
  const double accept_short = c.source == PileSource::narrow_b ? 0.8 : 0.9;
  Deposit<2, BoxRegion<2>, Law, Stepper> dep{detail::make_sim<2, Law, Stepper>(c, dom),
                                            detail::make_inserter<2>(c, region, fraction, accept_short), 0.5 * d, d,
                                            std::string("2D pile, ") + to_string(c.source)};
  const int nbase = 2 * static_cast<int>(std::ceil(hw)) + 1;
  for (const auto& x : base_line_2d(nbase, d, 0.0)) dep.sim.add_particle(x, 0.5 * d, Role::base);
  return dep;
}

/// A 3D pile on a rough base (a triangular lattice of fixed d_p spheres at z = 0).
template <class Law = contact::HookeHistory>
Deposit<3, CylinderRegion, Law> make_pile_3d(const PileConfig& c) {
  detail::check_common(c);
  require(c.source != PileSource::narrow_b, "narrow source (b) is a 2D protocol");
  require(c.source_bottom == 0, "3D pile: source_bottom is a 2D knob (the 3D regions keep the protocol's heights)");
  const double d = c.d;
  const double R = expected_heap_radius(3, c.source, c.particles);
  detail::check_length("3D pile", "base radius", c.base_half_width, true);
  const double hw = c.base_half_width > 0 ? c.base_half_width : 1.25 * R + 10;
  // A disc of radius hw on a triangular lattice of spacing 1: pi hw^2 / (sqrt(3) / 2) sites.
  detail::check_fixed("3D pile", "a base radius", hw, k_pi * (hw + 1) * (hw + 1) / (std::sqrt(3.0) / 2));
  CylinderRegion region;
  if (c.source == PileSource::narrow_a) {
    region = {0, 0, 7 * d, 50 * d, 110 * d};
  } else {
    const double rr = c.rain_size > 0 ? c.rain_size : 0.96 * R;
    region = {0, 0, rr * d, 50 * d, 60 * d};
  }
  Domain<3> dom = Domain<3>::box(Vec3(-(hw + 5) * d, -(hw + 5) * d, -5 * d),
                                 Vec3((hw + 5) * d, (hw + 5) * d, region.z1 + 5 * d));
  Deposit<3, CylinderRegion, Law> dep{detail::make_sim<3, Law>(c, dom), detail::make_inserter<3>(c, region, 0.1),
                                      0.5 * d, d, std::string("3D pile, ") + to_string(c.source)};
  for (const auto& x : triangular_base_disc(hw * d, d, 0.0)) dep.sim.add_particle(x, 0.5 * d, Role::base);
  return dep;
}

// ------------------------------------------------------------------------------ silos

enum class SiloWalls { rough, smooth_frictional, smooth_frictionless };

inline const char* to_string(SiloWalls w) {
  switch (w) {
    case SiloWalls::rough: return "rough frictional walls";
    case SiloWalls::smooth_frictional: return "smooth frictional walls";
    case SiloWalls::smooth_frictionless: return "smooth frictionless walls";
  }
  return "?";
}

struct SiloConfig : SceneCommon {
  SiloConfig() { particles = 0; }  // by default the count follows from the fill height
  SiloWalls walls = SiloWalls::rough;
  double width = 20;        // W_s, inner width, d_p (x)
  double depth = 25;        // 3D only: inner size along y, d_p (SPEC §5 reading)
  /// Target fill height, d_p (paper: ~12 W_s). With particles = 0 the particle count is
  /// estimated from it (packing fraction 0.82 in 2D, 0.60 in 3D); otherwise it only sets
  /// the height of the region above the fill.
  double fill_height = 0;
};

/// Particles needed to fill a silo to height h (d_p units).
inline std::uint64_t silo_particles_for_height(int dim, double width, double depth, double h,
                                               const SizeDistribution& s, double d) {
  const double d2 = s.mean_power(2) / (d * d), d3 = s.mean_power(3) / (d * d * d);
  if (dim == 2) return static_cast<std::uint64_t>(std::llround(0.82 * width * h / (k_pi / 4 * d2)));
  return static_cast<std::uint64_t>(std::llround(0.60 * width * depth * h / (k_pi / 6 * d3)));
}

/// Fill height (d_p) that N particles reach (inverse of the above).
inline double silo_height_for_particles(int dim, double width, double depth, std::uint64_t n,
                                        const SizeDistribution& s, double d) {
  const double d2 = s.mean_power(2) / (d * d), d3 = s.mean_power(3) / (d * d * d);
  if (dim == 2) return static_cast<double>(n) * (k_pi / 4 * d2) / (0.82 * width);
  return static_cast<double>(n) * (k_pi / 6 * d3) / (0.60 * width * depth);
}

namespace detail {
inline SiloConfig resolve_silo(SiloConfig c, int dim) {
  const char* scene = dim == 2 ? "2D silo" : "3D silo";
  check_length(scene, "width", c.width);
  if (dim == 3) check_length(scene, "depth", c.depth);
  check_length(scene, "fill height", c.fill_height, true);
  if (c.fill_height <= 0) c.fill_height = 12 * c.width;
  if (c.particles == 0) {
    // The count, in double before the cast to an integer.
    const double d2 = c.sizes.mean_power(2) / (c.d * c.d), d3 = c.sizes.mean_power(3) / (c.d * c.d * c.d);
    const double n = dim == 2 ? 0.82 * c.width * c.fill_height / (k_pi / 4 * d2)
                              : 0.60 * c.width * c.depth * c.fill_height / (k_pi / 6 * d3);
    require(std::isfinite(n) && n <= k_max_poured, scene, ": width ", c.width, dim == 3 ? " x depth " : "",
            dim == 3 ? grainline::detail::concat(c.depth) : "", " d_p filled to ", c.fill_height, " d_p takes ~", n,
            " grains; at most ", k_max_poured, " are poured (deposition::detail::k_max_poured)");
  }
  if (c.particles == 0) c.particles = silo_particles_for_height(dim, c.width, c.depth, c.fill_height, c.sizes, c.d);
  else c.fill_height = silo_height_for_particles(dim, c.width, c.depth, c.particles, c.sizes, c.d);
  require(c.width > 2, "silo width must be more than 2 d_p");
  // Fixed grains: the base (a line of W, or a lattice of ~1.15 W L) and, for rough walls,
  // columns (2D) or faces (3D) as high as the region's top (fill height + 110 d_p).
  const double top = c.fill_height + 111;
  const double fixed = dim == 2 ? c.width + 1 + (c.walls == SiloWalls::rough ? 2 * (top + 1) : 0)
                                : 1.16 * (c.width + 1) * (c.depth + 1) +
                                      (c.walls == SiloWalls::rough ? 2.32 * (c.width + c.depth + 4) * top : 0);
  check_fixed(scene, "a width", c.width, fixed);
  return c;
}
}  // namespace detail

namespace detail {
/// What 2D and 3D silos share: the inner half extents (W_s/2, and L/2 in 3D), a rain
/// region 100 d_p tall 10 d_p above the fill height and 1 d_p inside each wall, a domain
/// 5 d_p beyond walls, base and region, and the smooth walls (two planes per lateral axis).
template <int D>
struct SiloFrame {
  std::array<double, D - 1> half;  // inner half extents, d_p
  double top;                      // top of the rain region, d_p
  BoxRegion<D> region;
  Domain<D> domain;

  explicit SiloFrame(const SiloConfig& c) {
    const double d = c.d;
    half[0] = 0.5 * c.width;
    if constexpr (D == 3) half[1] = 0.5 * c.depth;
    const double bottom = c.fill_height + 10;
    top = bottom + 100;
    Vec<D> rlo, rhi, dlo, dhi;
    for (int k = 0; k < D - 1; ++k) {
      rlo[k] = -(half[k] - 1) * d;
      rhi[k] = (half[k] - 1) * d;
      dlo[k] = -(half[k] + 5) * d;
      dhi[k] = (half[k] + 5) * d;
    }
    rlo[D - 1] = bottom * d;
    rhi[D - 1] = top * d;
    dlo[D - 1] = -5 * d;
    dhi[D - 1] = (top + 5) * d;
    region = BoxRegion<D>{rlo, rhi};
    domain = Domain<D>::box(dlo, dhi);
  }

  template <class Sim>
  void add_smooth_walls(Sim& sim, const SiloConfig& c) const {
    const auto p = c.walls == SiloWalls::smooth_frictional ? c.contact : c.contact.frictionless();
    for (int k = 0; k < D - 1; ++k) {
      sim.add_wall(PlaneWall<D>::side(k, -half[k] * c.d, +1, p));
      sim.add_wall(PlaneWall<D>::side(k, half[k] * c.d, -1, p));
    }
  }
};

template <int D, class Law>
Deposit<D, BoxRegion<D>, Law> silo_deposit(const SiloConfig& c, const SiloFrame<D>& f) {
  // Rained at 0.2 of the region's area in 2D, 0.1 of its volume in 3D.
  return {make_sim<D, Law>(c, f.domain), make_inserter<D>(c, f.region, D == 2 ? 0.2 : 0.1), 0.5 * c.d, c.d,
          std::string(D == 2 ? "2D" : "3D") + " silo, " + to_string(c.walls)};
}
}  // namespace detail

/// A 2D silo: inner width W_s, rough base line, walls as configured; particles rained from
/// an 18 x 100 d_p region (for W_s = 20; W_s - 2 wide in general) above the fill height.
template <class Law = contact::HookeHistory>
Deposit<2, BoxRegion<2>, Law> make_silo_2d(SiloConfig c) {
  const double d = c.d;
  c = detail::resolve_silo(c, 2);
  detail::check_common(c);
  const detail::SiloFrame<2> f(c);
  auto dep = detail::silo_deposit<2, Law>(c, f);
  auto& sim = dep.sim;
  const double W = c.width;
  const int nb = static_cast<int>(std::lround(W));
  for (const auto& x : base_line_2d(nb, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
  if (c.walls == SiloWalls::rough) {
    const int nh = static_cast<int>(std::ceil(f.top)) + 1;
    for (int k = 0; k < nh; ++k)
      for (double s : {-1.0, 1.0}) sim.add_particle(Vec2(s * 0.5 * (W + 1) * d, k * d), 0.5 * d, Role::wall);
  } else {
    f.add_smooth_walls(sim, c);
  }
  return dep;
}

/// A 3D silo of inner cross-section W_s x depth (d_p), rough triangular-lattice base.
template <class Law = contact::HookeHistory>
Deposit<3, BoxRegion<3>, Law> make_silo_3d(SiloConfig c) {
  const double d = c.d;
  c = detail::resolve_silo(c, 3);
  detail::check_common(c);
  const detail::SiloFrame<3> f(c);
  auto dep = detail::silo_deposit<3, Law>(c, f);
  auto& sim = dep.sim;
  const double W = c.width, L = c.depth;
  for (const auto& x : triangular_lattice(Vec3(-0.5 * W * d + 0.5 * d, -0.5 * L * d + 0.5 * d, 0), Vec3::UnitX(),
                                          Vec3::UnitY(), (W - 1) * d, (L - 1) * d, d))
    sim.add_particle(x, 0.5 * d, Role::base);
  if (c.walls == SiloWalls::rough) {
    // Four faces of fixed d_p spheres on triangular lattices, centres half a diameter
    // outside the inner faces.
    const double xw = 0.5 * (W + 1) * d, yw = 0.5 * (L + 1) * d;
    for (double s : {-1.0, 1.0}) {
      for (const auto& x :
           triangular_lattice(Vec3(s * xw, -yw, 0), Vec3::UnitY(), Vec3::UnitZ(), 2 * yw, f.top * d, d))
        sim.add_particle(x, 0.5 * d, Role::wall);
      for (const auto& x : triangular_lattice(Vec3(-xw + d, s * yw, 0), Vec3::UnitX(), Vec3::UnitZ(), 2 * xw - 2 * d,
                                              f.top * d, d))
        sim.add_particle(x, 0.5 * d, Role::wall);
    }
  } else {
    f.add_smooth_walls(sim, c);
  }
  return dep;
}

// ------------------------------------------------------- dimension-generic builders

/// The pile of `c` in D dimensions (make_pile_2d, make_pile_3d), for code written once
/// for both.
template <int D, class Law = contact::HookeHistory>
auto make_pile(const PileConfig& c) {
  static_assert(D == 2 || D == 3, "make_pile: D must be 2 or 3");
  if constexpr (D == 2) return make_pile_2d<Law>(c);
  else return make_pile_3d<Law>(c);
}

/// The silo of `c` in D dimensions (make_silo_2d, make_silo_3d).
template <int D, class Law = contact::HookeHistory>
auto make_silo(const SiloConfig& c) {
  static_assert(D == 2 || D == 3, "make_silo: D must be 2 or 3");
  if constexpr (D == 2) return make_silo_2d<Law>(c);
  else return make_silo_3d<Law>(c);
}

// ------------------------------------------------------------------------------ hopper

/// Hopper of Supp. Note 2 (c), 2D, our reading of Supp. Fig. 4c: an outlet R_o = 10 d_p
/// wide at H_d = 50 d_p above the base; funnel walls rising from its edges over L2 = 145
/// d_p horizontally and L1 = 80 d_p vertically to the full width W = 300 d_p
/// (10/2 + 145 = 150 = W/2); vertical walls L3 = 50 d_p above. Walls and the gate that
/// closes the outlet are rough (fixed d_p spheres). The hopper is filled by raining,
/// drained to rest, then the gate is removed and the grains form a pile on the base.
struct HopperConfig : SceneCommon {
  double outlet = 10, outlet_height = 50, l1 = 80, l2 = 145, l3 = 50;
  double base_half_width = 0;  // 0 = 1.25 x the expected heap radius + 10
};

template <class Law = contact::HookeHistory>
struct HopperDeposit {
  Deposit<2, BoxRegion<2>, Law> dep;
  double outlet_height = 0;       // m
  std::uint64_t first_gate_id = 0, end_gate_id = 0;  // ids of the gate particles
  std::uint64_t first_hopper_id = 0, end_hopper_id = 0;  // hopper wall particles
};

template <class Law = contact::HookeHistory>
HopperDeposit<Law> make_hopper_2d(const HopperConfig& c) {
  detail::check_common(c);
  const double d = c.d;
  const double half = 0.5 * c.outlet + c.l2;  // W/2
  const double y_o = c.outlet_height, y_f = y_o + c.l1, y_top = y_f + c.l3;
  for (const auto& [what, v] : {std::pair{"outlet", c.outlet}, std::pair{"outlet height", c.outlet_height},
                                std::pair{"l1", c.l1}, std::pair{"l2", c.l2}, std::pair{"l3", c.l3}})
    detail::check_length("2D hopper", what, v);
  detail::check_length("2D hopper", "base half width", c.base_half_width, true);
  const double R = 148.0 * std::sqrt(c.particles / 6000.0);
  const double hw = c.base_half_width > 0 ? c.base_half_width : std::max(1.25 * R + 10, half + 5);
  // Base line, two funnel walls and two vertical walls, and the gate.
  detail::check_fixed("2D hopper", "a base half width", hw,
                      2 * std::ceil(hw) + 1 + 2 * (c.l1 + c.l2 + c.l3 + 2) + c.outlet + 2);
  const BoxRegion<2> region{Vec2(-(half - 2) * d, (y_top + 2) * d), Vec2((half - 2) * d, (y_top + 12) * d)};
  const Domain<2> dom = Domain<2>::box(Vec2(-(hw + 5) * d, -5 * d), Vec2((hw + 5) * d, (y_top + 17) * d));
  HopperDeposit<Law> h{{detail::make_sim<2, Law>(c, dom), detail::make_inserter<2>(c, region, 0.2), 0.5 * d, d,
                        "2D pile, hopper discharge"},
                       y_o * d};
  auto& sim = h.dep.sim;
  const int nbase = 2 * static_cast<int>(std::ceil(hw)) + 1;
  for (const auto& x : base_line_2d(nbase, d, 0.0)) sim.add_particle(x, 0.5 * d, Role::base);
  h.first_hopper_id = sim.next_id();
  for (double s : {-1.0, 1.0}) {
    // Wall centres half a diameter outside the inner surface (approximately, on the slope).
    const Vec2 a(s * (0.5 * c.outlet + 0.5) * d, (y_o - 0.5) * d), b(s * (half + 0.5) * d, y_f * d);
    for (const auto& x : particle_line<2>(a, b, d)) sim.add_particle(x, 0.5 * d, Role::wall);
    for (const auto& x : particle_line<2>(Vec2(s * (half + 0.5) * d, (y_f + 1) * d), Vec2(s * (half + 0.5) * d, y_top * d), d))
      sim.add_particle(x, 0.5 * d, Role::wall);
  }
  h.end_hopper_id = sim.next_id();
  h.first_gate_id = sim.next_id();
  for (const auto& x : particle_line<2>(Vec2(-(0.5 * c.outlet - 0.5) * d, (y_o - 1) * d),
                                        Vec2((0.5 * c.outlet - 0.5) * d, (y_o - 1) * d), d))
    sim.add_particle(x, 0.5 * d, Role::wall);
  h.end_gate_id = sim.next_id();
  return h;
}

struct HopperResult {
  PourResult fill;       // raining into the closed hopper until at rest
  PourResult discharge;  // after the gate opened, until the pile is at rest
  std::uint64_t left_in_hopper = 0;  // grains still above the outlet at the end (removed)
};

/// Fill, drain to rest, open the gate, settle; then remove the hopper walls and the grains
/// left in it (above the outlet), so the packing is the pile alone.
template <class Law>
HopperResult run_hopper(HopperDeposit<Law>& h, const PourOptions& opt = {}) {
  HopperResult r;
  r.fill = pour_and_settle(h.dep.sim, h.dep.inserter, opt);
  const auto g0 = h.first_gate_id, g1 = h.end_gate_id;
  h.dep.sim.remove_particles_if([&](const auto& p, std::size_t i) { return p.id[i] >= g0 && p.id[i] < g1; });
  r.discharge = pour_and_settle(h.dep.sim, h.dep.inserter, opt);
  const auto w0 = h.first_hopper_id, w1 = h.end_hopper_id;
  const double yo = h.outlet_height;
  std::uint64_t left = 0;
  h.dep.sim.remove_particles_if([&](const auto& p, std::size_t i) {
    if (p.id[i] >= w0 && p.id[i] < w1) return true;
    const bool in_hopper = !p.is_fixed(i) && p.x[i].y() > yo - p.radius[i];
    left += in_hopper;
    return in_hopper;
  });
  r.left_in_hopper = left;
  return r;
}

}  // namespace grainline::deposition
