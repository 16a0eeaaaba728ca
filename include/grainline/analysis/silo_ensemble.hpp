#pragma once
// What the paper measures on an ensemble of silos, accumulated realization by realization
// and mergeable (threads, ranks), like PileEnsemble for piles: the contact-, force- and
// RW-weighted R fields and the layering field (Fig. 3; 2D on (x, y) cells, 3D on (x, z)
// cells averaged over the depth y), and the depth profiles of the mean contact force and
// of the wall load from DEM and from the random walk (Fig. 4), with their Janssen fits.
//
// Depth profiles are sampled on fixed bins (k + 1/2) bin below each realization's own
// free surface, so realizations of slightly different fill heights average point by point;
// bins below a realization's base are NaN for it (EnsembleProfile skips them).
#include <algorithm>
#include <cmath>
#include <cstdint>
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

/// The coordinate reduction of silo fields: Cartesian in 2D, (x, z) averaged over y in 3D.
template <int D>
using SiloCoords = std::conditional_t<D == 2, Cartesian<2>, DepthAveraged>;

struct SiloEnsembleConfig {
  double d_p = k_paper_diameter;
  double cell = k_paper_diameter;  // field cells (d_p x d_p, SPEC §6)
  /// Field extent: |x| up to half_width, heights base_top .. base_top + height.
  double half_width = 0.11;
  double height = 2.6;
  double base_top = 0.5 * k_paper_diameter;
  double depth_bin = 5.0;   // d_p (Supp. Note 2 §4.1c)
  double max_depth = 0;     // m; the profiles' extent below the free surface (0 = height)
};

/// Mean and spread of one depth profile of the ensemble, and its Janssen fit.
struct SiloDepthSummary {
  std::vector<double> depth, mean, standard_error;
  JanssenFit janssen;
};

template <int D>
class SiloEnsemble : public NetworkFieldEnsemble<SiloCoords<D>> {
  using Base = NetworkFieldEnsemble<SiloCoords<D>>;
  using Base::fields_, Base::stranded_, Base::realizations_;

 public:
  using Coords = SiloCoords<D>;
  using typename Base::SField;
  using typename Base::VField;

  explicit SiloEnsemble(const SiloEnsembleConfig& c)
      : Base(grid(c), Coords{}),
        c_(c),
        fn_(depth_coords(c), false),
        fn_rw_(depth_coords(c), false),
        wall_dem_(depth_coords(c), false),
        wall_rw_(depth_coords(c), false) {
    require(c.d_p > 0 && c.cell > 0 && c.depth_bin > 0 && c.height > 0 && c.half_width > 0,
            "SiloEnsembleConfig: d_p, cell, depth_bin, height and half_width must be > 0");
  }

  /// Adds one settled silo (the network must hold its contacts and forces).
  void add(const ContactNetwork<D>& net) {
    const auto rw = random_walk_exact(net);
    this->add_packing(net, rw);

    SiloProfileOptions po;
    po.d_p = c_.d_p;
    po.bin = c_.depth_bin;
    const SiloProfile p = silo_profile(net, std::span<const double>(rw.contact_load), po);
    fn_.add(resample(p.mean_fn));
    fn_rw_.add(resample(p.mean_rw));
    wall_dem_.add(resample(p.wall_load_dem));
    wall_rw_.add(resample(p.wall_load_rw));

    const double h = fill_height(net, c_.base_top, c_.d_p);
    fill_sum_ += h;
    fill_sq_ += h * h;
  }

  void merge(const SiloEnsemble& o) {
    this->merge_packings(o);
    fn_.merge(o.fn_);
    fn_rw_.merge(o.fn_rw_);
    wall_dem_.merge(o.wall_dem_);
    wall_rw_.merge(o.wall_rw_);
    fill_sum_ += o.fill_sum_;
    fill_sq_ += o.fill_sq_;
  }

