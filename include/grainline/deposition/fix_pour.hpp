#pragma once
// Insertion as LAMMPS `fix pour` does it (GRANULAR package, 2020-2021 versions; issue 16):
//   * nper = floor(fraction * region measure / measure of the LARGEST grain): the fraction
//     is nominal, the grains actually placed fill less of the region (0.14 of it for the
//     paper's 0.2 with diameters uniform in [0.8, 1.2] d_p);
//   * one batch every nfreq steps, nfreq = round(t / dt), t the time a grain released at
//     the top of the region with vertical speed v0 takes to fall through its height;
//   * per grain: height h = hi - u^2 (hi - lo) (biased up, so the stream of grains is
//     uniform in time), diameter drawn once, then up to max_attempts random lateral
//     positions at that height (the whole batch shares a budget of nper * max_attempts);
//     overlap (touching counts) is tested against the grains already near the region and
//     the ones placed in this batch; the first grain that finds no place ends the batch,
//     which is then short: what fits is inserted, a warning is issued, and the missing
//     grains are not added to the next batch (pouring continues, nper a batch, until the
//     total is reached);
//   * velocity: lateral components uniform in the given ranges, vertical as if fallen
//     from the top of the region, v = -sqrt(v0^2 + 2 g (hi - h)).
// The random stream is the simulation's rng(), so checkpoints resume bit for bit; what
// differs from LAMMPS is listed in docs/deposition.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"
#include "grainline/deposition/inserter.hpp"
#include "grainline/deposition/region.hpp"
#include "grainline/io/binary.hpp"
#include "grainline/particles/size_distribution.hpp"

namespace grainline::deposition {

/// Time for a grain released at the top of a region of height `height` with vertical
/// velocity v0 (< 0: downwards) to reach its bottom under gravity g (> 0): the smallest
/// positive root of height + v0 t - g t^2 / 2 = 0 (LAMMPS fix pour with rate = 0).
inline double fall_time(double height, double v0, double g) {
  require(height > 0 && g > 0, "fall_time: height ", height, " and gravity ", g, " must be > 0");
  return (v0 + std::sqrt(v0 * v0 + 2 * g * height)) / g;
}

/// Steps between two batches: round(fall_time / dt), as fix pour computes nfreq.
inline std::uint64_t fix_pour_period(double height, double v0, double g, double dt) {
  require(dt > 0, "fix_pour_period: dt must be > 0");
  const auto n = static_cast<std::uint64_t>(fall_time(height, v0, g) / dt + 0.5);
  require(n >= 1, "fix pour: the fall through the region (", fall_time(height, v0, g),
          " s) is shorter than half a step (dt = ", dt, " s): no period");
  return n;
}

/// Grains per batch: floor(fraction * measure / measure of a grain of the largest radius).
template <int D>
std::uint64_t fix_pour_batch_size(double fraction, double region_measure, double r_max) {
  const double n = std::floor(fraction * region_measure / particle_measure<D>(r_max));
  require(n >= 1, "fix pour: a batch would hold no grain (fraction ", fraction, " of a region of ",
          region_measure, D == 2 ? " m^2" : " m^3", " holds less than one grain of the largest size)");
  return static_cast<std::uint64_t>(n);
}

namespace detail {
/// Spheres on a uniform grid for overlap tests; a cell is at least as large as the
/// largest contact distance, so the 3^D neighbouring cells hold every sphere that can
/// touch a query.
template <int D>
class OverlapGrid {
 public:
  void reset(const Vec<D>& lo, const Vec<D>& hi, double cell) {
    cell_ = cell;
    std::size_t total = 1;
    for (int k = 0; k < D; ++k) {
      lo_[k] = lo[k] - cell;
      n_[k] = 3 + static_cast<int>((hi[k] - lo[k]) / cell);
      total *= static_cast<std::size_t>(n_[k]);
    }
    cells_.assign(total, {});
  }
  void add(const Vec<D>& x, double r) { cells_[index(x)].emplace_back(x, r); }
  /// True if a sphere (x, r) overlaps or touches one stored (fix pour: rsq <= radsum^2).
  bool hits(const Vec<D>& x, double r) const {
    int c0[D];
    for (int k = 0; k < D; ++k) c0[k] = coord(x[k], k);
    constexpr int stencil = D == 2 ? 9 : 27;
    for (int s = 0; s < stencil; ++s) {
      int rem = s;
      std::size_t c = 0, stride = 1;
      bool valid = true;
      for (int k = 0; k < D && valid; ++k) {
        const int ck = c0[k] + rem % 3 - 1;
        rem /= 3;
        valid = ck >= 0 && ck < n_[k];
        c += stride * static_cast<std::size_t>(ck);
        stride *= static_cast<std::size_t>(n_[k]);
      }
      if (!valid) continue;
      for (const auto& [y, ry] : cells_[c])
        if ((x - y).squaredNorm() <= (r + ry) * (r + ry)) return true;
    }
    return false;
  }

