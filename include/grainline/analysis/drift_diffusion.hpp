#pragma once
// The continuum limit of the random walk (paper Methods 2, eq. 5; SPEC §6):
//     ∂W/∂t = -∇·(v W) + ∇·∇(D W),   "time" t = depth along ĝ,
// with ∇ over the D-1 lateral coordinates. Three parts:
//  1. TransitionStatistics: v and D per cell (lateral × depth) from the network's downward
//     steps and their probabilities (a DownwardGraph). A walk with random depth steps τ and
//     lateral steps ξ has, by the renewal central limit theorem, drift v = E[ξ]/E[τ] and
//     diffusion D = ½ E[(ξ - vτ)(ξ - vτ)ᵀ]/E[τ] per unit depth. Moments are pooled over
//     the particles whose centres fall in the cell (each particle once, its steps weighted
//     by their probabilities); sums merge across realizations.
//  2. solve_drift_diffusion: a conservative finite-volume march in depth. Weight per cell;
//     face fluxes (upwind or van Leer-limited advection; central diffusion in the Itô form
//     ∂(D W)/∂x of eq. 5), so interior fluxes cancel and weight is conserved to rounding.
//     Stability (and positivity) limit per step, checked and reported:
//       dt <= 1 / max_i Σ_k [ c (v⁺_{k,i+½} + v⁻_{k,i-½}) / h + 2 D_kk,i / h² ],
//     c = 1 for upwind + forward Euler, c = 2 for van Leer + Heun (SSP-RK2).
//  3. compare_continuum_with_rw: sources = bulk particles' weights at their depths, march
//     to the base, and compare the base profile with the RW's (total-variation distance).
// Reading: the solver uses the diagonal of D (cross-diffusion d_12 of eq. 6 is estimated
// and returned, but not transported); see docs/random-walk.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/analysis/gravity_frame.hpp"
#include "grainline/analysis/random_walk.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

template <int D>
using LateralMatrix = Eigen::Matrix<double, D - 1, D - 1>;

/// A regular grid of lateral cells (size `cell`) by depth layers (thickness `layer`);
/// depth is measured down from the height `top`.
template <int D>
struct ContinuumGrid {
  static constexpr int L = D - 1;  // lateral dimensions
  Lateral<D> origin = Lateral<D>::Zero();  // lower corner of lateral cell 0
  double cell = 1;
  std::array<int, L> cells{};
  double top = 0;
  double layer = 1;
  int layers = 0;

  std::size_t lateral_cells() const {
    std::size_t n = 1;
    for (int k = 0; k < L; ++k) n *= static_cast<std::size_t>(cells[k]);
    return n;
  }
  std::size_t stride(int k) const {
    std::size_t s = 1;
    for (int j = 0; j < k; ++j) s *= static_cast<std::size_t>(cells[j]);
    return s;
  }
  int coord(std::size_t idx, int k) const {
    return static_cast<int>((idx / stride(k)) % static_cast<std::size_t>(cells[k]));
  }
  /// Lateral cell of a point (clamped into the grid).
  std::size_t lateral_index(const Lateral<D>& u) const {
    std::size_t idx = 0;
    for (int k = 0; k < L; ++k) {
      const int c = std::clamp(static_cast<int>(std::floor((u[k] - origin[k]) / cell)), 0, cells[k] - 1);
      idx += static_cast<std::size_t>(c) * stride(k);
    }
    return idx;
  }
  /// Calls f(cell, fraction) for the linear (cloud-in-cell) share of a point among the
  /// 2^(D-1) nearest cell centres: keeps the point's first moment exactly (clamped at the
  /// grid's edges, where the share goes to the edge cell).
  template <class F>
  void deposit(const Lateral<D>& u, F&& f) const {
    std::array<int, L> c0{};
    std::array<double, L> frac{};
    for (int k = 0; k < L; ++k) {
      const double x = (u[k] - origin[k]) / cell - 0.5;  // in units of cells, from centre 0
      const double fl = std::floor(x);
      c0[k] = static_cast<int>(fl);
      frac[k] = x - fl;
    }
    for (int corner = 0; corner < (1 << L); ++corner) {
      std::size_t idx = 0;
      double share = 1;
      for (int k = 0; k < L; ++k) {
        const bool up = (corner >> k) & 1;
        share *= up ? frac[k] : 1 - frac[k];
        const int c = std::clamp(c0[k] + (up ? 1 : 0), 0, cells[k] - 1);
        idx += static_cast<std::size_t>(c) * stride(k);
      }
      if (share > 0) f(idx, share);
    }
  }
  Lateral<D> centre(std::size_t idx) const {
    Lateral<D> c;
    for (int k = 0; k < L; ++k) c[k] = origin[k] + (coord(idx, k) + 0.5) * cell;
    return c;
  }
  int layer_index(double depth) const {
    return std::clamp(static_cast<int>(std::floor(depth / layer)), 0, layers - 1);
  }
  void validate() const {
    require(cell > 0 && layer > 0 && layers > 0, "ContinuumGrid: cell and layer must be > 0 and layers >= 1");
    for (int k = 0; k < L; ++k) require(cells[k] >= 1, "ContinuumGrid: every lateral axis needs >= 1 cell");
  }
  bool operator==(const ContinuumGrid& o) const {
    return origin == o.origin && cell == o.cell && cells == o.cells && top == o.top &&
           layer == o.layer && layers == o.layers;
  }
};

