#pragma once
// Particle values -> grid fields (SPEC §6 "Fields"). The shape follows MercuryCG's
// CG<Coordinates, Function, Fields> (research/peers.md §3): the coordinate reduction
// (which axes are resolved, how vectors are projected) and the kernel (Heaviside =
// binning now, a smooth kernel later) are type parameters. On top of MercuryCG, a Field
// keeps ensemble statistics: per cell the count, the sum and the second moments of the
// contributions over all realizations, and the spread of the per-realization cell means.
// Everything is a sum, so fields of realizations run on threads or ranks merge by adding,
// in O(cells) memory whatever the number of particles and realizations.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <span>
#include <vector>

#include "grainline/network/contact_network.hpp"
#include "grainline/core/constants.hpp"
#include "grainline/core/error.hpp"
#include "grainline/core/role.hpp"
#include "grainline/core/vec.hpp"

namespace grainline::analysis {

// ---------------------------------------------------------------------------------------
// Grid

/// A regular grid of G-dimensional cells. Cell (i_0, ..., i_{G-1}) covers
/// [origin + i h, origin + (i + 1) h) along each axis; flat indices run with axis 0
/// fastest. The last axis is "up" for every coordinate reduction below (y in 2D, z in
/// 3D, z of (r, z) and of (x, z)).
template <int G>
struct Grid {
  static constexpr int dim = G;
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();

  Vec<G> origin = Vec<G>::Zero();                    // lower corner of cell 0
  Vec<G> cell = Vec<G>::Constant(k_paper_diameter);  // cell edge lengths (default d_p)
  std::array<int, G> cells{};                        // cells along each axis

  /// The most cells a grid may have: 2^22 = 4 194 304 (2048 x 2048; a 2D vector field
  /// then takes ~0.5 GB). A paper-size pile on d_p cells has ~50 000; a grid over a
  /// packing with one stray grain 1 km away would have ~10^9 and is refused, naming the
  /// extent and the cell size, instead of allocating without bound.
  static constexpr double k_max_cells = 4194304.0;

  /// The smallest grid of cells of size `cell` whose edges sit at anchor + k cell and
  /// which contains every point of the box [lo, hi] (hi included). Anchoring the edges
  /// (e.g. at the pile axis, x = 0) keeps the cells of different realizations aligned.
  static Grid covering(const Vec<G>& lo, const Vec<G>& hi, const Vec<G>& cell,
                       const Vec<G>& anchor = Vec<G>::Zero()) {
    Grid g;
    g.cell = cell;
    double total = 1;
    for (int k = 0; k < G; ++k) {
      require(std::isfinite(lo[k]) && std::isfinite(hi[k]) && lo[k] <= hi[k],
              "Grid::covering: box axis ", k, " is [", lo[k], ", ", hi[k],
              "]; need finite lo <= hi");
      require(std::isfinite(cell[k]) && cell[k] > 0, "Grid::covering: cell size along axis ",
              k, " is ", cell[k], " (must be > 0)");
      g.origin[k] = anchor[k] + std::floor((lo[k] - anchor[k]) / cell[k]) * cell[k];
      const double n = std::floor((hi[k] - g.origin[k]) / cell[k]) + 1;  // hi inside
      require(n < 1e8, "Grid::covering: ", n, " cells along axis ", k,
              " (box ", lo[k], " .. ", hi[k], ", cell ", cell[k], "): cell size too small?");
      total *= n;
      if (total > k_max_cells) {
        std::ostringstream box;
        box.precision(6);
        for (int a = 0; a < G; ++a)
          box << (a ? " x " : "") << "[" << lo[a] << ", " << hi[a] << "]";
        box << " m in cells of";
        for (int a = 0; a < G; ++a) box << (a ? " x " : " ") << cell[a];
        fail("Grid::covering: the extent ", box.str(), " m needs more than ", k_max_cells,
             " cells (Grid::k_max_cells): larger cells, or a packing without stray particles");
      }
      g.cells[k] = static_cast<int>(n);
    }
    g.validate();
    return g;
  }

