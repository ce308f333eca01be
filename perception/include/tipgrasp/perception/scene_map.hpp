#pragma once
/// The scene map: an OctoMap of what the camera saw (table and objects; free space by ray casting from the
/// camera), and the obstacles a grasp on one object must avoid (everything but that object, plus the table as
/// a half-space).

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>

#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/perception/segmentation.hpp"

namespace octomap {
class OcTree;
}

namespace tipgrasp::perception {

struct SceneMapOptions {
  /// Voxel size, metres.
  double resolution = 0.01;
  /// Rays longer than this are not inserted (metres).
  double max_range = 4.0;
};

class SceneMap {
 public:
  /// Builds from a segmentation: the table inliers and every cluster, ray-cast from the camera origin.
  SceneMap(const SegmentationResult& segmentation, const SceneMapOptions& options = {});
  ~SceneMap();
  SceneMap(SceneMap&&) noexcept;

  const octomap::OcTree& octree() const { return *tree_; }
  std::size_t occupiedVoxels() const;
  double resolution() const;
  /// Writes the map as an OctoMap binary file (.bt), viewable with octovis.
  void save(const std::filesystem::path& file) const;

  /// Obstacles for grasping cluster `object_index` of the segmentation: the occupied voxels farther than one
  /// voxel from that cluster, and the table half-space, expressed in the object frame given X_CO.
  grasping::SceneObstacles obstaclesFor(std::size_t object_index, const Pose& X_CO) const;

 private:
  std::unique_ptr<octomap::OcTree> tree_;
  std::optional<TablePlane> table_C_;
  /// Occupied voxel centres (camera frame) and who occupies each: −2 table only, −1 nothing segmented,
  /// k ≥ 0 cluster k.
  Eigen::Matrix3Xd voxel_centres_C_;
  std::vector<int> voxel_owner_;
  /// Per cluster, the voxels within one voxel of its points (excluded from its own obstacles).
  std::vector<std::vector<char>> near_cluster_;
};

}  // namespace tipgrasp::perception