/// Grid covering a network: lateral bounding box of all particles plus `margin` cells on
/// each side; depth 0 at the highest bulk particle centre, layers down to the lowest
/// particle. Use one grid for all realizations of an ensemble (pass a common top/extent).
template <int D>
ContinuumGrid<D> continuum_grid_for(const ContactNetwork<D>& net, double cell, double layer,
                                    int margin = 3) {
  require(net.size() > 0, "continuum_grid_for: empty network");
  require(cell > 0 && layer > 0 && margin >= 0, "continuum_grid_for: cell and layer must be > 0");
  const GravityFrame<D> f(net.gravity_direction);
  Lateral<D> lo = Lateral<D>::Constant(HUGE_VAL), hi = Lateral<D>::Constant(-HUGE_VAL);
  double top = -HUGE_VAL, bottom = HUGE_VAL;
  for (std::size_t i = 0; i < net.size(); ++i) {
    const Lateral<D> u = f.lateral(net.position[i]);
    lo = lo.cwiseMin(u);
    hi = hi.cwiseMax(u);
    const double h = f.height(net.position[i]);
    if (net.role[i] == Role::bulk) top = std::max(top, h);
    bottom = std::min(bottom, h);
  }
  require(top > -HUGE_VAL, "continuum_grid_for: the network has no bulk particle");
  ContinuumGrid<D> g;
  g.cell = cell;
  g.layer = layer;
  g.top = top;
  for (int k = 0; k < D - 1; ++k) {
    g.origin[k] = lo[k] - margin * cell;
    g.cells[k] = static_cast<int>(std::floor((hi[k] - g.origin[k]) / cell)) + 1 + margin;
  }
  g.layers = static_cast<int>(std::floor((top - bottom) / layer)) + 1;
  return g;
}

/// Drift v and diffusion D per cell, flat index layer * lateral_cells() + lateral cell.
template <int D>
struct DriftDiffusionField {
  ContinuumGrid<D> grid;
  std::vector<Lateral<D>> drift;
  std::vector<LateralMatrix<D>> diffusion;
  std::vector<std::uint32_t> samples;  // particles behind each cell's estimate (0: filled in)

  static DriftDiffusionField uniform(const ContinuumGrid<D>& grid, const Lateral<D>& v,
                                     const LateralMatrix<D>& d) {
    grid.validate();
    DriftDiffusionField f;
    f.grid = grid;
    const std::size_t n = grid.lateral_cells() * static_cast<std::size_t>(grid.layers);
    f.drift.assign(n, v);
    f.diffusion.assign(n, d);
    f.samples.assign(n, 0);
    return f;
  }
  std::size_t index(int layer, std::size_t lateral) const {
    return static_cast<std::size_t>(layer) * grid.lateral_cells() + lateral;
  }
};