  void validate() const {
    double total = 1;
    for (int k = 0; k < G; ++k) {
      require(std::isfinite(origin[k]), "Grid: origin along axis ", k, " is not finite");
      require(std::isfinite(cell[k]) && cell[k] > 0, "Grid: cell size along axis ", k, " is ",
              cell[k], " (must be > 0)");
      require(cells[k] > 0, "Grid: ", cells[k], " cells along axis ", k, " (must be > 0)");
      total *= cells[k];
    }
    require(total <= k_max_cells, "Grid: ", total, " cells: more than ", k_max_cells,
            " (Grid::k_max_cells); use larger cells");
  }

  std::size_t size() const {
    std::size_t s = 1;
    for (int k = 0; k < G; ++k) s *= static_cast<std::size_t>(cells[k]);
    return s;
  }

  /// Flat index of the cell that contains p, or npos when p is outside (or not finite).
  std::size_t locate(const Vec<G>& p) const {
    std::size_t flat = 0, stride = 1;
    for (int k = 0; k < G; ++k) {
      const double u = std::floor((p[k] - origin[k]) / cell[k]);
      if (!(u >= 0 && u < cells[k])) return npos;  // also rejects NaN
      flat += static_cast<std::size_t>(u) * stride;
      stride *= static_cast<std::size_t>(cells[k]);
    }
    return flat;
  }

  std::array<int, G> unflatten(std::size_t flat) const {
    std::array<int, G> ijk{};
    for (int k = 0; k < G; ++k) {
      ijk[k] = static_cast<int>(flat % static_cast<std::size_t>(cells[k]));
      flat /= static_cast<std::size_t>(cells[k]);
    }
    return ijk;
  }

  std::size_t flatten(const std::array<int, G>& ijk) const {
    std::size_t flat = 0, stride = 1;
    for (int k = 0; k < G; ++k) {
      flat += static_cast<std::size_t>(ijk[k]) * stride;
      stride *= static_cast<std::size_t>(cells[k]);
    }
    return flat;
  }

  Vec<G> center(std::size_t flat) const {
    const auto ijk = unflatten(flat);
    Vec<G> c;
    for (int k = 0; k < G; ++k) c[k] = origin[k] + (ijk[k] + 0.5) * cell[k];
    return c;
  }

  Vec<G> upper() const {
    Vec<G> u;
    for (int k = 0; k < G; ++k) u[k] = origin[k] + cells[k] * cell[k];
    return u;
  }

  bool operator==(const Grid& o) const {
    return origin == o.origin && cell == o.cell && cells == o.cells;
  }
};

// ---------------------------------------------------------------------------------------
// Coordinate reductions: space (D) -> grid (dim) for points, and the projection of vectors.

/// All axes resolved: 2D (x, y) cells, 3D (x, y, z) cells; vectors unchanged.
template <int D>
struct Cartesian {
  static constexpr int space_dim = D;
  static constexpr int dim = D;
  std::array<const char*, D> axis_names() const {
    if constexpr (D == 2) return {"x", "y"};
    else return {"x", "y", "z"};
  }
  Vec<D> point(const Vec<D>& x) const { return x; }
  Vec<D> project(const Vec<D>&, const Vec<D>& v) const { return v; }
  bool operator==(const Cartesian&) const { return true; }
  template <class Ar>
  void archive(Ar&) {}  // nothing to keep
};

/// 3D piles (SPEC §6): (r, z) cells about a vertical axis through `origin`; a vector v at
/// x is projected on the local (e_r, e_z): (v . e_r, v . e_z). On the axis itself (r = 0)
/// e_r is undefined and the radial component is taken as 0.
struct Axisymmetric {
  static constexpr int space_dim = 3;
  static constexpr int dim = 2;
  std::array<const char*, 2> axis_names() const { return {"r", "z"}; }
  Vec3 origin = Vec3::Zero();  // a point of the axis (the pile centre on the base)
  Vec3 axis = Vec3::UnitZ();   // unit vector along the axis, pointing up