 private:
  int coord(double x, int k) const { return std::clamp(static_cast<int>(std::floor((x - lo_[k]) / cell_)), 0, n_[k] - 1); }
  std::size_t index(const Vec<D>& x) const {
    std::size_t c = 0, stride = 1;
    for (int k = 0; k < D; ++k) {
      c += stride * static_cast<std::size_t>(coord(x[k], k));
      stride *= static_cast<std::size_t>(n_[k]);
    }
    return c;
  }
  double cell_ = 1;
  double lo_[D] = {};
  int n_[D] = {};
  std::vector<std::vector<std::pair<Vec<D>, double>>> cells_;
};

// The region's shape as fix pour samples it: box (block) or z-axis cylinder.
template <int D>
Vec<D> pour_lateral_sample(const BoxRegion<D>& b, Rng& rng, double h) {
  Vec<D> p;
  for (int k = 0; k < D - 1; ++k) p[k] = b.lo[k] + rng.uniform() * (b.hi[k] - b.lo[k]);
  p[D - 1] = h;
  return p;
}
inline Vec3 pour_lateral_sample(const CylinderRegion& c, Rng& rng, double h) {
  double a, b;
  do {  // uniform over the disc by rejection from its square
    a = rng.uniform() - 0.5;
    b = rng.uniform() - 0.5;
  } while (a * a + b * b >= 0.25);
  return {c.cx + 2 * a * c.radius, c.cy + 2 * b * c.radius, h};
}
// Whether an existing sphere (x, r) could touch a grain of radius <= r_max placed in the
// region (fix pour's overlap(): the region grown by r + r_max).
template <int D>
bool pour_near(const BoxRegion<D>& b, const Vec<D>& x, double delta) {
  for (int k = 0; k < D; ++k)
    if (x[k] < b.lo[k] - delta || x[k] > b.hi[k] + delta) return false;
  return true;
}
inline bool pour_near(const CylinderRegion& c, const Vec3& x, double delta) {
  const double dx = x.x() - c.cx, dy = x.y() - c.cy, R = c.radius + delta;
  return dx * dx + dy * dy <= R * R && x.z() >= c.z0 - delta && x.z() <= c.z1 + delta;
}
}  // namespace detail

template <int D, class Region>
class FixPourInserter {
 public:
  struct Config {
    Region region;
    SizeDistribution sizes = SizeDistribution::paper();
    /// fix pour's `vol` fraction: nominal, counted with the largest diameter.
    double fraction = D == 2 ? 0.2 : 0.1;
    std::uint64_t total = 0;  // N, grains to pour in all
    /// fix pour's `vel ... vy` (2D) / `vz` (3D): vertical velocity at the top of the region,
    /// <= 0 (downwards; the paper releases at rest).
    double vertical_velocity = 0;
    /// fix pour's `vel vxlo vxhi [vylo vyhi]`: lateral velocity ranges (uniform).
    std::array<double, D - 1> lateral_lo{}, lateral_hi{};
    /// fix pour's `vol ... Nattempt`: attempts per grain, pooled over the batch (LAMMPS
    /// default 50).
    std::uint64_t max_attempts = 50;
    /// Called with a message when a batch is short (LAMMPS: "Less insertions than
    /// requested"); empty: the message goes to std::cerr.
    std::function<void(const std::string&)> warn;
  };

