#include "tipgrasp/perception/scene_map.hpp"

#include <octomap/octomap.h>

#include <fstream>
#include <sstream>
#include <unordered_map>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

struct KeyHash {
  std::size_t operator()(const octomap::OcTreeKey& k) const {
    return (static_cast<std::size_t>(k[0]) << 32) ^ (static_cast<std::size_t>(k[1]) << 16) ^ k[2];
  }
};

octomap::point3d toOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

}  // namespace

SceneMap::SceneMap(const SegmentationResult& seg, const SceneMapOptions& o)
    : tree_(std::make_unique<octomap::OcTree>(o.resolution)), table_C_(seg.table) {
  if (!(o.resolution > 0))
    throw InvalidArgument(describeMismatch("SceneMapOptions.resolution", "a positive voxel size (metres)",
                                           std::to_string(o.resolution)));
  octomap::Pointcloud cloud;
  for (Eigen::Index i = 0; i < seg.table_points_C.cols(); ++i)
    cloud.push_back(toOcto(seg.table_points_C.col(i)));
  for (const auto& c : seg.clusters)
    for (Eigen::Index i = 0; i < c.points_C.cols(); ++i) cloud.push_back(toOcto(c.points_C.col(i)));
  // Ray casting from the camera: free space along each ray, occupied at its end.
  tree_->insertPointCloud(cloud, octomap::point3d(0, 0, 0), o.max_range, /*lazy_eval=*/false,
                          /*discretize=*/true);

  std::unordered_map<octomap::OcTreeKey, int, KeyHash> owner;
  for (Eigen::Index i = 0; i < seg.table_points_C.cols(); ++i)
    owner.emplace(tree_->coordToKey(toOcto(seg.table_points_C.col(i))), -2);
  for (std::size_t k = 0; k < seg.clusters.size(); ++k)
    for (Eigen::Index i = 0; i < seg.clusters[k].points_C.cols(); ++i)
      owner[tree_->coordToKey(toOcto(seg.clusters[k].points_C.col(i)))] = static_cast<int>(k);

  std::vector<Eigen::Vector3d> centres;
  std::vector<octomap::OcTreeKey> keys;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    // Leaves may be pruned into larger cubes; expand them to voxels of the map's resolution.
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / o.resolution)));
    const octomap::point3d c = it.getCoordinate();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int d = 0; d < n; ++d) {
          const Eigen::Vector3d p(c.x() + (a - 0.5 * (n - 1)) * o.resolution,
                                  c.y() + (b - 0.5 * (n - 1)) * o.resolution,
                                  c.z() + (d - 0.5 * (n - 1)) * o.resolution);
          centres.push_back(p);
          keys.push_back(tree_->coordToKey(toOcto(p)));
        }
  }
  voxel_centres_C_.resize(3, static_cast<Eigen::Index>(centres.size()));
  voxel_owner_.assign(centres.size(), -1);
  near_cluster_.assign(seg.clusters.size(), std::vector<char>(centres.size(), 0));
  std::unordered_map<octomap::OcTreeKey, std::size_t, KeyHash> index;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    voxel_centres_C_.col(static_cast<Eigen::Index>(i)) = centres[i];
    index.emplace(keys[i], i);
    if (auto f = owner.find(keys[i]); f != owner.end()) voxel_owner_[i] = f->second;
  }
  // A cluster's own voxels and their 26 neighbours are not obstacles to grasping it.
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (voxel_owner_[i] < 0) continue;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int d = -1; d <= 1; ++d) {
          octomap::OcTreeKey k = keys[i];
          k[0] = static_cast<octomap::key_type>(k[0] + a);
          k[1] = static_cast<octomap::key_type>(k[1] + b);
          k[2] = static_cast<octomap::key_type>(k[2] + d);
          if (auto f = index.find(k); f != index.end())
            near_cluster_[static_cast<std::size_t>(voxel_owner_[i])][f->second] = 1;
        }
  }
}

SceneMap::~SceneMap() = default;
SceneMap::SceneMap(SceneMap&&) noexcept = default;

std::size_t SceneMap::occupiedVoxels() const {
  return static_cast<std::size_t>(voxel_centres_C_.cols());
}
double SceneMap::resolution() const {
  return tree_->getResolution();
}

void SceneMap::save(const std::filesystem::path& file) const {
  // OctoMap's writeBinary(filename) prints to stdout; write through a stream instead.
  std::ofstream out(file, std::ios::binary);
  if (!out || !tree_->writeBinaryConst(out))
    throw FileError(describeMismatch(file.string(), "a writable .bt file", "a write error"));
}

grasping::SceneObstacles SceneMap::obstaclesFor(std::size_t object_index, const Pose& X_CO) const {
  if (object_index >= near_cluster_.size())
    throw InvalidArgument(describeMismatch("SceneMap::obstaclesFor",
                                           "a cluster index below " + std::to_string(near_cluster_.size()),
                                           std::to_string(object_index)));
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < voxel_centres_C_.cols(); ++i) {
    const auto iu = static_cast<std::size_t>(i);
    if (voxel_owner_[iu] == -2) continue;  // the table is the half-space below
    if (near_cluster_[object_index][iu]) continue;
    // Voxels of the table plane that no table inlier fell in (the plane's thickness): also the half-space's.
    if (table_C_ && table_C_->distance(voxel_centres_C_.col(i)) < resolution()) continue;
    keep.push_back(i);
  }
  Eigen::Matrix3Xd centres_C(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j)
    centres_C.col(static_cast<Eigen::Index>(j)) = voxel_centres_C_.col(keep[j]);
  std::optional<grasping::SolidHalfSpace> table;
  if (table_C_) table = grasping::SolidHalfSpace{table_C_->normal, table_C_->d};
  // The voxels stay on the camera's grid (exact); X_OC places them in the object frame.
  return grasping::SceneObstacles(centres_C, resolution(), table, X_CO.inverse());
}

}  // namespace tipgrasp::perception