/// Moments of the downward steps per cell, mergeable across realizations.
template <int D>
class TransitionStatistics {
 public:
  explicit TransitionStatistics(const ContinuumGrid<D>& grid) : grid_(grid) {
    grid_.validate();
    cells_.assign(grid_.lateral_cells() * static_cast<std::size_t>(grid_.layers), Moments{});
  }

  /// Adds one realization: every bulk particle with downward steps, in the cell of its
  /// centre, with its steps' displacements weighted by their probabilities.
  void add(const ContactNetwork<D>& net, const DownwardGraph<D>& g) {
    require(g.particles() == net.size(), "TransitionStatistics::add: graph and network differ");
    const GravityFrame<D> f(net.gravity_direction);
    for (std::size_t i = 0; i < net.size(); ++i) {
      const auto steps = g.steps(i);
      if (g.absorbing(i) || steps.empty()) continue;
      const double depth = grid_.top - f.height(net.position[i]);
      Moments& m = cells_[static_cast<std::size_t>(grid_.layer_index(depth)) * grid_.lateral_cells() +
                          grid_.lateral_index(f.lateral(net.position[i]))];
      const auto disp = g.displacements(i);
      ++m.n;
      for (std::size_t k = 0; k < steps.size(); ++k) {
        const double p = steps[k].probability;
        const double tz = disp[k].dot(net.gravity_direction);
        const Lateral<D> xi = f.lateral(disp[k]);
        m.sz += p * tz;
        m.szz += p * tz * tz;
        m.sl += p * xi;
        m.slz += p * tz * xi;
        m.sll += p * xi * xi.transpose();
      }
    }
  }
  void merge(const TransitionStatistics& o) {
    require(o.grid_ == grid_, "TransitionStatistics::merge: the grids differ");
    for (std::size_t c = 0; c < cells_.size(); ++c) cells_[c] += o.cells_[c];
  }

  /// v and D per cell. Cells without particles (or without depth progress) take the
  /// pooled moments of their depth layer, or of the whole grid if the layer is empty.
  DriftDiffusionField<D> field() const {
    DriftDiffusionField<D> out;
    out.grid = grid_;
    const std::size_t nl = grid_.lateral_cells();
    out.drift.resize(cells_.size());
    out.diffusion.resize(cells_.size());
    out.samples.resize(cells_.size());
    Moments all;
    for (const auto& m : cells_) all += m;
    require(all.usable(), "TransitionStatistics: no particle with a downward step was added");
    for (int l = 0; l < grid_.layers; ++l) {
      Moments layer;
      for (std::size_t c = 0; c < nl; ++c) layer += cells_[static_cast<std::size_t>(l) * nl + c];
      const Moments& fallback = layer.usable() ? layer : all;
      for (std::size_t c = 0; c < nl; ++c) {
        const std::size_t k = static_cast<std::size_t>(l) * nl + c;
        const Moments& m = cells_[k].usable() ? cells_[k] : fallback;
        out.samples[k] = cells_[k].usable() ? cells_[k].n : 0;
        out.drift[k] = m.sl / m.sz;
        const Lateral<D>& v = out.drift[k];
        out.diffusion[k] = 0.5 * (m.sll - v * m.slz.transpose() - m.slz * v.transpose() +
                                  m.szz * v * v.transpose()) / m.sz;
        // E[(ξ - vτ)²] >= 0, but a cell whose steps are all ξ = vτ gives 0 +- rounding.
        for (int a = 0; a < D - 1; ++a) out.diffusion[k](a, a) = std::max(out.diffusion[k](a, a), 0.0);
      }
    }
    return out;
  }
  const ContinuumGrid<D>& grid() const { return grid_; }

