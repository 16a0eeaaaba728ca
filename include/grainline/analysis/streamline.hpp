#pragma once
// Streamlines of an averaged field (SPEC §6 "Streamlines"): lines tangent to the field's
// normalised mean direction, dx/ds = u(x)/|u(x)| with s the arc length, seeded along the
// top of the packing and traced down (along R) until they leave the data. Contact lines,
// force lines, random-walk lines and displacement streamlines are all this.
//
// u(x) is interpolated from the cell means (bilinear in 2D, trilinear in 3D) and then
// normalised [reading: interpolate the mean vectors, not their directions, so that a cell
// with a weak, noisy mean weighs less]. The integrator is Euler, RK2 (midpoint) or RK4,
// with a fixed step or adaptive by step doubling.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "grainline/analysis/field.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

/// Why a line stopped.
enum class StopReason : std::uint8_t {
  left_grid = 0,   // the next point would lie outside the grid (left the data)
  empty_cell = 1,  // ... in a cell with fewer than min_count contributions
  zero_field = 2,  // ... where |u| <= min_magnitude
  reversal = 3,    // the direction turns by more than max_turn within the smallest step: a
                   // sink, or a line running into an opposing field
  max_length = 4,  // the line reached max_length
  max_steps = 5,   // the line took max_steps steps (a safety stop, e.g. closed loops)
};
inline constexpr std::size_t k_stop_reasons = 6;

inline constexpr std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::left_grid: return "left_grid";
    case StopReason::empty_cell: return "empty_cell";
    case StopReason::zero_field: return "zero_field";
    case StopReason::reversal: return "reversal";
    case StopReason::max_length: return "max_length";
    case StopReason::max_steps: return "max_steps";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------
// Sampling a field at any point

enum class SampleStatus : std::uint8_t { ok, outside, empty };

template <int G>
struct FieldSample {
  SampleStatus status = SampleStatus::ok;
  Vec<G> value = Vec<G>::Zero();
};

/// Multilinear interpolation of cell means at cell centres. A point is `outside` when it
/// is not in the grid, `empty` when its cell has fewer than min_count contributions;
/// otherwise the value is the multilinear interpolation over the 2^G surrounding cell
/// centres, the weights renormalised over those that are valid (in the grid and not
/// empty) so that the data's edges are not pulled towards zero. A linear field is
/// reproduced exactly wherever all 2^G neighbours are valid.
template <int G>
class GridSampler {
 public:
  /// From a vector field whose grid dimension is G.
  template <class FieldT>
    requires(FieldT::dim == G && FieldT::value_dim == G)
  explicit GridSampler(const FieldT& field, std::uint64_t min_count = 1)
      : grid_(field.grid()), mean_(field.size()), valid_(field.size()) {
    require(min_count >= 1, "GridSampler: min_count must be >= 1");
    for (std::size_t c = 0; c < field.size(); ++c) {
      valid_[c] = field.count(c) >= min_count;
      mean_[c] = valid_[c] ? field.mean(c) : Vec<G>::Zero();
    }
  }
  /// From values given per cell (analytic fields, other sources); valid[c] != 0 marks data.
  GridSampler(Grid<G> grid, std::vector<Vec<G>> values, std::vector<std::uint8_t> valid)
      : grid_(std::move(grid)), mean_(std::move(values)), valid_(std::move(valid)) {
    grid_.validate();
    require(mean_.size() == grid_.size() && valid_.size() == grid_.size(),
            "GridSampler: ", mean_.size(), " values and ", valid_.size(), " flags for ",
            grid_.size(), " cells");
    for (std::size_t c = 0; c < mean_.size(); ++c)
      require(!valid_[c] || all_finite<G>(mean_[c]), "GridSampler: cell ", c,
              " is marked valid but its value is not finite");
  }

