#pragma once
// Everything the paper measures on an ensemble of piles, accumulated realization by
// realization in O(grid) memory and mergeable (threads, ranks): the contact-, force- and
// RW-weighted R fields (Figs 2, Supp. 11-12), the layering field, the base-stress profiles
// from DEM and from the random walk (Fig. 4), the mean free surface and pile shape
// (Supp. Table 1), the orientation distribution of R in the core (Fig. 2f).
//
// 2D piles bin on (x, y) cells; 3D piles on axisymmetric (r, z) cells (SPEC §6).
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/displacement.hpp"
#include "grainline/analysis/field.hpp"
#include "grainline/analysis/network_fields.hpp"
#include "grainline/analysis/pile_metrics.hpp"
#include "grainline/analysis/profiles.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/core/constants.hpp"

namespace grainline::analysis {

/// The coordinate reduction of pile fields: Cartesian in 2D, (r, z) about the z axis in 3D.
template <int D>
using PileCoords = std::conditional_t<D == 2, Cartesian<2>, Axisymmetric>;

template <int D>
struct PileEnsembleConfig {
  double d_p = k_paper_diameter;
  double cell = k_paper_diameter;  // field cells (d_p x d_p, SPEC §6)
  /// Field extent: |x| (2D) or r (3D) up to half_width, heights base_top .. base_top + height.
  double half_width = 0.3;
  double height = 0.15;
  double base_top = 0.5 * k_paper_diameter;
  /// Base particles' profile coordinates (lateral offset in 2D, ring centres in 3D); empty
  /// = taken from the first realization added.
  std::vector<double> profile_coords;
  int orientation_bins = 36;  // histogram of the angle of R in the core, over [-90, 90] deg
};

template <int D>
class PileEnsemble : public NetworkFieldEnsemble<PileCoords<D>> {
  using Base = NetworkFieldEnsemble<PileCoords<D>>;
  using Base::fields_, Base::stranded_, Base::realizations_;

 public:
  using Coords = PileCoords<D>;
  using typename Base::SField;
  using typename Base::VField;

  explicit PileEnsemble(const PileEnsembleConfig<D>& c)
      : Base(grid(c), coords()),
        c_(c),
        orientation_(static_cast<std::size_t>(c.orientation_bins), 0.0) {}

  /// Adds one settled pile (the network must hold its contacts and forces).
  void add(const ContactNetwork<D>& net) {
    // Fields: R vectors three ways, layering order.
    const auto rw = random_walk_exact(net);
    const auto R = this->add_packing(net, rw);

    // Base stress, DEM and RW, with the pile axis at the origin.
    BaseStressOptions<D> bo;
    bo.d_p = c_.d_p;
    bo.axis = Lateral<D>::Zero();
    if (c_.profile_coords.empty()) c_.profile_coords = base_profile_coords(net, bo);
    if (!dem_) {
      dem_.emplace(c_.profile_coords);
      rwp_.emplace(c_.profile_coords);
    }
    const auto dem_load = dem_boundary_load(net);
    dem_->add(base_stress_profile(net, std::span<const double>(dem_load), c_.profile_coords, bo));
    rwp_->add(base_stress_profile(net, std::span<const double>(rw.boundary_load), c_.profile_coords, bo));

    // Shape, free surface, stranded weight, orientation of R in the core (right half).
    const auto hp = height_profile<D>(net, c_.base_top, Vec<D>(Vec<D>::Zero()), c_.d_p, c_.half_width);
    if (height_sum_.empty()) {
      height_distance_ = hp.distance;
      height_sum_.assign(hp.height.size(), 0.0);
    }
    for (std::size_t k = 0; k < std::min(hp.height.size(), height_sum_.size()); ++k) height_sum_[k] += hp.height[k];
    const PileShape s = pile_shape(net, c_.base_top, c_.d_p);
    shapes_.push_back(s);
    for (std::size_t i = 0; i < net.size(); ++i) {
      if (net.role[i] != Role::bulk || R.counted[i] == 0) continue;
      const Vec<D>& x = net.position[i];
      const double lateral = D == 2 ? x[0] : std::hypot(x[0], x[1]);
      if (lateral < 0 || lateral > 0.3 * s.radius || (D == 2 && x[0] < 0)) continue;
      // Angle of R from the downward vertical, positive outwards (away from the axis).
      double out;
      if constexpr (D == 2) out = R.r[i][0];
      else out = lateral > 0 ? (R.r[i][0] * x[0] + R.r[i][1] * x[1]) / lateral : 0.0;
      const double a = std::atan2(out, -R.r[i][D - 1]) * 180 / k_pi;
      const int b = std::clamp(static_cast<int>((a + 90) / 180 * c_.orientation_bins), 0, c_.orientation_bins - 1);
      orientation_[b] += 1;
    }
  }

  /// Another ensemble of the same configuration (another thread's share).
  void merge(const PileEnsemble& o) {
    this->merge_packings(o);
    if (o.dem_) {
      if (!dem_) {
        dem_ = o.dem_;
        rwp_ = o.rwp_;
      } else {
        dem_->merge(*o.dem_);
        rwp_->merge(*o.rwp_);
      }
    }
    if (height_sum_.empty()) {
      height_sum_ = o.height_sum_;
      height_distance_ = o.height_distance_;
    } else {
      for (std::size_t k = 0; k < std::min(height_sum_.size(), o.height_sum_.size()); ++k)
        height_sum_[k] += o.height_sum_[k];
    }
    shapes_.insert(shapes_.end(), o.shapes_.begin(), o.shapes_.end());
    for (std::size_t b = 0; b < orientation_.size(); ++b) orientation_[b] += o.orientation_[b];
  }

