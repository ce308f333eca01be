#pragma once
/// SceneObstacles: what a hand grasping one object must not touch — voxels of the rest of the scene (an
/// FCL OcTree over an OctoMap) and the table as a solid half-space — given in the scene's own frame S (a
/// camera frame, where the voxel grid is axis-aligned) and placed in the object frame by X_OS.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
}

namespace tipgrasp::grasping {

/// The solid side of a plane: points p with n·p + d ≤ 0 (n unit, pointing out of the solid).
struct SolidHalfSpace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
};

/// Immutable; penetration() is const and thread-safe.
class SceneObstacles {
 public:
  /// `voxel_centres_S`: occupied voxel centres (frame S, metres) of size `voxel_size`, each snapped to the
  /// octree cell [k·s, (k+1)·s)³ of S that contains it (give cell centres to keep them exact); `table_S`: the
  /// table's solid half-space in S, if any; `X_OS`: frame S in the object frame. Throws InvalidArgument for a
  /// non-positive voxel size, non-finite centres or a zero normal.
  SceneObstacles(const Eigen::Matrix3Xd& voxel_centres_S, double voxel_size,
                 const std::optional<SolidHalfSpace>& table_S, const Pose& X_OS = Pose::Identity());

  bool empty() const { return !octree_ && !halfspace_; }
  std::size_t numVoxels() const { return num_voxels_; }
  double voxelSize() const { return voxel_size_; }
  /// The table's half-space in S, and carried into the object frame.
  const std::optional<SolidHalfSpace>& tableInSceneFrame() const { return table_; }
  std::optional<SolidHalfSpace> tableInObjectFrame() const;
  const Pose& X_OS() const { return X_OS_; }

  /// Deepest penetration of `shape` placed at X_O_shape (object frame) into any obstacle, metres (0 if apart;
  /// a touch counts as 1e-12). For the half-space it is the exact depth of the shape's lowest point below the
  /// plane.
  double penetration(const fcl::CollisionGeometry<double>& shape, const Pose& X_O_shape) const;

  /// {"voxels", "voxel_size_m", "table": {"normal", "d"} (object frame) or null}
  Json describe() const;

 private:
  std::shared_ptr<fcl::CollisionGeometry<double>> octree_, halfspace_;
  std::size_t num_voxels_ = 0;
  double voxel_size_ = 0.0;
  std::optional<SolidHalfSpace> table_;
  Pose X_OS_ = Pose::Identity(), X_SO_ = Pose::Identity();
};

/// The scene of one object alone on a table whose top is the plane z = 0 of W (the cell's table, a
/// recording's support plane), in the frame of the object at X_WO: the table's half-space, no voxels.
std::shared_ptr<const SceneObstacles> tableOnlyScene(const Pose& X_WO);

}  // namespace tipgrasp::grasping