  FieldSample<G> operator()(const Vec<G>& x) const {
    FieldSample<G> out;
    const std::size_t home = grid_.locate(x);
    if (home == Grid<G>::npos) {
      out.status = SampleStatus::outside;
      return out;
    }
    if (!valid_[home]) {
      out.status = SampleStatus::empty;
      return out;
    }
    std::array<int, G> lo;
    std::array<double, G> t;
    for (int k = 0; k < G; ++k) {
      const double u = (x[k] - grid_.origin[k]) / grid_.cell[k] - 0.5;
      const double f = std::floor(u);
      lo[k] = static_cast<int>(f);
      t[k] = u - f;
    }
    double wsum = 0;
    for (int corner = 0; corner < (1 << G); ++corner) {
      std::array<int, G> ijk;
      double w = 1;
      bool inside = true;
      for (int k = 0; k < G; ++k) {
        const int up = (corner >> k) & 1;
        ijk[k] = lo[k] + up;
        w *= up ? t[k] : 1 - t[k];
        inside = inside && ijk[k] >= 0 && ijk[k] < grid_.cells[k];
      }
      if (!inside || w == 0) continue;
      const std::size_t c = grid_.flatten(ijk);
      if (!valid_[c]) continue;
      out.value += w * mean_[c];
      wsum += w;
    }
    // The home cell is one of the corners, valid, with weight >= 2^-G: wsum > 0.
    out.value /= wsum;
    return out;
  }

  /// The natural length of this data: the smallest cell edge.
  double length_scale() const { return grid_.cell.minCoeff(); }
  const Grid<G>& grid() const { return grid_; }
  bool valid(std::size_t c) const { return valid_.at(c) != 0; }
  const Vec<G>& value(std::size_t c) const { return mean_.at(c); }

 private:
  Grid<G> grid_;
  std::vector<Vec<G>> mean_;
  std::vector<std::uint8_t> valid_;
};

// ---------------------------------------------------------------------------------------
// Tracing

enum class Scheme : std::uint8_t { euler, rk2, rk4 };

/// Convergence order of a scheme (global error ~ h^order).
inline constexpr int order(Scheme s) {
  return s == Scheme::euler ? 1 : s == Scheme::rk2 ? 2 : 4;
}
inline constexpr std::string_view to_string(Scheme s) {
  return s == Scheme::euler ? "euler" : s == Scheme::rk2 ? "rk2" : "rk4";
}

struct TraceOptions {
  Scheme scheme = Scheme::rk4;
  /// Step length (arc length, field units). 0: a fifth of the sampler's length_scale().
  double step = 0;
  /// Adaptive steps by step doubling: one step h against two steps h/2; the estimated
  /// local error |x_{h/2,h/2} - x_h| / (2^p - 1) must not exceed `tolerance`.
  bool adaptive = false;
  double tolerance = 0;  // 0: 1e-4 x length scale (or x step when there is none)
  double min_step = 0;   // 0: step / 1024. Lines stop within about this of the data's edge
  double max_step = 0;   // adaptive only. 0: 4 x step
  double max_length = std::numeric_limits<double>::infinity();
  std::size_t max_steps = 100000;
  double min_magnitude = 0;    // |u| <= this is a zero field (displacements: 0.01 d_p)
  double max_turn = k_pi / 2;  // rad per step: larger turns are a reversal
  bool along = true;           // true: along u (down, for R); false: against it
};

template <int G>
struct Streamline {
  std::vector<Vec<G>> points;  // seed first
  StopReason reason = StopReason::max_steps;
  double length = 0;              // arc length traced
  std::size_t steps = 0;          // accepted steps
  std::size_t rejected = 0;       // steps retried smaller (error, edge of data, turn)
  std::size_t evaluations = 0;    // field samples taken
};

template <int G>
struct StreamlineSet {
  std::vector<Streamline<G>> lines;
  std::array<std::size_t, k_stop_reasons> stopped{};  // lines per StopReason
  std::size_t count(StopReason r) const { return stopped[static_cast<std::size_t>(r)]; }
};

namespace detail {

template <class Sampler>
double sampler_length_scale(const Sampler& s) {
  if constexpr (requires { s.length_scale(); }) return s.length_scale();
  else return 0.0;
}

// A direction evaluation: the unit direction at x, or why there is none.
template <int G>
struct Direction {
  bool ok = false;
  StopReason reason = StopReason::left_grid;
  Vec<G> d = Vec<G>::Zero();
};

}  // namespace detail

