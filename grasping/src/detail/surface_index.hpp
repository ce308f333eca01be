#pragma once
// Exact nearest-neighbour search over an object's surface samples (nanoflann kd-tree); internal to
// tipgrasp::grasping (ObjectModel holds one, built with the model).

#include <Eigen/Core>
#include <memory>
#include <nanoflann.hpp>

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

 private:
  using Columns = tipgrasp::detail::MatrixColumns<Eigen::Matrix3Xd>;
  using Params = nanoflann::KDTreeSingleIndexAdaptorParams;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Columns>, Columns, 3,
                                                   std::size_t>;
  std::shared_ptr<const Eigen::Matrix3Xd> points_;
  Columns adaptor_;
  Tree tree_;
};

}  // namespace tipgrasp::grasping::detail