  void validate() const {
    require(all_finite<3>(origin), "Axisymmetric: origin is not finite");
    require(std::abs(axis.norm() - 1.0) < 1e-9, "Axisymmetric: axis must be a unit vector");
  }
  Vec2 point(const Vec3& x) const {
    const Vec3 d = x - origin;
    const double z = d.dot(axis);
    return Vec2((d - z * axis).norm(), z);
  }
  Vec2 project(const Vec3& x, const Vec3& v) const {
    const Vec3 d = x - origin;
    const Vec3 radial = d - d.dot(axis) * axis;
    const double r = radial.norm();
    return Vec2(r > 0 ? v.dot(radial) / r : 0.0, v.dot(axis));
  }
  bool operator==(const Axisymmetric& o) const { return origin == o.origin && axis == o.axis; }
  template <class Ar>
  void archive(Ar& ar) {
    ar("origin", origin);
    ar("axis", axis);
  }
};

/// 3D silos (SPEC §6): (x, z) cells averaged over the depth y (or over any one axis):
/// the grid axes are the two remaining axes in increasing order, vectors lose the
/// averaged component.
struct DepthAveraged {
  static constexpr int space_dim = 3;
  static constexpr int dim = 2;
  int averaged_axis = 1;  // 0 = x, 1 = y (default), 2 = z

  void validate() const {
    require(averaged_axis >= 0 && averaged_axis < 3, "DepthAveraged: averaged_axis is ",
            averaged_axis, " (must be 0, 1 or 2)");
    require(averaged_axis != 2, "DepthAveraged: averaging over z leaves no vertical axis; "
            "the field's last axis must be up");
  }
  std::array<const char*, 2> axis_names() const {
    return averaged_axis == 0 ? std::array<const char*, 2>{"y", "z"}
                              : std::array<const char*, 2>{"x", "z"};
  }
  Vec2 point(const Vec3& x) const { return keep(x); }
  Vec2 project(const Vec3&, const Vec3& v) const { return keep(v); }
  bool operator==(const DepthAveraged& o) const { return averaged_axis == o.averaged_axis; }
  template <class Ar>
  void archive(Ar& ar) {
    ar("averaged_axis", averaged_axis);
  }

 private:
  Vec2 keep(const Vec3& v) const {
    return averaged_axis == 0 ? Vec2(v[1], v[2]) : Vec2(v[0], v[2]);
  }
};

// ---------------------------------------------------------------------------------------
// Kernels: how one contribution at a (reduced) point spreads over cells.

/// Binning (MercuryCG's Heaviside): the whole contribution goes to the cell containing the
/// point, with weight 1. A smooth kernel (Lucy, Gauss) would call f for every cell within
/// its cutoff with weights summing to 1; the Field's statistics are already weighted.
struct Heaviside {
  /// Calls f(cell, weight) for every cell the contribution at p reaches. Returns false
  /// (and calls nothing) when p lies outside the grid.
  template <int G, class F>
  bool spread(const Grid<G>& grid, const Vec<G>& p, F&& f) const {
    const std::size_t c = grid.locate(p);
    if (c == Grid<G>::npos) return false;
    f(c, 1.0);
    return true;
  }
  bool operator==(const Heaviside&) const { return true; }
};

// ---------------------------------------------------------------------------------------
// Per-cell sums and the statistics made from them

/// The sums a cell keeps (all exact to merge: merging adds them).
template <int V>
struct CellSums {
  std::uint64_t count = 0;          // contributions, over all realizations
  double weight = 0;                // sum of kernel weights w (= count for Heaviside)
  double weight_sq = 0;             // sum of w^2 (effective sample size W^2 / sum w^2)
  Vec<V> sum = Vec<V>::Zero();      // sum of w v
  Vec<V> sum_sq = Vec<V>::Zero();   // sum of w v_k^2, per component
  std::uint64_t realizations = 0;   // closed realizations with data in this cell
  Vec<V> real_sum = Vec<V>::Zero();     // sum over those realizations of the cell mean
  Vec<V> real_sum_sq = Vec<V>::Zero();  // ... of its square, per component
};

/// What a cell says (NaN where it cannot say it).
template <int V>
struct CellStats {
  std::uint64_t count = 0;  // contributions (particles over all realizations)
  double weight = 0;        // sum of kernel weights (= count for Heaviside)
  Vec<V> mean;              // sum w v / sum w: "sum over particles and realizations, then
                            // divide by counts" (SPEC §6); NaN when empty
  Vec<V> variance;          // unbiased variance of the contributions (NaN when n_eff <= 1)
  Vec<V> std_error;         // sqrt(variance / n_eff): treats contributions as independent
  std::uint64_t realizations = 0;  // realizations with data in this cell
  Vec<V> realization_std_error;    // sd of the per-realization means / sqrt(realizations),
                                   // the honest error bar of an ensemble mean (NaN < 2)
};

/// A field on a grid: the sums of values of type Vec<V> (V = Coords::dim for vector
/// fields, 1 for scalar fields) contributed at points of space_dim-dimensional space.
///
/// Realizations: add() contributes to the *open* realization; end_realization() closes it
/// (the per-cell means of that realization then enter the realization statistics). The
/// pooled statistics (count, mean, variance) include the open realization at all times.
template <class Coords, int V = Coords::dim, class Kernel = Heaviside>
class Field {
 public:
  static constexpr int dim = Coords::dim;
  static constexpr int space_dim = Coords::space_dim;
  static constexpr int value_dim = V;
  using coords_type = Coords;
  using kernel_type = Kernel;
  using Value = Vec<V>;