/// Traces lines on one sampler (kept by reference: it must outlive the tracer) with one
/// set of options. Reusing a tracer for many lines reuses its scratch buffer: each line
/// gets an exactly sized vector of points, and long lines do not each grow a fresh buffer
/// through the allocator's large-block (mmap) sizes, which costs page faults per line.
template <int G, class Sampler>
class StreamlineTracer {
 public:
  using Dir = detail::Direction<G>;

  StreamlineTracer(const Sampler& sampler, const TraceOptions& opt = {}) : s_(sampler), o_(opt) {
    const double scale = detail::sampler_length_scale(s_);
    h0_ = o_.step > 0 ? o_.step : 0.2 * scale;
    require(std::isfinite(h0_) && h0_ > 0,
            "trace_streamline: TraceOptions::step must be > 0 (the sampler has no "
            "length_scale() to take a default from)");
    h_min_ = o_.min_step > 0 ? o_.min_step : h0_ / 1024;
    h_max_ = o_.max_step > 0 ? o_.max_step : 4 * h0_;
    tol_ = o_.tolerance > 0 ? o_.tolerance : 1e-4 * (scale > 0 ? scale : h0_);
    require(h_min_ <= h0_ && h0_ <= h_max_, "trace_streamline: need min_step <= step <= "
            "max_step (got ", h_min_, ", ", h0_, ", ", h_max_, ")");
    require(o_.max_length > 0, "trace_streamline: max_length must be > 0");
    require(o_.min_magnitude >= 0, "trace_streamline: min_magnitude must be >= 0");
    require(o_.max_turn > 0 && o_.max_turn <= k_pi, "trace_streamline: max_turn must be in "
            "(0, pi]");
    cos_turn_ = std::cos(o_.max_turn);
    p_ = order(o_.scheme);
  }

  Streamline<G> trace(const Vec<G>& seed) { return trace(seed, o_.max_length); }

  /// Traces one line with its own length limit (e.g. one revolution of a circle).
  Streamline<G> trace(const Vec<G>& seed, double max_length) {
    require(max_length > 0, "trace_streamline: max_length must be > 0");
    Streamline<G> line;
    evals_ = 0;
    points_.clear();
    points_.push_back(seed);
    auto finish = [&] {
      line.points.assign(points_.begin(), points_.end());
      line.evaluations = evals_;
    };
    Dir d0 = direction(seed);
    if (!d0.ok) {
      line.reason = d0.reason;
      finish();
      return line;
    }
    Vec<G> x = seed;
    double h = h0_;
    auto accept = [&](const Attempt& a, double ht) {
      x = a.xn;
      d0 = a.dn;
      line.length += ht;
      ++line.steps;
      points_.push_back(x);
    };
    for (;;) {
      if (line.steps >= o_.max_steps) {
        line.reason = StopReason::max_steps;
        break;
      }
      const double remaining = max_length - line.length;
      // Reached, up to the round-off of summing the steps (no sliver step of 1e-16).
      if (!(remaining > 1e-9 * h0_)) {
        line.reason = StopReason::max_length;
        break;
      }
      double ht = std::min(h, remaining);  // the last step lands exactly on max_length
      bool stopped = false;
      for (;;) {
        const Attempt a = attempt(x, d0, ht);
        const bool coarse = a.ok && !a.turned && o_.adaptive && a.err > tol_;
        if (a.ok && !a.turned && !coarse) {
          accept(a, ht);
          if (o_.adaptive) h = std::clamp(ht * growth(a.err), h_min_, h_max_);
          break;
        }
        if (ht > h_min_) {  // retry smaller: the trouble may lie just beyond this step
          ++line.rejected;
          ht = std::max(h_min_, coarse ? ht * growth(a.err) : ht / 2);
          continue;
        }
        if (coarse) {  // the smallest step is still too coarse: take it, there is no better
          accept(a, ht);
          h = h_min_;
          break;
        }
        line.reason = a.turned ? StopReason::reversal : a.why;
        stopped = true;
        break;
      }
      if (stopped) break;
    }
    finish();
    return line;
  }

 private:
  // One try of a step: the new point and its direction, or why not. `turned`: the
  // direction at a stage or at the new point differs from the one at x by more than
  // max_turn, i.e. the step does not resolve the field (a sink, a cusp).
  struct Attempt {
    bool ok = true;
    bool turned = false;
    StopReason why = StopReason::left_grid;
    double err = 0;
    Vec<G> xn = Vec<G>::Zero();
    Dir dn;
  };