  /// The base stress profiles: there are none before the first realization is added.
  const EnsembleProfile& base_stress_dem() const {
    require(dem_.has_value(), "PileEnsemble: no realization added yet, so no base stress (DEM) profile");
    return *dem_;
  }
  const EnsembleProfile& base_stress_rw() const {
    require(rwp_.has_value(), "PileEnsemble: no realization added yet, so no base stress (RW) profile");
    return *rwp_;
  }
  const std::vector<PileShape>& shapes() const { return shapes_; }
  /// Orientation histogram of R in the right half of the core, bins over [-90, 90] deg
  /// from the downward vertical (positive = outwards), normalised to a density.
  std::vector<double> orientation_density() const {
    double s = 0;
    for (double v : orientation_) s += v;
    std::vector<double> d(orientation_);
    const double w = 180.0 / orientation_.size();
    for (auto& v : d) v = s > 0 ? v / (s * w) : 0;
    return d;
  }
  /// Mean free-surface profile and the shape of the mean pile (Supp. Table 1 measures the
  /// mean height profile).
  HeightProfile mean_height() const {
    HeightProfile hp;
    hp.bin = c_.d_p;
    hp.distance = height_distance_;
    hp.height = height_sum_;
    for (auto& h : hp.height) h /= std::max<std::size_t>(1, realizations_);
    return hp;
  }
  PileShape mean_shape() const {
    PileShape s;
    shape_from_profile(mean_height(), c_.d_p, s);
    double z = 0, zn = 0, pk = 0;
    for (const auto& x : shapes_) {
      z += x.coordination;
      zn += x.coordination_non_rattlers;
      pk += x.core_packing;
    }
    const double n = std::max<std::size_t>(1, shapes_.size());
    s.coordination = z / n;
    s.coordination_non_rattlers = zn / n;
    s.core_packing = pk / n;
    return s;
  }
  const PileEnsembleConfig<D>& config() const { return c_; }

  /// Saves or loads the whole ensemble (configuration included) through named records
  /// (io/archive.hpp; docs/ensembles.md): what a finished realization leaves on disk, and
  /// what a later run merges, bit for bit as if it had been kept in memory.
  template <class Ar>
  void archive(Ar& ar) {
    archive_grid_config(ar, c_);
    ar("config.profile_coords", c_.profile_coords);
    ar("config.orientation_bins", c_.orientation_bins);
    ar.nested("fields", fields_);
    bool profiles = dem_.has_value();
    ar("has_base_stress", profiles);
    if constexpr (Ar::loading) {
      dem_.reset();
      rwp_.reset();
      if (profiles) {
        dem_.emplace(std::vector<double>{});
        rwp_.emplace(std::vector<double>{});
      }
    }
    if (profiles) {
      ar.nested("base_stress_dem", *dem_);
      ar.nested("base_stress_rw", *rwp_);
    }
    ar("height.distance", height_distance_);
    ar("height.sum", height_sum_);
    // Shapes member by member (PileShape is a plain struct of the metrics header).
    std::vector<double> h, r, a, pk, z, zn;
    std::vector<std::uint64_t> bulk;
    for (const auto& x : shapes_) {
      h.push_back(x.height), r.push_back(x.radius), a.push_back(x.angle_deg), pk.push_back(x.core_packing);
      z.push_back(x.coordination), zn.push_back(x.coordination_non_rattlers), bulk.push_back(x.bulk);
    }
    ar("shapes.height", h);
    ar("shapes.radius", r);
    ar("shapes.angle_deg", a);
    ar("shapes.core_packing", pk);
    ar("shapes.coordination", z);
    ar("shapes.coordination_non_rattlers", zn);
    ar("shapes.bulk", bulk);
    ar("stranded", stranded_);
    ar("orientation", orientation_);
    archive_count(ar, "realizations", realizations_);
    if constexpr (Ar::loading) {
      const std::size_t m = h.size();
      require(r.size() == m && a.size() == m && pk.size() == m && z.size() == m && zn.size() == m &&
                  bulk.size() == m && height_sum_.size() == height_distance_.size() &&
                  orientation_.size() == static_cast<std::size_t>(c_.orientation_bins),
              "PileEnsemble::archive: records of different lengths (a damaged file?)");
      shapes_.resize(m);
      for (std::size_t k = 0; k < m; ++k)
        shapes_[k] = PileShape{h[k], r[k], a[k], pk[k], z[k], zn[k], static_cast<std::size_t>(bulk[k])};
    }
  }

 private:
  static Grid<2> grid(const PileEnsembleConfig<D>& c) {
    const double lo = D == 2 ? -c.half_width : 0.0;
    return Grid<2>::covering(Vec2(lo, c.base_top), Vec2(c.half_width, c.base_top + c.height), Vec2(c.cell, c.cell),
                             Vec2(0.0, c.base_top));
  }
  static Coords coords() {
    if constexpr (D == 2) return Cartesian<2>{};
    else return Axisymmetric{};
  }

  PileEnsembleConfig<D> c_;
  std::optional<EnsembleProfile> dem_, rwp_;
  std::vector<double> height_distance_, height_sum_;
  std::vector<PileShape> shapes_;
  std::vector<double> orientation_;
};

}  // namespace grainline::analysis