  explicit FixPourInserter(Config c) : c_(std::move(c)) {
    require(c_.total > 0, "FixPourInserter: total number of grains must be > 0");
    require(c_.fraction > 0 && c_.fraction < 1, "FixPourInserter: fraction ", c_.fraction, " must be in (0, 1)");
    require(c_.vertical_velocity <= 0 && std::isfinite(c_.vertical_velocity), "FixPourInserter: vertical_velocity ",
            c_.vertical_velocity, " m/s must be <= 0 (grains are poured downwards; fix pour would insert them "
            "moving down anyway)");
    require(c_.max_attempts >= 1, "FixPourInserter: max_attempts must be >= 1");
    for (int k = 0; k < D - 1; ++k)
      require(c_.lateral_lo[k] <= c_.lateral_hi[k], "FixPourInserter: lateral velocity range ", k, " is empty (lo ",
              c_.lateral_lo[k], " > hi ", c_.lateral_hi[k], ")");
    r_max_ = 0.5 * c_.sizes.max_diameter();
    c_.region.validate(r_max_);
    nper_ = fix_pour_batch_size<D>(c_.fraction, c_.region.measure(), r_max_);
  }

  const Config& config() const { return c_; }
  /// Grains requested per batch (LAMMPS nper).
  std::uint64_t batch_size() const { return nper_; }
  /// Steps between batches (LAMMPS nfreq) for a time step dt and gravity g.
  std::uint64_t period(double dt, double g = k_standard_gravity) const {
    return fix_pour_period(height(), c_.vertical_velocity, g, dt);
  }
  double height() const { return c_.region.bbox_hi()[D - 1] - c_.region.bottom(); }
  double top() const { return c_.region.bbox_hi()[D - 1]; }
  std::uint64_t inserted() const { return inserted_; }
  std::uint64_t batches() const { return batches_; }
  bool done() const { return inserted_ >= c_.total; }
  /// Batches that placed fewer grains than requested, and the grains they left out (not
  /// made up later: later batches request nper as before).
  std::uint64_t short_batches() const { return short_batches_; }
  std::uint64_t missing() const { return missing_; }
  /// Step of the next batch (meaningful once the first batch is in).
  std::uint64_t next_step() const { return next_step_; }

  /// Steps the caller may run before the next batch is due (pour_and_settle runs no
  /// further, so batches come exactly every nfreq steps).
  template <class Sim>
  std::uint64_t steps_to_next_insertion(const Sim& sim) const {
    if (done() || !started_) return 0;
    return next_step_ > sim.step() ? next_step_ - sim.step() : 0;
  }

  /// Inserts a batch if one is due: the first at the first call, then every nfreq steps.
  template <class Sim>
  std::size_t maybe_insert(Sim& sim) {
    if (done()) return 0;
    if (started_ && sim.step() < next_step_) return 0;
    check_gravity_and_step(sim);
    const std::size_t n = insert_batch(sim);
    if (!started_) {
      started_ = true;
      next_step_ = sim.step();
    }
    next_step_ += nfreq_;
    return n;
  }

  // Progress for checkpoints (the RNG lives in the simulation's checkpoint).
  void save(io::BinaryWriter& w) const {
    w.put(inserted_);
    w.put(batches_);
    w.put(short_batches_);
    w.put(missing_);
    w.put(next_step_);
    w.put(static_cast<std::uint64_t>(started_));
    w.put(nfreq_);
    w.put(dt_);
    w.put(g_);
    w.put(fingerprint());
  }
  void load(io::BinaryReader& r) {
    inserted_ = r.get<std::uint64_t>();
    batches_ = r.get<std::uint64_t>();
    short_batches_ = r.get<std::uint64_t>();
    missing_ = r.get<std::uint64_t>();
    next_step_ = r.get<std::uint64_t>();
    started_ = r.get<std::uint64_t>() != 0;
    nfreq_ = r.get<std::uint64_t>();
    dt_ = r.get<double>();
    g_ = r.get<double>();
    detail::check_progress(r, fingerprint(), inserted_, c_.total);
    require(batches_ <= inserted_ + missing_ + 1 && (!started_ || (nfreq_ >= 1 && dt_ > 0 && g_ > 0)), "'",
            r.path(), "' is inconsistent: implausible pour progress");
  }

