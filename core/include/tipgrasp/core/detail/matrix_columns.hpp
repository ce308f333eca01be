#pragma once
// The columns of an Eigen matrix as a nanoflann dataset (the adaptor interface nanoflann's kd-trees take;
// this header does not include nanoflann). Internal to tipgrasp's modules: the kd-tree heuristic's codes, an
// object's surface samples and perception's point clouds.

#include <Eigen/Core>
#include <cstddef>

namespace tipgrasp::detail {

template <class Matrix>
struct MatrixColumns {
  const Matrix* m;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(m->cols()); }
  typename Matrix::Scalar kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*m)(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;  // nanoflann computes it
  }
};

}  // namespace tipgrasp::detail
