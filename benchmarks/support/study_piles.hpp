#pragma once
// Small 2D narrow-source piles for the speed-against-accuracy studies, and the pile
// observables they compare: angle of repose, base-stress profile (DEM loads, SPEC §6) on
// fixed coordinates, and the binned contact-line field (R vectors of the contact network).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "grainline/analysis/field.hpp"
#include "grainline/analysis/pile_metrics.hpp"
#include "grainline/analysis/profiles.hpp"
#include "grainline/analysis/r_vector.hpp"
#include "grainline/deposition/scenes.hpp"
#include "study_common.hpp"

namespace grainline::bench {

/// One poured pile: the network at rest and what it cost.
struct PileRun {
  bool ok = true;
  std::string error;        // the guard's message if the run was stopped
  double wall_s = 0;        // wall time of the pour and settle
  std::uint64_t steps = 0;
  double sim_time = 0;
  bool settled = false;     // KE criterion reached (else: the time limit)
  std::size_t asleep = 0;   // particles asleep at the end (SleepOptions)
  double rest_wall_s = 0;   // wall time of the extra run at rest (rest_time), if asked
  double base_top = 0;
  analysis::ContactNetwork<2> net;
  analysis::PileShape shape;
};

/// Pours a 2D narrow-source (b) pile (the smaller of the paper's 2D sources, SPEC §5)
/// with the given law and stepper and returns it at rest (KE < 1e-12 J per grain) or at
/// the time limit, then (rest_time > 0) runs that much longer at rest, timed apart: the
/// quiet scene where skipping settled work should pay. A guard failure is caught and
/// reported, not thrown.
template <class Law = contact::HookeHistory, class Stepper = integrate::VelocityVerlet>
PileRun pour_pile(deposition::PileConfig c, double time_limit, double rest_time = 0) {
  PileRun r;
  c.source = deposition::PileSource::narrow_b;
  try {
    auto dep = deposition::make_pile_2d<Law, Stepper>(c);
    deposition::PourOptions po;
    po.time_limit = time_limit;
    const auto res = deposition::pour_and_settle(dep.sim, dep.inserter, po);
    r.wall_s = res.wall_seconds;
    r.steps = res.steps;
    r.sim_time = res.sim_time;
    r.settled = res.reason == deposition::StopReason::settled;
    if (rest_time > 0)
      r.rest_wall_s = time_it([&] { dep.sim.run(static_cast<std::uint64_t>(rest_time / dep.sim.dt())); });
    r.asleep = dep.sim.asleep_count();
    r.base_top = dep.base_top;
    r.net = dep.sim.network();
    r.shape = analysis::pile_shape(r.net, r.base_top);
  } catch (const grainline::Error& e) {
    r.ok = false;
    r.error = e.what();
  }
  return r;
}

/// Means over the piles of an ensemble that ran to the end (failed ones are counted apart).
struct PileSummary {
  int ok = 0, settled = 0;
  double wall_s = 0, steps = 0, phi_mean = 0, phi_sd = 0, coordination = 0;
  std::string first_error;  // of the first failed pile, commas and quotes made CSV-safe
};

inline PileSummary summarize(const std::vector<PileRun>& piles) {
  PileSummary m;
  double phi2 = 0;
  for (const auto& p : piles) {
    if (!p.ok) {
      if (m.first_error.empty()) m.first_error = p.error;
      continue;
    }
    ++m.ok;
    m.settled += p.settled;
    m.wall_s += p.wall_s;
    m.steps += static_cast<double>(p.steps);
    m.phi_mean += p.shape.angle_deg;
    phi2 += p.shape.angle_deg * p.shape.angle_deg;
    m.coordination += p.shape.coordination;
  }
  for (auto& ch : m.first_error)
    if (ch == '"' || ch == ',') ch = ';';
  const double n = m.ok > 0 ? m.ok : 1;
  m.wall_s /= n;
  m.steps /= n;
  m.phi_mean /= n;
  m.coordination /= n;
  m.phi_sd = m.ok > 1 ? std::sqrt(std::max(0.0, (phi2 - n * m.phi_mean * m.phi_mean) / (n - 1))) : 0.0;
  return m;
}

/// Coordinates of the base-stress profile: the base particles' x (the pile axis at the
/// source's centre, x = 0), the same for every pile of the same size.
inline std::vector<double> base_coords(const analysis::ContactNetwork<2>& net) {
  analysis::BaseStressOptions<2> bo;
  bo.axis = analysis::Lateral<2>(0.0);
  return analysis::base_profile_coords(net, bo);
}

/// Base stress over T_W (1/m) from the DEM loads, at the given coordinates.
inline std::vector<double> base_stress(const analysis::ContactNetwork<2>& net, const std::vector<double>& coords) {
  analysis::BaseStressOptions<2> bo;
  bo.axis = analysis::Lateral<2>(0.0);
  const auto load = analysis::dem_boundary_load(net);
  return analysis::base_stress_profile(net, std::span<const double>(load), coords, bo).value;
}

/// The contact-line field: mean R vector of bulk particles in cells of 2 d_p on a grid
/// fixed in space (|x| < half_width, 0 < y < height, in d_p), flattened as
/// (Rx, Ry) per cell, NaN in empty cells, so piles of one size can be compared cell by cell.
inline std::vector<double> contact_line_field(const analysis::ContactNetwork<2>& net, double half_width_dp,
                                              double height_dp) {
  const double d = k_paper_diameter;
  const auto grid = analysis::Grid<2>::covering(Vec2(-half_width_dp * d, 0.0), Vec2(half_width_dp * d, height_dp * d),
                                                Vec2::Constant(2 * d));
  analysis::VectorField<analysis::Cartesian<2>> f(grid);
  const auto R = analysis::contact_vectors(net);
  analysis::bin_vectors(f, net, std::span<const Vec2>(R.r));
  std::vector<double> out;
  out.reserve(2 * grid.size());
  for (std::size_t c = 0; c < grid.size(); ++c) {
    const bool has = f.count(c) > 0;
    const Vec2 m = has ? Vec2(f.mean(c)) : Vec2::Constant(std::nan(""));
    out.push_back(m.x());
    out.push_back(m.y());
  }
  return out;
}

}  // namespace grainline::bench