  Attempt attempt(const Vec<G>& x, const Dir& d0, double h) {
    Attempt a;
    if (o_.adaptive) doubled_step(x, d0, h, a);
    else step(x, d0, h, a.xn, a);
    if (a.ok && !a.turned) {
      a.dn = direction(a.xn);
      if (!a.dn.ok) {
        a.ok = false;
        a.why = a.dn.reason;
      } else if (d0.d.dot(a.dn.d) < cos_turn_) {
        a.turned = true;
      }
    }
    return a;
  }

  // Step-size factor from an error estimate (the usual safety factor 0.9, within [0.2, 2]).
  double growth(double err) const {
    if (!(err > 0)) return 2.0;
    return std::clamp(0.9 * std::pow(tol_ / err, 1.0 / (p_ + 1)), 0.2, 2.0);
  }

  Dir direction(const Vec<G>& x) {
    ++evals_;
    Dir out;
    const FieldSample<G> s = s_(x);
    if (s.status == SampleStatus::outside) {
      out.reason = StopReason::left_grid;
      return out;
    }
    if (s.status == SampleStatus::empty) {
      out.reason = StopReason::empty_cell;
      return out;
    }
    const double m = s.value.norm();
    if (!(m > o_.min_magnitude) || !std::isfinite(m)) {
      out.reason = StopReason::zero_field;
      return out;
    }
    out.ok = true;
    out.d = (o_.along ? 1.0 : -1.0) * s.value / m;
    return out;
  }

  // A stage direction, checked: false (and `a` says why) when there is none or it turned.
  bool stage(const Vec<G>& p, const Vec<G>& k1, Dir& k, Attempt& a) {
    k = direction(p);
    if (!k.ok) {
      a.ok = false;
      a.why = k.reason;
      return false;
    }
    if (k1.dot(k.d) < cos_turn_) {
      a.turned = true;
      return false;
    }
    return true;
  }

  // One step of the scheme from x (direction there: d0) of length h.
  void step(const Vec<G>& x, const Dir& d0, double h, Vec<G>& xn, Attempt& a) {
    const Vec<G>& k1 = d0.d;
    if (o_.scheme == Scheme::euler) {
      xn = x + h * k1;
      return;
    }
    Dir k2, k3, k4;
    if (!stage(x + 0.5 * h * k1, k1, k2, a)) return;
    if (o_.scheme == Scheme::rk2) {
      xn = x + h * k2.d;
      return;
    }
    if (!stage(x + 0.5 * h * k2.d, k1, k3, a)) return;
    if (!stage(x + h * k3.d, k1, k4, a)) return;
    xn = x + (h / 6) * (k1 + 2 * k2.d + 2 * k3.d + k4.d);
  }

  // Step doubling: the result of two half steps, with Richardson's estimate of the local
  // error of the full step, |x_half,half - x_full| / (2^p - 1).
  void doubled_step(const Vec<G>& x, const Dir& d0, double h, Attempt& a) {
    Vec<G> full, mid;
    step(x, d0, h, full, a);
    if (!a.ok || a.turned) return;
    step(x, d0, h / 2, mid, a);
    if (!a.ok || a.turned) return;
    Dir dm;
    if (!stage(mid, d0.d, dm, a)) return;
    step(mid, dm, h / 2, a.xn, a);
    if (!a.ok || a.turned) return;
    a.err = (a.xn - full).norm() / ((1 << p_) - 1);
  }

  const Sampler& s_;
  TraceOptions o_;
  double h0_ = 0, h_min_ = 0, h_max_ = 0, tol_ = 0, cos_turn_ = 0;
  int p_ = 4;
  std::size_t evals_ = 0;
  std::vector<Vec<G>> points_;  // scratch, reused from line to line
};

/// Traces one line from `seed`. A sampler is any callable FieldSample<G>(const Vec<G>&)
/// (GridSampler, or an analytic field in a test); one with length_scale() gives the
/// default step.
template <int G, class Sampler>
Streamline<G> trace_streamline(const Sampler& sampler, const Vec<G>& seed,
                               const TraceOptions& opt = {}) {
  StreamlineTracer<G, Sampler> tracer(sampler, opt);
  return tracer.trace(seed);
}

