#include "tipgrasp/grasping/scene_obstacles.hpp"

#include <fcl/fcl.h>
#include <octomap/octomap.h>

#include <algorithm>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {

SceneObstacles::SceneObstacles(const Eigen::Matrix3Xd& centres, double voxel_size,
                               const std::optional<SolidHalfSpace>& table, const Pose& X_OS)
    : voxel_size_(voxel_size), table_(table), X_OS_(X_OS), X_SO_(X_OS.inverse()) {
  const std::string where = "SceneObstacles";
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw InvalidArgument(
        describeMismatch(where, "a positive voxel size (metres)", std::to_string(voxel_size)));
  if (!centres.allFinite())
    throw InvalidArgument(describeMismatch(where, "finite voxel centres", "NaN or inf among them"));
  if (centres.cols() > 0) {
    auto tree = std::make_shared<octomap::OcTree>(voxel_size);
    for (Eigen::Index i = 0; i < centres.cols(); ++i)
      tree->updateNode(octomap::point3d(static_cast<float>(centres(0, i)), static_cast<float>(centres(1, i)),
                                        static_cast<float>(centres(2, i))),
                       true);
    tree->updateInnerOccupancy();
    num_voxels_ = static_cast<std::size_t>(centres.cols());
    octree_ = std::make_shared<fcl::OcTreed>(tree);
  }
  if (table_) {
    const double len = table_->normal.norm();
    if (!(len > 1e-12) || !table_->normal.allFinite() || !std::isfinite(table_->d))
      throw InvalidArgument(
          describeMismatch(where, "a finite table plane with a non-zero normal", "a zero or NaN one"));
    table_->normal /= len;
    table_->d /= len;
    // FCL's Halfspace(n, d) is the solid n·p ≤ d; ours is n·p + d ≤ 0.
    halfspace_ = std::make_shared<fcl::Halfspaced>(table_->normal, -table_->d);
  }
}

std::optional<SolidHalfSpace> SceneObstacles::tableInObjectFrame() const {
  if (!table_) return std::nullopt;
  // n_S·p_S + d ≤ 0 with p_S = X_SO p_O: normal R_OS n_S, offset n_S·t_SO + d.
  SolidHalfSpace h;
  h.normal = X_OS_.linear() * table_->normal;
  h.d = table_->normal.dot(X_SO_.translation()) + table_->d;
  return h;
}

double SceneObstacles::penetration(const fcl::CollisionGeometry<double>& shape, const Pose& X_O_shape) const {
  const Pose X_OS = X_SO_ * X_O_shape;  // the shape in the scene frame
  double depth = 0.0;
  fcl::CollisionRequestd request(16, true);
  if (octree_) {
    fcl::CollisionResultd result;
    if (fcl::collide(&shape, X_OS, octree_.get(), Pose::Identity(), request, result) > 0) {
      depth = 1e-12;
      for (std::size_t i = 0; i < result.numContacts(); ++i)
        depth = std::max(depth, result.getContact(i).penetration_depth);
    }
  }
  if (halfspace_) {
    fcl::CollisionResultd result;
    if (fcl::collide(&shape, X_OS, halfspace_.get(), Pose::Identity(), request, result) > 0) {
      depth = std::max(depth, 1e-12);
      for (std::size_t i = 0; i < result.numContacts(); ++i)
        depth = std::max(depth, result.getContact(i).penetration_depth);
    }
  }
  return depth;
}

Json SceneObstacles::describe() const {
  Json table = nullptr;
  if (const auto t = tableInObjectFrame()) table = Json{{"normal", toJson(t->normal)}, {"d", t->d}};
  return Json{{"voxels", num_voxels_}, {"voxel_size_m", voxel_size_}, {"table", table}};
}

std::shared_ptr<const SceneObstacles> tableOnlyScene(const Pose& X_WO) {
  return std::make_shared<const SceneObstacles>(
      Eigen::Matrix3Xd(3, 0), 0.01, SolidHalfSpace{Eigen::Vector3d::UnitZ(), 0.0}, X_WO.inverse());
}

}  // namespace tipgrasp::grasping