  explicit Field(Grid<dim> grid, Coords coords = {}, Kernel kernel = {})
      : grid_(std::move(grid)), coords_(std::move(coords)), kernel_(std::move(kernel)) {
    static_assert(V >= 1 && V <= 3, "Field: value dimension must be 1, 2 or 3");
    grid_.validate();
    if constexpr (requires { coords_.validate(); }) coords_.validate();
    cells_.resize(grid_.size());
    open_weight_.assign(grid_.size(), 0.0);
    open_sum_.assign(grid_.size(), Value::Zero());
    open_cells_.reserve(64);
  }

  /// A vector contribution v at position x (both in space); v is projected by the
  /// coordinate reduction.
  void add(const Vec<space_dim>& x, const Vec<space_dim>& v)
    requires(V == dim)
  {
    add_reduced(coords_.point(x), coords_.project(x, v));
  }
  /// A scalar contribution s at position x.
  void add(const Vec<space_dim>& x, double s)
    requires(V == 1)
  {
    add_reduced(coords_.point(x), Vec<1>::Constant(s));
  }
  /// A contribution at an already reduced point p (grid coordinates).
  void add_reduced(const Vec<dim>& p, const Value& value) {
    require(value.allFinite(), "Field::add: a contribution has a non-finite value");
    ++added_;
    const bool inside = kernel_.spread(grid_, p, [&](std::size_t c, double w) {
      auto& s = cells_[c];
      ++s.count;
      s.weight += w;
      s.weight_sq += w * w;
      s.sum += w * value;
      s.sum_sq += w * value.cwiseAbs2();
      if (open_weight_[c] == 0) open_cells_.push_back(c);
      open_weight_[c] += w;
      open_sum_[c] += w * value;
    });
    if (!inside) ++outside_;
  }

  /// Closes the open realization: each cell it reached adds its realization mean to the
  /// realization statistics. Cost O(cells reached), not O(cells).
  void end_realization() {
    for (std::size_t c : open_cells_) {
      if (open_weight_[c] > 0) {
        const Value m = open_sum_[c] / open_weight_[c];
        auto& s = cells_[c];
        ++s.realizations;
        s.real_sum += m;
        s.real_sum_sq += m.cwiseAbs2();
      }
      open_weight_[c] = 0;
      open_sum_[c].setZero();
    }
    open_cells_.clear();
    ++realizations_;
  }
  bool realization_open() const { return !open_cells_.empty(); }

  /// Adds another field's sums (another realization set, thread, rank): afterwards this
  /// field is the field of the union. Counts add exactly; floating sums add, so they equal
  /// the union's to round-off (exactly when the values are exactly representable sums).
  void merge(const Field& o) {
    require(grid_ == o.grid_, "Field::merge: the fields have different grids");
    require(coords_ == o.coords_, "Field::merge: the fields use different coordinates");
    require(kernel_ == o.kernel_, "Field::merge: the fields use different kernels");
    require(!realization_open() && !o.realization_open(),
            "Field::merge: a field has an open realization; call end_realization() on "
            "both fields before merging");
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      auto& s = cells_[c];
      const auto& t = o.cells_[c];
      s.count += t.count;
      s.weight += t.weight;
      s.weight_sq += t.weight_sq;
      s.sum += t.sum;
      s.sum_sq += t.sum_sq;
      s.realizations += t.realizations;
      s.real_sum += t.real_sum;
      s.real_sum_sq += t.real_sum_sq;
    }
    added_ += o.added_;
    outside_ += o.outside_;
    realizations_ += o.realizations_;
  }