 private:
  struct Moments {
    std::uint32_t n = 0;
    double sz = 0, szz = 0;
    Lateral<D> sl = Lateral<D>::Zero(), slz = Lateral<D>::Zero();
    LateralMatrix<D> sll = LateralMatrix<D>::Zero();
    Moments& operator+=(const Moments& o) {
      n += o.n;
      sz += o.sz;
      szz += o.szz;
      sl += o.sl;
      slz += o.slz;
      sll += o.sll;
      return *this;
    }
    bool usable() const { return n > 0 && sz > 0; }
  };
  ContinuumGrid<D> grid_;
  std::vector<Moments> cells_;
};

enum class Advection {
  upwind,    // first order; positive for c = 1
  van_leer,  // MUSCL with the van Leer limiter + Heun: second order where smooth
};
enum class LateralEdge {
  reflecting,  // no flux through the grid's lateral edges
  absorbing,   // walls: outflow into a zero-weight ghost cell, tallied as edge load
};

struct DriftDiffusionOptions {
  Advection advection = Advection::van_leer;
  LateralEdge edges = LateralEdge::reflecting;
  /// Fraction of the stability limit used per step; must be in (0, 1].
  double courant = 0.9;
};

template <int D>
struct PointSource {
  Lateral<D> position = Lateral<D>::Zero();  // lateral
  double depth = 0;
  double weight = 0;
};

template <int D>
struct DriftDiffusionSolution {
  ContinuumGrid<D> grid;
  std::vector<double> base;  // weight per lateral cell at end_depth, N
  double end_depth = 0;
  double source_weight = 0;   // everything injected
  double edge_outflow = 0;    // through the lateral edges (absorbing edges only)
  std::vector<double> edge_outflow_by_layer;
  double min_value = 0;       // most negative cell weight met (0 if positivity held)
  std::size_t steps = 0;      // depth steps taken
  double max_step_ratio = 0;  // max dt / dt_limit over steps (<= courant <= 1)

  double balance() const {
    double s = 0;
    for (double w : base) s += w;
    return source_weight - s - edge_outflow;
  }
};

namespace detail {

// Flux-form right-hand side dW/dt for one depth layer's coefficients; returns the outflow
// rate through the edges. `slope` is scratch (van Leer slopes, one axis at a time).
template <int D>
double drift_diffusion_rhs(const DriftDiffusionField<D>& f, int layer, const std::vector<double>& w,
                           std::vector<double>& rhs, std::vector<double>& slope,
                           const DriftDiffusionOptions& o) {
  const auto& g = f.grid;
  const std::size_t n = g.lateral_cells();
  const std::size_t base = static_cast<std::size_t>(layer) * n;
  const double h = g.cell;
  std::fill(rhs.begin(), rhs.end(), 0.0);
  double out = 0;
  for (int k = 0; k < D - 1; ++k) {
    const std::size_t s = g.stride(k);
    const int nk = g.cells[k];
    if (o.advection == Advection::van_leer)
      for (std::size_t i = 0; i < n; ++i) {
        const int c = g.coord(i, k);
        if (c == 0 || c == nk - 1) {
          slope[i] = 0;
          continue;
        }
        const double a = w[i] - w[i - s], b = w[i + s] - w[i];
        slope[i] = a * b > 0 ? 2 * a * b / (a + b) : 0.0;
      }
    for (std::size_t i = 0; i < n; ++i) {
      const int c = g.coord(i, k);
      const double vi = f.drift[base + i][k], di = f.diffusion[base + i](k, k);
      if (c + 1 < nk) {
        const std::size_t j = i + s;
        const double vf = 0.5 * (vi + f.drift[base + j][k]);
        double wf;
        if (o.advection == Advection::upwind) wf = vf > 0 ? w[i] : w[j];
        else wf = vf > 0 ? w[i] + 0.5 * slope[i] : w[j] - 0.5 * slope[j];
        const double flux = vf * wf - (f.diffusion[base + j](k, k) * w[j] - di * w[i]) / h;
        rhs[i] -= flux / h;
        rhs[j] += flux / h;
      }
      if (o.edges == LateralEdge::absorbing) {
        // Ghost cells of weight 0 beyond the edges; only outflow.
        double leave = 0;
        if (c == 0) leave += std::max(-vi, 0.0) * w[i] + di * w[i] / h;
        if (c == nk - 1) leave += std::max(vi, 0.0) * w[i] + di * w[i] / h;
        rhs[i] -= leave / h;
        out += leave / h;
      }
    }
  }
  return out;
}

// The positivity / stability limit on the depth step for one layer.
template <int D>
double drift_diffusion_dt_limit(const DriftDiffusionField<D>& f, int layer, const DriftDiffusionOptions& o) {
  const auto& g = f.grid;
  const std::size_t n = g.lateral_cells();
  const std::size_t base = static_cast<std::size_t>(layer) * n;
  const double h = g.cell, c_adv = o.advection == Advection::upwind ? 1.0 : 2.0;
  double rate = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double r = 0;
    for (int k = 0; k < D - 1; ++k) {
      const std::size_t s = g.stride(k);
      const int c = g.coord(i, k), nk = g.cells[k];
      const double vi = f.drift[base + i][k];
      // Outflow velocity through the right and left faces.
      double right = 0, left = 0;
      if (c + 1 < nk) right = std::max(0.5 * (vi + f.drift[base + i + s][k]), 0.0);
      else if (o.edges == LateralEdge::absorbing) right = std::max(vi, 0.0);
      if (c > 0) left = std::max(-0.5 * (vi + f.drift[base + i - s][k]), 0.0);
      else if (o.edges == LateralEdge::absorbing) left = std::max(-vi, 0.0);
      r += c_adv * (right + left) / h + 2 * f.diffusion[base + i](k, k) / (h * h);
    }
    rate = std::max(rate, r);
  }
  return rate > 0 ? 1.0 / rate : HUGE_VAL;
}

}  // namespace detail

