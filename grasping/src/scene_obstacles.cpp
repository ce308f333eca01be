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

namespace {

// True if the shape's local box (when it has one) at X lies strictly on the free side of the half-space:
// then the shape cannot touch it. FCL tests a mesh against a half-space triangle by triangle.
bool aboveHalfspace(const fcl::CollisionGeometryd& shape, const Pose& X, const fcl::Halfspaced& h) {
  const auto& box = shape.aabb_local;
  if (!(box.min_.array() <= box.max_.array()).all()) return false;  // no box
  const Eigen::Vector3d c = 0.5 * (box.min_ + box.max_), r = 0.5 * (box.max_ - box.min_);
  const Eigen::Vector3d n_local = X.linear().transpose() * h.n;
  const double lowest = h.n.dot(X * c) - (n_local.cwiseAbs().dot(r));  // min of n·p over the box
  return lowest > h.d;
}

}  // namespace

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
  if (halfspace_ && !aboveHalfspace(shape, X_OS, static_cast<const fcl::Halfspaced&>(*halfspace_))) {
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
