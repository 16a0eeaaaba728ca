#pragma once
// The one place grainline talks to nanoflann. nanoflann 1.5 changed the result types of
// radiusSearch (std::pair -> ResultItem) and renamed SearchParams; we use only the parts
// both 1.4 (Debian 12) and 1.5+ share: the dataset adaptor, the index constructor, and
// radiusSearchCustomCallback with our own result set and default search parameters.
#include <nanoflann.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "grainline/core/vec.hpp"

namespace grainline::neighbor {

namespace detail {
// nanoflann's dataset concept over a vector of Eigen positions (read-only view).
template <int D>
struct PositionsAdaptor {
  const std::vector<Vec<D>>* points = nullptr;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t idx, std::size_t dim) const { return (*points)[idx][dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

// Result set that forwards every point within the radius to a callback, so no vector of
// results is built and no version-specific result item type is named.
template <class Callback>
struct CallbackResultSet {
  double radius2;
  Callback* callback;
  std::size_t count = 0;
  void init() { count = 0; }
  void clear() { count = 0; }
  std::size_t size() const { return count; }
  bool full() const { return true; }
  double worstDist() const { return radius2; }
  template <class Index>
  bool addPoint(double dist2, Index index) {
    if (dist2 < radius2) {
      ++count;
      (*callback)(static_cast<std::uint32_t>(index), dist2);
    }
    return true;
  }
};
}  // namespace detail

/// k-d tree over a set of positions (kept by reference: the vector must outlive the tree
/// and must not change while the tree is used). Built once, queried many times: for static
/// packings and analysis queries; the moving engine rebuilds it at each neighbour rebuild.
template <int D>
class KdTree {
 public:
  explicit KdTree(const std::vector<Vec<D>>& points, int leaf_size = 10) {
    adaptor_.points = &points;
    index_ = std::make_unique<Index>(D, adaptor_,
                                     nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
    index_->buildIndex();
  }

  /// Calls f(index, squared_distance) for every point strictly within `radius` of q.
  template <class F>
  std::size_t for_each_within(const Vec<D>& q, double radius, F&& f) const {
    if (adaptor_.points->empty()) return 0;
    auto cb = [&](std::uint32_t i, double d2) { f(i, d2); };
    detail::CallbackResultSet<decltype(cb)> rs{radius * radius, &cb};
    return index_->radiusSearchCustomCallback(q.data(), rs);
  }

  std::size_t size() const { return adaptor_.points->size(); }

 private:
  using Metric = nanoflann::L2_Simple_Adaptor<double, detail::PositionsAdaptor<D>>;
  using Index = nanoflann::KDTreeSingleIndexAdaptor<Metric, detail::PositionsAdaptor<D>, D,
                                                    std::uint32_t>;
  detail::PositionsAdaptor<D> adaptor_;
  std::unique_ptr<Index> index_;
};

}  // namespace grainline::neighbor