/// Marches eq. (5) from depth 0 to `end_depth` on the field's grid. Each source is added
/// at the step nearest its depth (sources deeper than end_depth at the end), shared among
/// the nearest cell centres by linear (cloud-in-cell) weights, which keeps its lateral
/// first moment exact. Layers below the grid use the deepest layer's coefficients.
template <int D>
DriftDiffusionSolution<D> solve_drift_diffusion(const DriftDiffusionField<D>& f,
                                                std::type_identity_t<std::span<const PointSource<D>>> sources,
                                                double end_depth, const DriftDiffusionOptions& o = {}) {
  const auto& g = f.grid;
  g.validate();
  const std::size_t n = g.lateral_cells();
  require(f.drift.size() == n * static_cast<std::size_t>(g.layers) && f.diffusion.size() == f.drift.size(),
          "solve_drift_diffusion: the field's arrays do not match its grid");
  require(o.courant > 0 && o.courant <= 1, "DriftDiffusionOptions::courant must be in (0, 1] "
          "(the scheme is positive and stable only up to its limit), got ", o.courant);
  require(std::isfinite(end_depth) && end_depth >= 0, "solve_drift_diffusion: end_depth must be >= 0");
  for (std::size_t c = 0; c < f.diffusion.size(); ++c)
    for (int k = 0; k < D - 1; ++k)
      require(f.diffusion[c](k, k) >= 0 && std::isfinite(f.diffusion[c](k, k)) && std::isfinite(f.drift[c][k]),
              "solve_drift_diffusion: cell ", c, " has a negative or non-finite coefficient");

  DriftDiffusionSolution<D> sol;
  sol.grid = g;
  sol.end_depth = end_depth;
  sol.edge_outflow_by_layer.assign(static_cast<std::size_t>(g.layers), 0.0);
  std::vector<PointSource<D>> src(sources.begin(), sources.end());
  std::stable_sort(src.begin(), src.end(), [](const auto& a, const auto& b) { return a.depth < b.depth; });
  std::vector<double> w(n, 0.0), w1(n), r0(n), r1(n), slope(n, 0.0);
  std::size_t next = 0;
  auto inject_until = [&](double depth) {
    for (; next < src.size() && src[next].depth < depth; ++next) {
      const double wt = src[next].weight;
      g.deposit(src[next].position, [&](std::size_t c, double share) { w[c] += share * wt; });
      sol.source_weight += wt;
    }
  };
  double t = 0;
  // Layer by layer (an explicit index, so rounding at layer boundaries cannot stall the
  // march); layers below the grid use the deepest one, up to end_depth.
  for (int l = 0; t < end_depth; ++l) {
    const int layer = std::min(l, g.layers - 1);
    const double layer_end = l + 1 < g.layers ? std::min(end_depth, (l + 1) * g.layer) : end_depth;
    const double span = layer_end - t;
    if (span <= 0) continue;
    const double limit = detail::drift_diffusion_dt_limit(f, layer, o);
    const double steps = std::max(1.0, std::ceil(span / (o.courant * limit)));
    const double dt = span / steps;
    sol.max_step_ratio = std::max(sol.max_step_ratio, dt / limit);
    for (std::size_t s = 0; s < static_cast<std::size_t>(steps); ++s) {
      const double t0 = t + static_cast<double>(s) * dt;
      inject_until(t0 + 0.5 * dt);
      double out;
      const double o0 = detail::drift_diffusion_rhs(f, layer, w, r0, slope, o);
      if (o.advection == Advection::upwind) {
        for (std::size_t i = 0; i < n; ++i) w[i] += dt * r0[i];
        out = dt * o0;
      } else {  // Heun (SSP-RK2): a convex combination of two forward-Euler steps
        for (std::size_t i = 0; i < n; ++i) w1[i] = w[i] + dt * r0[i];
        const double o1 = detail::drift_diffusion_rhs(f, layer, w1, r1, slope, o);
        for (std::size_t i = 0; i < n; ++i) w[i] = 0.5 * (w[i] + w1[i] + dt * r1[i]);
        out = 0.5 * dt * (o0 + o1);
      }
      sol.edge_outflow += out;
      sol.edge_outflow_by_layer[static_cast<std::size_t>(layer)] += out;
      for (double x : w) sol.min_value = std::min(sol.min_value, x);
      ++sol.steps;
    }
    t = layer_end;
  }
  inject_until(HUGE_VAL);
  sol.base = std::move(w);
  return sol;
}