/// Traces one line per seed, and counts why they stopped.
template <int G, class Sampler>
StreamlineSet<G> trace_streamlines(const Sampler& sampler, std::span<const Vec<G>> seeds,
                                   const TraceOptions& opt = {}) {
  StreamlineTracer<G, Sampler> tracer(sampler, opt);
  StreamlineSet<G> out;
  out.lines.reserve(seeds.size());
  for (const auto& s : seeds) {
    out.lines.push_back(tracer.trace(s));
    ++out.stopped[static_cast<std::size_t>(out.lines.back().reason)];
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Seeds

/// One seed per column of cells (every `stride`-th column along each horizontal axis):
/// the centre of the column's highest valid cell, i.e. along the top of the packing. The
/// last grid axis is up. Columns without a valid cell give no seed.
template <int G>
std::vector<Vec<G>> seeds_along_top(const GridSampler<G>& sampler, int stride = 1) {
  require(stride >= 1, "seeds_along_top: stride must be >= 1");
  const auto& g = sampler.grid();
  std::vector<Vec<G>> seeds;
  std::array<int, G> ijk{};
  const int ny = g.cells[G - 1];
  // Walk the columns: all index combinations of the first G-1 axes, stepping by stride.
  for (;;) {
    for (int j = ny - 1; j >= 0; --j) {
      ijk[G - 1] = j;
      const std::size_t c = g.flatten(ijk);
      if (sampler.valid(c)) {
        seeds.push_back(g.center(c));
        break;
      }
    }
    int k = 0;
    for (; k < G - 1; ++k) {
      ijk[k] += stride;
      if (ijk[k] < g.cells[k]) break;
      ijk[k] = 0;
    }
    if (k == G - 1) break;
  }
  return seeds;
}

/// One seed per `stride`-th cell along each axis (starting stride/2 in), at the centre of
/// each valid cell whose value is at least `min_magnitude` long: seeds wherever the field is
/// drawn, not only along the top. (A pile's surface flow runs along the surface, so lines
/// seeded at the top stay there and the moving interior shows none; Supp. Note 4's frames
/// show the whole flow.)
template <int G>
std::vector<Vec<G>> seeds_on_lattice(const GridSampler<G>& sampler, int stride, double min_magnitude = 0) {
  require(stride >= 1, "seeds_on_lattice: stride must be >= 1");
  require(std::isfinite(min_magnitude) && min_magnitude >= 0, "seeds_on_lattice: min_magnitude must be >= 0, got ",
          min_magnitude);
  const auto& g = sampler.grid();
  std::vector<Vec<G>> seeds;
  std::array<int, G> ijk;
  ijk.fill(stride / 2);
  for (bool more = true; more;) {
    bool inside = true;
    for (int k = 0; k < G; ++k) inside = inside && ijk[k] < g.cells[k];
    if (inside) {
      const std::size_t c = g.flatten(ijk);
      if (sampler.valid(c) && sampler.value(c).norm() >= min_magnitude) seeds.push_back(g.center(c));
    }
    // The next lattice point, the first axis fastest.
    more = false;
    for (int k = 0; k < G; ++k) {
      ijk[k] += stride;
      if (ijk[k] < g.cells[k]) {
        more = true;
        break;
      }
      ijk[k] = stride / 2;
    }
  }
  return seeds;
}

/// Seeds `depth` below a given free surface: at each horizontal position q (G-1 values),
/// the point (q, height(q) - depth). For a measured mean surface height (paper Figs 2-3,
/// dashed lines).
template <int G, class Height>
std::vector<Vec<G>> seeds_below_surface(std::span<const Vec<G - 1>> positions, Height&& height,
                                        double depth = 0) {
  std::vector<Vec<G>> seeds;
  seeds.reserve(positions.size());
  for (const auto& q : positions) {
    Vec<G> s;
    s.template head<G - 1>() = q;
    s[G - 1] = height(q) - depth;
    require(all_finite<G>(s), "seeds_below_surface: a seed is not finite");
    seeds.push_back(s);
  }
  return seeds;
}

}  // namespace grainline::analysis
