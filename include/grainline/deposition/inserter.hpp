#pragma once
// Batch insertion (paper Supp. Note 2): a region is filled at random with non-overlapping
// particles to a target area (2D) or volume (3D) fraction; the next batch is created only
// once the current batch has left the region; pouring stops after a given total.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"
#include "grainline/core/role.hpp"
#include "grainline/io/binary.hpp"
#include "grainline/particles/size_distribution.hpp"

namespace grainline::deposition {

/// Area of a disc (2D area fraction) or volume of a sphere (3D volume fraction).
template <int D>
double particle_measure(double r) {
  return D == 2 ? k_pi * r * r : 4.0 / 3.0 * k_pi * r * r * r;
}

/// Random sequential addition cannot pack beyond its jamming limit (about 0.547 for discs,
/// 0.38 for spheres); asking for more can never succeed, so it is refused up front.
template <int D>
constexpr double k_rsa_jamming = D == 2 ? 0.547 : 0.384;

namespace detail {
/// What makes an insertion protocol (the region, the sizes, the fraction, the total, and
/// `extra` for a protocol's own settings), as one number saved with its progress: progress
/// saved under one configuration is refused, not resumed, under another.
template <int D, class Region>
std::uint64_t protocol_fingerprint(const Region& region, const SizeDistribution& sizes, double fraction,
                                   std::uint64_t total, double extra) {
  io::BinaryWriter w;
  w.put<D>(region.bbox_lo());
  w.put<D>(region.bbox_hi());
  w.put(region.measure());
  w.put(sizes.min_diameter());
  w.put(sizes.max_diameter());
  w.put(sizes.mean_diameter());
  w.put(fraction);
  w.put(total);
  w.put(extra);
  return io::fnv1a64(w.bytes().data(), w.bytes().size());
}

/// Reads a saved fingerprint and the count inserted so far, and refuses what cannot be
/// this configuration's progress.
inline void check_progress(io::BinaryReader& r, std::uint64_t fingerprint, std::uint64_t inserted,
                           std::uint64_t total) {
  require(r.get<std::uint64_t>() == fingerprint, "'", r.path(),
          "' was saved with another insertion configuration (region, sizes, fraction, total or velocity differ): "
          "resume a pour with the configuration it was saved with");
  require(inserted <= total, "'", r.path(), "' is inconsistent: ", inserted, " grains inserted of a total of ", total);
}
}  // namespace detail

template <int D, class Region>
class BatchInserter {
 public:
  struct Config {
    Region region;
    SizeDistribution sizes = SizeDistribution::paper();
    double fraction = D == 2 ? 0.2 : 0.1;  // the paper's area / volume fraction
    std::uint64_t total = 0;               // particles to pour in all
    Vec<D> velocity = Vec<D>::Zero();      // initial velocity of new particles
    std::uint64_t max_attempts = 10000;    // failed placements of one particle before giving up
    /// A batch that jams (no room left for the next particle, after random tries and a
    /// lattice scan) at or above this share of the target fraction is inserted short, as
    /// LAMMPS fix pour does, and counted (short_batches()); the particle that did not fit
    /// opens the next batch, so the size sequence is not biased. Below it, insertion fails.
    /// 1 = every batch must reach the target.
    double accept_short_batch = 0.9;
  };

  explicit BatchInserter(const Config& c) : c_(c) {
    require(c.total > 0, "BatchInserter: total number of particles must be > 0");
    require(c.fraction > 0 && c.fraction < k_rsa_jamming<D>, "BatchInserter: target fraction ", c.fraction,
            " is out of reach: random sequential insertion jams at about ", k_rsa_jamming<D>,
            " (", D == 2 ? "area" : "volume", " fraction)");
    require(c.accept_short_batch > 0 && c.accept_short_batch <= 1, "BatchInserter: accept_short_batch ",
            c.accept_short_batch, " must be in (0, 1]");
    c.region.validate(0.5 * c.sizes.max_diameter());
  }

  const Config& config() const { return c_; }
  std::uint64_t inserted() const { return inserted_; }
  std::uint64_t batches() const { return batches_; }
  bool done() const { return inserted_ >= c_.total; }
  /// Fraction reached by the last batch (below the target for the final, partial one, and
  /// for a short batch).
  double last_fraction() const { return last_fraction_; }
  /// Batches that jammed below the target fraction (see Config::accept_short_batch), and
  /// the lowest fraction one of them reached (1 if none).
  std::uint64_t short_batches() const { return short_batches_; }
  double lowest_short_fraction() const { return lowest_short_fraction_; }