template <int D>
struct ContinuumOptions {
  double cell = k_paper_diameter;   // lateral cell
  double layer = k_paper_diameter;  // depth layer of the coefficient field
  int margin = 3;                   // extra cells beyond the packing on each side
  DriftDiffusionOptions solver{};
  Role base = Role::base;
  /// Both base profiles are box-averaged over 2 s + 1 cells per axis before the distance
  /// is taken: the paper's 7 d_p running average (Supp. Note 2 §4.1) for s = 3 and
  /// cell = d_p. Without it the distance mostly measures how irregularly base particles
  /// sit in cells.
  int smoothing = 3;
};

/// Box average over 2 s + 1 cells along each lateral axis (truncated at the grid's edges).
template <int D>
std::vector<double> box_smooth(const ContinuumGrid<D>& g, std::vector<double> w, int s) {
  std::vector<double> tmp(w.size());
  for (int k = 0; k < D - 1 && s > 0; ++k) {
    const std::size_t st = g.stride(k);
    for (std::size_t i = 0; i < w.size(); ++i) {
      const int c = g.coord(i, k);
      double sum = 0;
      for (int j = std::max(0, c - s); j <= std::min(g.cells[k] - 1, c + s); ++j)
        sum += w[i - static_cast<std::size_t>(c) * st + static_cast<std::size_t>(j) * st];
      tmp[i] = sum / (2 * s + 1);
    }
    w.swap(tmp);
  }
  return w;
}