  /// Mean normal force per contact over T_W against depth (DEM F_n, RW F^RW).
  const EnsembleProfile& mean_force_dem() const { return fn_; }
  const EnsembleProfile& mean_force_rw() const { return fn_rw_; }
  /// Load carried by the walls per depth bin over T_W (DEM: along ĝ; RW: absorbed).
  const EnsembleProfile& wall_load_dem() const { return wall_dem_; }
  const EnsembleProfile& wall_load_rw() const { return wall_rw_; }
  double mean_fill_height() const { return realizations_ ? fill_sum_ / realizations_ : k_no_sample; }
  double fill_height_sd() const {
    if (realizations_ < 2) return k_no_sample;
    const double n = static_cast<double>(realizations_), m = fill_sum_ / n;
    return std::sqrt(std::max(0.0, (fill_sq_ - n * m * m) / (n - 1)));
  }
  const SiloEnsembleConfig& config() const { return c_; }

  /// Saves or loads the whole ensemble (configuration included) through named records
  /// (io/archive.hpp; docs/ensembles.md), bit for bit.
  template <class Ar>
  void archive(Ar& ar) {
    archive_grid_config(ar, c_);
    ar("config.depth_bin", c_.depth_bin);
    ar("config.max_depth", c_.max_depth);
    ar.nested("fields", fields_);
    ar.nested("mean_force_dem", fn_);
    ar.nested("mean_force_rw", fn_rw_);
    ar.nested("wall_load_dem", wall_dem_);
    ar.nested("wall_load_rw", wall_rw_);
    ar("fill_sum", fill_sum_);
    ar("fill_sq", fill_sq_);
    ar("stranded", stranded_);
    archive_count(ar, "realizations", realizations_);
  }

  /// Mean, standard error and Janssen fit of a depth profile, over depths that lie above
  /// the base in every realization (below the shallowest fill, the deepest bins mix the
  /// base with grains and would bend the fit). Depth and λ in m.
  SiloDepthSummary summary(const EnsembleProfile& e) const {
    SiloDepthSummary s;
    const auto m = e.mean(), se = e.standard_error();
    const double deepest = mean_fill_height() - 2 * fill_height_sd_or0() - c_.depth_bin * c_.d_p;
    for (std::size_t k = 0; k < m.size(); ++k) {
      if (!std::isfinite(m[k]) || e.count()[k] < realizations_) continue;
      if (e.coord()[k] > deepest) continue;
      s.depth.push_back(e.coord()[k]);
      s.mean.push_back(m[k]);
      s.standard_error.push_back(se[k]);
    }
    if (s.depth.size() >= 3) {
      // Errors weight the fit only when every point has one (2+ realizations).
      bool all = realizations_ >= 2;
      for (double x : s.standard_error) all = all && std::isfinite(x) && x > 0;
      s.janssen = fit_janssen(std::span<const double>(s.depth), std::span<const double>(s.mean),
                              all ? std::span<const double>(s.standard_error) : std::span<const double>());
    }
    return s;
  }

 private:
  double fill_height_sd_or0() const {
    const double s = fill_height_sd();
    return std::isfinite(s) ? s : 0.0;
  }
  static Grid<2> grid(const SiloEnsembleConfig& c) {
    return Grid<2>::covering(Vec2(-c.half_width, c.base_top), Vec2(c.half_width, c.base_top + c.height),
                             Vec2(c.cell, c.cell), Vec2(0.0, c.base_top));
  }
  static std::vector<double> depth_coords(const SiloEnsembleConfig& c) {
    const double bin = c.depth_bin * c.d_p;
    const double extent = c.max_depth > 0 ? c.max_depth : c.height;
    std::vector<double> z;
    for (std::size_t k = 0; (k + 0.5) * bin < extent; ++k) z.push_back((k + 0.5) * bin);
    return z;
  }
  std::vector<double> resample(const std::vector<double>& v) const {
    std::vector<double> out(fn_.coord().size(), k_no_sample);
    for (std::size_t k = 0; k < std::min(v.size(), out.size()); ++k) out[k] = v[k];
    return out;
  }

  SiloEnsembleConfig c_;
  EnsembleProfile fn_, fn_rw_, wall_dem_, wall_rw_;
  double fill_sum_ = 0, fill_sq_ = 0;
};

}  // namespace grainline::analysis
