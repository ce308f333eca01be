#pragma once
// Nearest-neighbour search over 3-D points (nanoflann) and point-to-point ICP (Eigen's Umeyama); internal to
// perception. Measured ~5x faster than PCL's IterativeClosestPoint + KdTreeFLANN on the recognizer's
// hypothesis refinement (PCL's per-call setup and FLANN's generic point representation dominate there).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <nanoflann.hpp>

#include "tipgrasp/core/detail/matrix_columns.hpp"

namespace tipgrasp::perception::detail {

class PointKdTree {
 public:
  explicit PointKdTree(Eigen::Matrix3Xf points)
      : data_{std::make_unique<Eigen::Matrix3Xf>(std::move(points))},
        adaptor_{data_.get()},
        tree_(std::make_unique<Tree>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10))) {
    tree_->buildIndex();
  }
  const Eigen::Matrix3Xf& points() const { return *data_; }
  std::size_t size() const { return static_cast<std::size_t>(data_->cols()); }
  /// Index of the nearest point and its squared distance; size() if the tree is empty.
  std::size_t nearest(const Eigen::Vector3f& q, float& d2) const {
    std::size_t idx = size();
    d2 = std::numeric_limits<float>::infinity();
    if (size() == 0) return idx;
    nanoflann::KNNResultSet<float, std::size_t> result(1);
    result.init(&idx, &d2);
    tree_->findNeighbors(result, q.data(), nanoflann::SearchParams());
    return idx;
  }

 private:
  using Columns = tipgrasp::detail::MatrixColumns<Eigen::Matrix3Xf>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Columns>, Columns, 3,
                                                   std::size_t>;
  std::unique_ptr<Eigen::Matrix3Xf> data_;
  Columns adaptor_;
  std::unique_ptr<Tree> tree_;
};

/// Point-to-point ICP: the rigid T (target ← source) minimizing the squared distances of source points to
/// their nearest target points within max_distance, from `T`. Stops after `iterations` or when an update
/// moves less than `tolerance` (Frobenius norm of the change of T: rotation + translation in metres). Too
/// few matches (< 3): T unchanged.
inline Eigen::Matrix4d icpPointToPoint(const Eigen::Matrix3Xf& source, const PointKdTree& target,
                                       Eigen::Matrix4d T, double max_distance, int iterations,
                                       double tolerance = 1e-7) {
  const float max_d2 = static_cast<float>(max_distance * max_distance);
  Eigen::Matrix3Xd src(3, source.cols()), dst(3, source.cols());
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
    const Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < source.cols(); ++i) {
      const Eigen::Vector3f p = R * source.col(i) + t;
      float d2 = 0;
      const std::size_t j = target.nearest(p, d2);
      if (d2 > max_d2) continue;
      src.col(n) = source.col(i).cast<double>();
      dst.col(n) = target.points().col(static_cast<Eigen::Index>(j)).cast<double>();
      ++n;
    }
    if (n < 3) break;
    const Eigen::Matrix4d T_new = Eigen::umeyama(src.leftCols(n), dst.leftCols(n), false);
    if (!T_new.allFinite()) break;
    const double change = (T_new - T).norm();
    T = T_new;
    if (change < tolerance) break;
  }
  return T;
}

}  // namespace tipgrasp::perception::detail