  /// True once every particle of the last batch has left the region (its lowest point is
  /// below the region's bottom) or was removed from the simulation.
  template <class Sim>
  bool region_clear(const Sim& sim) const {
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.id[i] < batch_first_id_ || p.is_fixed(i)) continue;
      if (p.x[i][D - 1] - p.radius[i] < c_.region.bottom()) continue;
      return false;
    }
    return true;
  }

  /// Inserts the next batch if there is one to insert and the region is clear. Returns the
  /// number of particles inserted (0 if it waited).
  template <class Sim>
  std::size_t maybe_insert(Sim& sim) {
    if (done() || !region_clear(sim)) return 0;
    return insert_batch(sim);
  }

  /// Fills the region now (existing particles in it are avoided). Throws if the target
  /// fraction cannot be reached, saying how far it got.
  template <class Sim>
  std::size_t insert_batch(Sim& sim) {
    Rng& rng = sim.rng();
    const double r_max = 0.5 * c_.sizes.max_diameter();
    const Vec<D> lo = c_.region.bbox_lo(), hi = c_.region.bbox_hi();
    setup_grid(lo, hi, r_max);
    // Existing particles that could touch the region block their space.
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      bool near = true;
      for (int k = 0; k < D; ++k)
        near = near && p.x[i][k] > lo[k] - p.radius[i] - r_max && p.x[i][k] < hi[k] + p.radius[i] + r_max;
      if (near) add_to_grid(p.x[i], p.radius[i]);
    }
    const double target = c_.fraction * c_.region.measure();
    double placed = 0;
    std::size_t count = 0;
    std::vector<std::pair<Vec<D>, double>> batch;
    while (placed < target && inserted_ + count < c_.total) {
      const double r = pending_radius_ > 0 ? pending_radius_ : 0.5 * c_.sizes.sample_diameter(rng);
      pending_radius_ = 0;
      bool ok = false;
      Vec<D> x;
      for (std::uint64_t a = 0; a < c_.max_attempts && !ok; ++a) {
        x = c_.region.sample(rng, r);
        ok = free_at(x, r);
      }
      // Near its jamming limit (small regions, large draws) random tries rarely hit the few
      // holes left; look at every spot of a fine lattice before saying there is none. This
      // runs only where the random tries failed, so it changes no run that used to succeed.
      if (!ok) ok = scan_for_free(rng, r, lo, hi, x);
      if (!ok && count > 0 && placed >= c_.accept_short_batch * target) {
        pending_radius_ = r;
        ++short_batches_;
        lowest_short_fraction_ = std::min(lowest_short_fraction_, placed / c_.region.measure() / c_.fraction);
        break;
      }
      if (!ok)
        fail("deposition: could not place a particle (diameter ", 2 * r, " m) in the region after ",
             c_.max_attempts, " random attempts and a scan of every ", scan_spacing_ / r,
             " r lattice point; reached ", D == 2 ? "area" : "volume", " fraction ",
             placed / c_.region.measure(), " of the target ", c_.fraction,
             " (region too small for these particles, or obstructed; batches that jam above ",
             c_.accept_short_batch, " of the target are accepted short)");
      add_to_grid(x, r);
      batch.emplace_back(x, r);
      placed += particle_measure<D>(r);
      ++count;
    }
    batch_first_id_ = sim.next_id();
    for (const auto& [x, r] : batch) sim.add_particle(x, r, Role::bulk, c_.velocity);
    inserted_ += count;
    ++batches_;
    last_fraction_ = placed / c_.region.measure();
    return count;
  }

  // Progress for checkpoints (the RNG itself lives in the simulation's checkpoint).
  void save(io::BinaryWriter& w) const {
    w.put(inserted_);
    w.put(batches_);
    w.put(batch_first_id_);
    w.put(last_fraction_);
    w.put(pending_radius_);
    w.put(short_batches_);
    w.put(lowest_short_fraction_);
    w.put(fingerprint());
  }
  void load(io::BinaryReader& r) {
    inserted_ = r.get<std::uint64_t>();
    batches_ = r.get<std::uint64_t>();
    batch_first_id_ = r.get<std::uint64_t>();
    last_fraction_ = r.get<double>();
    pending_radius_ = r.get<double>();
    short_batches_ = r.get<std::uint64_t>();
    lowest_short_fraction_ = r.get<double>();
    detail::check_progress(r, fingerprint(), inserted_, c_.total);
    require(batches_ <= inserted_ + 1 && std::isfinite(pending_radius_) && pending_radius_ >= 0, "'", r.path(),
            "' is inconsistent: implausible batch progress");
  }

 private:
  std::uint64_t fingerprint() const {
    return detail::protocol_fingerprint<D>(c_.region, c_.sizes, c_.fraction, c_.total,
                                           c_.velocity.squaredNorm() + c_.accept_short_batch);
  }
  // Every lattice point (spacing r/4, or coarser so that at most ~4e6 are looked at) where a
  // sphere of radius r fits in the region without overlap; one of them at random.
  bool scan_for_free(Rng& rng, double r, const Vec<D>& lo, const Vec<D>& hi, Vec<D>& x) {
    double h = 0.25 * r;
    auto points = [&](double step) {
      double n = 1;
      for (int k = 0; k < D; ++k) n *= std::floor((hi[k] - lo[k]) / step) + 1;
      return n;
    };
    while (points(h) > 4e6) h *= 1.5;
    scan_spacing_ = h;
    int m[D];
    for (int k = 0; k < D; ++k) m[k] = static_cast<int>(std::floor((hi[k] - lo[k]) / h)) + 1;
    std::vector<Vec<D>> free;
    int idx[D] = {};
    for (;;) {
      Vec<D> p;
      for (int k = 0; k < D; ++k) p[k] = lo[k] + idx[k] * h;
      if (c_.region.fits(p, r) && free_at(p, r)) free.push_back(p);
      int k = 0;
      while (k < D && ++idx[k] == m[k]) idx[k++] = 0;
      if (k == D) break;
    }
    if (free.empty()) return false;
    const auto pick = std::min<std::size_t>(free.size() - 1, static_cast<std::size_t>(rng.uniform(0.0, 1.0) * static_cast<double>(free.size())));
    x = free[pick];
    return true;
  }

  void setup_grid(const Vec<D>& lo, const Vec<D>& hi, double r_max) {
    cell_ = 2 * r_max;
    total_cells_ = 1;
    for (int k = 0; k < D; ++k) {
      glo_[k] = lo[k] - 2 * r_max;
      n_[k] = 1 + static_cast<int>((hi[k] - lo[k] + 4 * r_max) / cell_);
      total_cells_ *= n_[k];
    }
    grid_.assign(total_cells_, {});
  }
  int cell_coord(double x, int k) const {
    return std::clamp(static_cast<int>((x - glo_[k]) / cell_), 0, n_[k] - 1);
  }
  void add_to_grid(const Vec<D>& x, double r) {
    std::size_t c = 0, s = 1;
    for (int k = 0; k < D; ++k) {
      c += s * static_cast<std::size_t>(cell_coord(x[k], k));
      s *= static_cast<std::size_t>(n_[k]);
    }
    grid_[c].emplace_back(x, r);
  }
  // No overlap with anything in the grid. A stored sphere may be as large as the grid
  // cell (2 r_max), so neighbouring cells one step away cover every possible contact.
  bool free_at(const Vec<D>& x, double r) const {
    int c0[D];
    for (int k = 0; k < D; ++k) c0[k] = cell_coord(x[k], k);
    const int stencil = D == 2 ? 9 : 27;
    for (int s = 0; s < stencil; ++s) {
      int rem = s;
      std::size_t c = 0, st = 1;
      bool valid = true;
      for (int k = 0; k < D; ++k) {
        const int ck = c0[k] + rem % 3 - 1;
        rem /= 3;
        if (ck < 0 || ck >= n_[k]) { valid = false; break; }
        c += st * static_cast<std::size_t>(ck);
        st *= static_cast<std::size_t>(n_[k]);
      }
      if (!valid) continue;
      for (const auto& [y, ry] : grid_[c])
        if ((x - y).squaredNorm() < (r + ry) * (r + ry)) return false;
    }
    return true;
  }

  Config c_;
  std::uint64_t inserted_ = 0, batches_ = 0, batch_first_id_ = 0;
  double last_fraction_ = 0;
  double cell_ = 0;
  double scan_spacing_ = 0;  // lattice spacing of the last fallback scan
  double pending_radius_ = 0;  // drawn but did not fit: the next batch starts with it
  std::uint64_t short_batches_ = 0;
  double lowest_short_fraction_ = 1;
  double glo_[D] = {};
  int n_[D] = {};
  std::size_t total_cells_ = 0;
  std::vector<std::vector<std::pair<Vec<D>, double>>> grid_;
};

}  // namespace grainline::deposition