  const Grid<dim>& grid() const { return grid_; }
  const Coords& coords() const { return coords_; }
  const Kernel& kernel() const { return kernel_; }
  std::size_t size() const { return cells_.size(); }
  const CellSums<V>& sums(std::size_t c) const { return cells_.at(c); }
  std::uint64_t count(std::size_t c) const { return cells_.at(c).count; }
  /// Mean of the contributions in cell c (NaN when empty).
  Value mean(std::size_t c) const {
    const auto& s = cells_.at(c);
    return s.weight > 0 ? Value(s.sum / s.weight) : nan_value();
  }
  CellStats<V> stats(std::size_t c) const {
    const auto& s = cells_.at(c);
    CellStats<V> out;
    out.count = s.count;
    out.weight = s.weight;
    out.realizations = s.realizations;
    out.mean = mean(c);
    out.variance = out.std_error = out.realization_std_error = nan_value();
    if (s.weight > 0 && s.weight_sq > 0) {
      const double n_eff = s.weight * s.weight / s.weight_sq;
      if (n_eff > 1) {
        const Value biased = (s.sum_sq / s.weight - out.mean.cwiseAbs2()).cwiseMax(0.0);
        out.variance = biased * (n_eff / (n_eff - 1));
        out.std_error = (out.variance / n_eff).cwiseSqrt();
      }
    }
    if (s.realizations >= 2) {
      const double k = static_cast<double>(s.realizations);
      const Value m = s.real_sum / k;
      const Value var = ((s.real_sum_sq / k - m.cwiseAbs2()).cwiseMax(0.0)) * (k / (k - 1));
      out.realization_std_error = (var / k).cwiseSqrt();
    }
    return out;
  }

  /// Saves or loads the field through named records (io/archive.hpp): grid, coordinates,
  /// counters, and the sums of the cells that hold data (a pile fills a fraction of its
  /// grid). Loading replaces the whole field; the values come back bit for bit, so
  /// merging loaded fields gives the same bits as merging the originals.
  template <class Ar>
  void archive(Ar& ar) {
    require(!realization_open(), "Field::archive: the field has an open realization; call end_realization() first");
    Vec<dim> origin = grid_.origin, cell = grid_.cell;
    std::array<int, dim> cells = grid_.cells;
    Coords coords = coords_;
    std::uint64_t added = added_, outside = outside_, realizations = realizations_;
    std::vector<std::uint64_t> index, count, real;
    std::vector<double> weight, weight_sq;
    std::vector<Value> sum, sum_sq, real_sum, real_sum_sq;
    if constexpr (!Ar::loading) {
      for (std::size_t c = 0; c < cells_.size(); ++c) {
        const auto& s = cells_[c];
        if (s.count == 0) continue;  // an empty cell holds zero sums: nothing to keep
        index.push_back(c);
        count.push_back(s.count);
        weight.push_back(s.weight);
        weight_sq.push_back(s.weight_sq);
        sum.push_back(s.sum);
        sum_sq.push_back(s.sum_sq);
        real.push_back(s.realizations);
        real_sum.push_back(s.real_sum);
        real_sum_sq.push_back(s.real_sum_sq);
      }
    }
    ar("grid.origin", origin);
    ar("grid.cell", cell);
    ar("grid.cells", cells);
    ar.nested("coords", coords);
    ar("added", added);
    ar("outside", outside);
    ar("realizations", realizations);
    ar("cells.index", index);
    ar("cells.count", count);
    ar("cells.weight", weight);
    ar("cells.weight_sq", weight_sq);
    ar("cells.sum", sum);
    ar("cells.sum_sq", sum_sq);
    ar("cells.realizations", real);
    ar("cells.real_sum", real_sum);
    ar("cells.real_sum_sq", real_sum_sq);
    if constexpr (Ar::loading) {
      Grid<dim> g;
      g.origin = origin;
      g.cell = cell;
      g.cells = cells;
      Field f(g, coords, kernel_);  // validates the grid and the coordinates
      const std::size_t n = index.size();
      require(count.size() == n && weight.size() == n && weight_sq.size() == n && sum.size() == n &&
                  sum_sq.size() == n && real.size() == n && real_sum.size() == n && real_sum_sq.size() == n,
              "Field::archive: the cell records have different lengths (a damaged file?)");
      for (std::size_t j = 0; j < n; ++j) {
        require(index[j] < f.cells_.size() && (j == 0 || index[j] > index[j - 1]),
                "Field::archive: cell index ", index[j], " is outside the grid or out of order");
        auto& s = f.cells_[index[j]];
        s.count = count[j];
        s.weight = weight[j];
        s.weight_sq = weight_sq[j];
        s.sum = sum[j];
        s.sum_sq = sum_sq[j];
        s.realizations = real[j];
        s.real_sum = real_sum[j];
        s.real_sum_sq = real_sum_sq[j];
      }
      f.added_ = added;
      f.outside_ = outside;
      f.realizations_ = realizations;
      *this = std::move(f);
    }
  }