 private:
  std::uint64_t fingerprint() const {
    return detail::protocol_fingerprint<D>(c_.region, c_.sizes, c_.fraction, c_.total, c_.vertical_velocity);
  }
  // fix pour needs gravity along -up (LAMMPS: -y in 2D, -z in 3D) and refuses a change of
  // time step or gravity once pouring started (nfreq and the velocities depend on them).
  template <class Sim>
  void check_gravity_and_step(const Sim& sim) {
    const Vec<D> grav = sim.options().gravity;
    const double g = grav.norm();
    require(g > 0 && (grav + g * up<D>()).norm() <= 1e-3 * g,
            "FixPourInserter: gravity must point straight down (-", D == 2 ? "y" : "z", "), as fix pour requires");
    if (!started_) {
      dt_ = sim.dt();
      g_ = g;
      nfreq_ = fix_pour_period(height(), c_.vertical_velocity, g_, dt_);
    } else {
      require(sim.dt() == dt_ && g == g_, "FixPourInserter: the time step or gravity changed since pouring began (dt ",
              dt_, " -> ", sim.dt(), " s, g ", g_, " -> ", g, " m/s^2); the period nfreq depends on both");
    }
  }

  template <class Sim>
  std::size_t insert_batch(Sim& sim) {
    Rng& rng = sim.rng();
    const std::uint64_t want = std::min<std::uint64_t>(nper_, c_.total - inserted_);
    const double lo = c_.region.bottom(), hi = top();
    // Existing grains that could touch a new one; the grid cell covers the largest
    // contact distance among them.
    const auto& p = sim.particles();
    std::vector<std::size_t> near;
    double r_near = r_max_;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (detail::pour_near(c_.region, p.x[i], p.radius[i] + r_max_)) {
        near.push_back(i);
        r_near = std::max(r_near, p.radius[i]);
      }
    Vec<D> glo = c_.region.bbox_lo(), ghi = c_.region.bbox_hi();
    grid_.reset(glo, ghi, r_max_ + r_near);
    for (std::size_t i : near) grid_.add(p.x[i], p.radius[i]);

    struct New {
      Vec<D> x, v;
      double r;
    };
    std::vector<New> batch;
    batch.reserve(want);
    const std::uint64_t budget = want * c_.max_attempts;
    std::uint64_t attempts = 0;
    while (batch.size() < want) {
      const double u = rng.uniform();
      const double h = hi - u * u * (hi - lo);
      const double r = 0.5 * c_.sizes.sample_diameter(rng);
      bool placed = false;
      Vec<D> x;
      while (attempts < budget) {
        ++attempts;
        x = detail::pour_lateral_sample(c_.region, rng, h);
        if (!grid_.hits(x, r)) {
          placed = true;
          break;
        }
      }
      if (!placed) break;
      grid_.add(x, r);
      Vec<D> v;
      for (int k = 0; k < D - 1; ++k) v[k] = c_.lateral_lo[k] + rng.uniform() * (c_.lateral_hi[k] - c_.lateral_lo[k]);
      v[D - 1] = -std::sqrt(c_.vertical_velocity * c_.vertical_velocity + 2 * g_ * (hi - x[D - 1]));
      batch.push_back({x, v, r});
    }
    for (const auto& g : batch) sim.add_particle(g.x, g.r, Role::bulk, g.v);
    inserted_ += batch.size();
    ++batches_;
    if (batch.size() < want) {
      ++short_batches_;
      missing_ += want - batch.size();
      std::string msg = "fix pour: batch " + std::to_string(batches_) + " placed " + std::to_string(batch.size()) +
                        " of " + std::to_string(want) + " grains (" + std::to_string(budget) +
                        " attempts used up); the rest is not carried to the next batch";
      if (c_.warn) c_.warn(msg);
      else std::cerr << "grainline: warning: " << msg << '\n';
    }
    return batch.size();
  }

  Config c_;
  double r_max_ = 0;
  std::uint64_t nper_ = 0;
  std::uint64_t nfreq_ = 0;
  double dt_ = 0, g_ = 0;
  std::uint64_t inserted_ = 0, batches_ = 0, short_batches_ = 0, missing_ = 0, next_step_ = 0;
  bool started_ = false;
  detail::OverlapGrid<D> grid_;
};

}  // namespace grainline::deposition
