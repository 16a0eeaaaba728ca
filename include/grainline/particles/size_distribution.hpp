#pragma once
// Particle size distributions of the paper (SPEC §2): uniform in [0.8, 1.2] d_p
// (delta = 20 %), [0.9, 1.1] d_p (10 %), monodisperse, or a user's list.
#include <algorithm>
#include <cmath>
#include <vector>

#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/rng.hpp"

namespace grainline {

class SizeDistribution {
 public:
  /// Diameters uniform in [d (1 - delta), d (1 + delta)].
  static SizeDistribution uniform(double mean_diameter, double delta) {
    require(std::isfinite(mean_diameter) && mean_diameter > 0, "mean diameter ",
            mean_diameter, " must be > 0");
    require(delta >= 0 && delta < 1, "polydispersity delta = ", delta, " must lie in [0, 1)");
    SizeDistribution s;
    s.lo_ = mean_diameter * (1 - delta);
    s.hi_ = mean_diameter * (1 + delta);
    return s;
  }
  static SizeDistribution monodisperse(double diameter) { return uniform(diameter, 0.0); }
  /// Diameters drawn with equal probability from a list (a discrete distribution).
  static SizeDistribution discrete(std::vector<double> diameters) {
    require(!diameters.empty(), "a discrete size distribution needs at least one diameter");
    for (double d : diameters)
      require(std::isfinite(d) && d > 0, "diameter ", d, " in the size list must be > 0");
    SizeDistribution s;
    s.list_ = std::move(diameters);
    s.lo_ = *std::min_element(s.list_.begin(), s.list_.end());
    s.hi_ = *std::max_element(s.list_.begin(), s.list_.end());
    return s;
  }
  /// The paper's default: d_p = 1 cm, uniform in [0.8, 1.2] d_p.
  static SizeDistribution paper() { return uniform(k_paper_diameter, 0.2); }

  double sample_diameter(Rng& rng) const {
    if (!list_.empty()) return list_[rng.below(list_.size())];
    if (hi_ == lo_) return lo_;
    return rng.uniform(lo_, hi_);
  }
  double min_diameter() const { return lo_; }
  double max_diameter() const { return hi_; }
  double mean_diameter() const {
    if (list_.empty()) return 0.5 * (lo_ + hi_);
    double s = 0;
    for (double d : list_) s += d;
    return s / list_.size();
  }
  /// Mean of d^k over the distribution (area k = 2, volume k = 3 fractions need it).
  double mean_power(int k) const {
    if (!list_.empty()) {
      double s = 0;
      for (double d : list_) s += std::pow(d, k);
      return s / list_.size();
    }
    if (hi_ == lo_) return std::pow(lo_, k);
    return (std::pow(hi_, k + 1) - std::pow(lo_, k + 1)) / ((k + 1) * (hi_ - lo_));
  }

 private:
  double lo_ = 0, hi_ = 0;
  std::vector<double> list_;
};

}  // namespace grainline