template <int D>
struct ContinuumComparison {
  DriftDiffusionField<D> field;
  DriftDiffusionSolution<D> solution;
  std::vector<double> rw_base;  // RW loads on base particles on the lateral grid (cloud in cell), N
  /// Total-variation distance ½ Σ |p - q| between the two base profiles, each normalised
  /// to unit sum and box-averaged (ContinuumOptions::smoothing): 0 identical, 1 disjoint.
  double distance = 0;
  double distance_unsmoothed = 0;  // the same on the raw cells
  /// Weight-weighted lateral mean and variance of each normalised base profile.
  Lateral<D> mean_continuum, mean_rw;
  double variance_continuum = 0, variance_rw = 0;
};

/// The continuum limit of one network, compared with its RW (exact or MC) base loads:
/// estimate v, D on a grid over the network, march the bulk particles' weights down to the
/// mean depth of the base particles' centres, and compare base profiles.
template <int D>
ContinuumComparison<D> compare_continuum_with_rw(const ContactNetwork<D>& net,
                                                 const DownwardGraph<D>& g,
                                                 const RandomWalkResult& rw,
                                                 const ContinuumOptions<D>& o = {}) {
  require(rw.boundary_load.size() == net.size(), "compare_continuum_with_rw: RW result is for another network");
  const ContinuumGrid<D> grid = continuum_grid_for(net, o.cell, o.layer, o.margin);
  TransitionStatistics<D> stats(grid);
  stats.add(net, g);
  ContinuumComparison<D> cmp;
  cmp.field = stats.field();
  const GravityFrame<D> f(net.gravity_direction);
  std::vector<PointSource<D>> sources;
  double base_depth = 0;
  std::size_t nbase = 0;
  cmp.rw_base.assign(grid.lateral_cells(), 0.0);
  for (std::size_t i = 0; i < net.size(); ++i) {
    const double depth = grid.top - f.height(net.position[i]);
    if (net.role[i] == Role::bulk) sources.push_back({f.lateral(net.position[i]), depth, net.weight[i]});
    if (net.role[i] == o.base) {
      base_depth += depth;
      ++nbase;
      // Same cloud-in-cell share as the continuum's sources, so the first moments compare.
      const double load = rw.boundary_load[i];
      grid.deposit(f.lateral(net.position[i]), [&](std::size_t c, double share) { cmp.rw_base[c] += share * load; });
    }
  }
  require(nbase > 0, "compare_continuum_with_rw: the network has no particle with role ", to_string(o.base));
  cmp.solution = solve_drift_diffusion(cmp.field, sources, base_depth / static_cast<double>(nbase), o.solver);
  double sc = 0, sr = 0;
  for (std::size_t c = 0; c < grid.lateral_cells(); ++c) {
    sc += cmp.solution.base[c];
    sr += cmp.rw_base[c];
  }
  require(sc > 0 && sr > 0, "compare_continuum_with_rw: no weight reached the base");
  auto moments = [&](const std::vector<double>& w, double total, Lateral<D>& mean, double& var) {
    mean.setZero();
    for (std::size_t c = 0; c < w.size(); ++c) mean += w[c] / total * grid.centre(c);
    var = 0;
    for (std::size_t c = 0; c < w.size(); ++c) var += w[c] / total * (grid.centre(c) - mean).squaredNorm();
  };
  moments(cmp.solution.base, sc, cmp.mean_continuum, cmp.variance_continuum);
  moments(cmp.rw_base, sr, cmp.mean_rw, cmp.variance_rw);
  require(o.smoothing >= 0, "ContinuumOptions::smoothing must be >= 0");
  auto tv = [](const std::vector<double>& p, const std::vector<double>& q) {
    double sp = 0, sq = 0, d = 0;
    for (std::size_t c = 0; c < p.size(); ++c) {
      sp += p[c];
      sq += q[c];
    }
    for (std::size_t c = 0; c < p.size(); ++c) d += 0.5 * std::abs(p[c] / sp - q[c] / sq);
    return d;
  };
  cmp.distance_unsmoothed = tv(cmp.solution.base, cmp.rw_base);
  cmp.distance = tv(box_smooth(grid, cmp.solution.base, o.smoothing), box_smooth(grid, cmp.rw_base, o.smoothing));
  return cmp;
}

}  // namespace grainline::analysis