  std::uint64_t added() const { return added_; }      // contributions offered
  std::uint64_t outside() const { return outside_; }  // ... whose point lay outside the grid
  std::uint64_t realizations() const { return realizations_; }  // closed realizations

 private:
  static Value nan_value() { return Value::Constant(std::numeric_limits<double>::quiet_NaN()); }

  Grid<dim> grid_;
  Coords coords_;
  Kernel kernel_;
  std::vector<CellSums<V>> cells_;
  // The open realization: per-cell weight and sum, and the cells it reached.
  std::vector<double> open_weight_;
  std::vector<Value> open_sum_;
  std::vector<std::size_t> open_cells_;
  std::uint64_t added_ = 0, outside_ = 0, realizations_ = 0;
};

template <class Coords, class Kernel = Heaviside>
using VectorField = Field<Coords, Coords::dim, Kernel>;
template <class Coords, class Kernel = Heaviside>
using ScalarField = Field<Coords, 1, Kernel>;

// ---------------------------------------------------------------------------------------
// Binning one packing

/// Which particles of a network a binning takes.
struct ParticleSelection {
  std::optional<Role> role = Role::bulk;  // only this role (nullopt: every particle)
  bool accepts(Role r) const { return !role || *role == r; }
};

namespace detail {
// One realization: values[i] of every selected particle i binned at its position.
template <class FieldT, int D, class V>
std::size_t bin_per_particle(FieldT& field, const ContactNetwork<D>& net, std::span<const V> values,
                             ParticleSelection select, const char* what) {
  require(values.size() == net.size(), what, ": ", values.size(), " values for ", net.size(),
          " particles; pass one per particle, indexed like net.position");
  std::size_t n = 0;
  for (std::size_t i = 0; i < net.size(); ++i) {
    if (!select.accepts(net.role[i])) continue;
    field.add(net.position[i], values[i]);
    ++n;
  }
  field.end_realization();
  return n;
}
}  // namespace detail

/// Bins one realization: the vector values[i] of every selected particle i at its
/// position, then closes the realization. Returns the number of particles binned.
template <class FieldT, int D>
std::size_t bin_vectors(FieldT& field, const ContactNetwork<D>& net,
                        std::span<const Vec<D>> values, ParticleSelection select = {}) {
  static_assert(FieldT::space_dim == D && FieldT::value_dim == FieldT::dim,
                "bin_vectors: a vector field over the network's dimension is needed");
  return detail::bin_per_particle(field, net, values, select, "bin_vectors");
}

/// Bins one realization of a scalar per particle (e.g. the layering order), then closes it.
template <class FieldT, int D>
std::size_t bin_scalars(FieldT& field, const ContactNetwork<D>& net,
                        std::span<const double> values, ParticleSelection select = {}) {
  static_assert(FieldT::space_dim == D && FieldT::value_dim == 1,
                "bin_scalars: a scalar field over the network's dimension is needed");
  return detail::bin_per_particle(field, net, values, select, "bin_scalars");
}

/// A grid of `cell`-sized cells (default d_p) covering the reduced points of every
/// particle of a network, its edges anchored at the reduced origin.
template <class Coords, int D>
Grid<Coords::dim> grid_covering(const Coords& coords, const ContactNetwork<D>& net,
                                double cell = k_paper_diameter) {
  static_assert(Coords::space_dim == D, "grid_covering: coordinates of another dimension");
  require(net.size() > 0, "grid_covering: the network has no particles");
  constexpr int G = Coords::dim;
  Vec<G> lo = Vec<G>::Constant(std::numeric_limits<double>::infinity());
  Vec<G> hi = -lo;
  for (std::size_t i = 0; i < net.size(); ++i) {
    const Vec<G> p = coords.point(net.position[i]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return Grid<G>::covering(lo, hi, Vec<G>::Constant(cell));
}

}  // namespace grainline::analysis
