#pragma once
// Exact nearest-neighbour and radius searches over an object's surface samples (nanoflann kd-tree); internal
// to tipgrasp::grasping (ObjectModel holds one, built with the model).

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

#include "tipgrasp/core/detail/matrix_columns.hpp"

namespace tipgrasp::grasping::detail {

class SurfaceIndex {
 public:
  explicit SurfaceIndex(std::shared_ptr<const Eigen::Matrix3Xd> points)
      : points_(std::move(points)), adaptor_{points_.get()}, tree_(3, adaptor_, Params(10)) {
    tree_.buildIndex();
  }
  SurfaceIndex(const SurfaceIndex&) = delete;
  SurfaceIndex& operator=(const SurfaceIndex&) = delete;

  /// Index of the sample nearest p (ties: any of them). Thread-safe.
  Eigen::Index nearest(const Eigen::Vector3d& p) const {
    std::size_t index = 0;
    double d2 = 0;
    nanoflann::KNNResultSet<double, std::size_t> result(1);
    result.init(&index, &d2);
    tree_.findNeighbors(result, p.data(), nanoflann::SearchParams());
    return static_cast<Eigen::Index>(index);
  }

  /// Indices of the k samples nearest p (fewer if there are fewer), nearest first. Thread-safe.
  std::vector<std::size_t> nearestK(const Eigen::Vector3d& p, std::size_t k) const {
    std::vector<std::size_t> index(k);
    std::vector<double> d2(k);
    nanoflann::KNNResultSet<double, std::size_t> result(k);
    result.init(index.data(), d2.data());
    tree_.findNeighbors(result, p.data(), nanoflann::SearchParams());
    index.resize(result.size());
    return index;
  }

  /// The largest depth(p) over the samples p within `radius` of `center` (0 if none is positive); stops at
  /// the first one above `stop_above`. Thread-safe.
  template <class Depth>
  double deepest(const Eigen::Vector3d& center, double radius, const Depth& depth, double stop_above) const {
    DeepestResult<Depth> result{radius * radius, &depth, points_.get(), stop_above};
    tree_.findNeighbors(result, center.data(), nanoflann::SearchParams());
    return result.deepest;
  }

 private:
  // A nanoflann result set that keeps nothing but the deepest sample's depth.
  template <class Depth>
  struct DeepestResult {
    double radius2;
    const Depth* depth;
    const Eigen::Matrix3Xd* points;
    double stop_above;
    double deepest = 0.0;
    bool full() const { return true; }
    double worstDist() const { return radius2; }
    bool addPoint(double d2, std::size_t index) {
      if (d2 < radius2) deepest = std::max(deepest, (*depth)(points->col(static_cast<Eigen::Index>(index))));
      return deepest <= stop_above;  // false: stop the search
    }
  };
  using Columns = tipgrasp::detail::MatrixColumns<Eigen::Matrix3Xd>;
  using Params = nanoflann::KDTreeSingleIndexAdaptorParams;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Columns>, Columns, 3,
                                                   std::size_t>;
  std::shared_ptr<const Eigen::Matrix3Xd> points_;
  Columns adaptor_;
  Tree tree_;
};

}  // namespace tipgrasp::grasping::detail
