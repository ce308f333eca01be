#pragma once
/// ObjectModel: an immutable object to grasp. A triangle mesh (object frame = the mesh file's coordinates,
/// metres), its centre of mass, area-weighted surface samples with unit outward normals, and an FCL BVH.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/core/types.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
}

namespace tipgrasp::grasping {
namespace detail {
class SurfaceIndex;
}

/// What the loader changed to make a scanned mesh usable.
struct MeshRepairReport {
  std::size_t unreferenced_vertices_removed = 0;
  std::size_t degenerate_triangles_removed = 0;  ///< zero area or repeated vertex
  std::size_t components = 0;                    ///< connected pieces of surface
  std::size_t components_flipped = 0;            ///< pieces re-oriented so normals point outward
  bool watertight = false;                       ///< every edge shared by exactly two triangles
  std::size_t invalid_points_removed = 0;  ///< clouds: points with NaN/inf coordinates (no sensor return)
};

struct ObjectModelOptions {
  /// Metres per file unit (1 for m, 0.001 for mm). Applied to the file's coordinates.
  double unit_scale = 1.0;
  /// A uniform scale applied after the unit (rivellabig = rivella × 2.5).
  double extra_scale = 1.0;
  /// Plausible largest bounding-box side for a graspable object, metres. Outside it the load is refused
  /// with a message naming the likely unit fix.
  double max_plausible_size = 1.5;
  double min_plausible_size = 0.003;
  /// Number of area-weighted surface samples (the HFTS input, N ≤ 10 000 in the reference).
  std::size_t num_surface_samples = 5000;
  /// Seed of the surface sampling.
  std::uint64_t sampling_seed = 1;
  /// Centre of mass in the object frame (metres, after scaling); default: the volume centroid of a watertight
  /// mesh, else the area-weighted surface centroid (clouds: the centroid of the points).
  std::optional<Eigen::Vector3d> com;
  /// Clouds: the voxel size of the OctoMap that stands in for the surface in collision checks, metres.
  double cloud_voxel_size = 0.004;
  /// The object's mass, kg (finite, > 0), where it is known (physics uses it; without it, a density times
  /// the volume). Does not change the model's content hash. Default: unknown.
  std::optional<double> mass;
  /// Clouds: per input point, whether a sensor saw it (true) or shape completion inferred it (false); the
  /// planner can prefer contacts on seen points (SearchOptions::inferred_contact_penalty). Empty (default):
  /// every point seen. Not part of the content hash (it changes no sample).
  std::vector<bool> observed;
  /// How the object rests on a table (grasping::restingPoseOnTable): lying on its largest face (true; a bar,
  /// a book) or standing on the end of its longest axis (false; a bottle, a cereal box). Default false.
  bool rests_flat = false;
  /// Meshes: the folder where the build of the mesh's collision tree (FCL's OBB tree) is recorded and read
  /// again on the next load of the same mesh, 5–10× faster than building it (meshes of 1 000 triangles or
  /// more; bench_kinematics --benchmark_filter=ObbTree). Empty (default): built on every load. Not part of
  /// the content hash (the tree is the same either way).
  std::filesystem::path obb_tree_cache_dir;
};

class ObjectModel {
 public:
  /// Builds from a mesh given in file units. Throws ModelError for an empty or fully degenerate mesh and for
  /// an implausible size.
  static ObjectModel fromMesh(const std::string& name, TriangleMesh mesh,
                              const ObjectModelOptions& options = {});
  /// Builds from a point cloud with unit outward normals (3 × N each, file units), e.g. a segmented object
  /// seen by a depth camera. Points with NaN/inf coordinates are dropped and counted (a Kinect writes them
  /// for missing returns); a non-finite or zero normal at a valid point is refused with InvalidArgument. The
  /// surface samples are the points (a seeded random subset if there are more than num_surface_samples),
  /// each keeping its options.observed flag (a flag list of another length is refused with InvalidArgument);
  /// collisions are checked against an OctoMap of the points. There is no mesh.
  static ObjectModel fromCloud(const std::string& name, const Eigen::Matrix3Xd& points,
                               const Eigen::Matrix3Xd& normals, const ObjectModelOptions& options = {});
  /// Loads a mesh file (PLY, STL, OBJ) through Assimp and builds the model; a face-less file with vertex
  /// normals (a PLY point cloud) is loaded with fromCloud.
  static ObjectModel fromFile(const std::string& name, const std::filesystem::path& file,
                              const ObjectModelOptions& options = {});

  /// False for models built from a point cloud (mesh() is then empty).
  bool hasMesh() const { return mesh_->numTriangles() > 0; }

  const std::string& name() const { return name_; }
  const TriangleMesh& mesh() const { return *mesh_; }
  const Eigen::Vector3d& centerOfMass() const { return com_; }
  /// The mass given at construction (ObjectModelOptions::mass), kg, if any.
  const std::optional<double>& mass() const { return mass_; }
  /// ObjectModelOptions::rests_flat.
  bool restsFlat() const { return rests_flat_; }
  const Eigen::Vector3d& boundingBoxMin() const { return bbox_min_; }
  const Eigen::Vector3d& boundingBoxMax() const { return bbox_max_; }
  Eigen::Vector3d size() const { return bbox_max_ - bbox_min_; }
  /// Largest distance from the centre of mass to a surface sample (GraspIt's r_max), metres.
  double maxRadius() const { return max_radius_; }
  /// How far the surface samples may lie off the true surface, metres: 0 for a mesh; for a cloud, twice the
  /// RMS distance of its points to their local planes (the sensor's noise; planes by PCA of each sample's 10
  /// nearest samples, over at most 2 000 samples). The validation adds it to the links' penetration
  /// allowances.
  double collisionMargin() const { return collision_margin_; }
  /// Clouds: the voxel size of the OctoMap that stands in for the surface in collision checks (its voxels
  /// stand up to their diagonal proud of the points), metres; 0 for meshes.
  double cloudVoxelSize() const { return cloud_voxel_size_; }
  /// 3 × N surface points and unit outward normals, object frame.
  const Eigen::Matrix3Xd& surfacePoints() const { return *points_; }
  const Eigen::Matrix3Xd& surfaceNormals() const { return *normals_; }
  /// Whether surface sample i was seen by a sensor (false: inferred by shape completion; meshes: true).
  bool surfaceSampleObserved(Eigen::Index i) const {
    return observed_ ? (*observed_)[static_cast<std::size_t>(i)] != 0 : true;
  }
  /// Surface samples inferred by shape completion (0 for meshes and clouds seen whole).
  Eigen::Index numInferredSamples() const { return num_inferred_; }
  const MeshRepairReport& repairReport() const { return repair_; }
  /// FNV-1a of the mesh (after scaling), the com and the sampling options: keys on-disk caches.
  std::uint64_t contentHash() const { return hash_; }
  /// The object's collision geometry (FCL BVH over the mesh, an OcTree over a cloud), object frame. A mesh's
  /// BVH is built on its own thread from the load on; the first call waits for it. Thread-safe.
  const std::shared_ptr<fcl::CollisionGeometry<double>>& collisionGeometry() const { return bvh_.get(); }

  /// Column of surfacePoints() nearest p_O (object frame, metres); exact (kd-tree, ~1 µs). Thread-safe.
  Eigen::Index nearestSurfaceSample(const Eigen::Vector3d& p_O) const;
  /// The largest depth(p) over the surface samples p within `radius` of `center_O` (object frame, metres),
  /// 0 if none is positive; stops at the first sample deeper than `stop_above` (and returns its depth).
  /// Thread-safe.
  double deepestSurfaceSample(const Eigen::Vector3d& center_O, double radius,
                              const std::function<double(const Eigen::Vector3d&)>& depth,
                              double stop_above = std::numeric_limits<double>::infinity()) const;

  /// {"name", "size_m", "com", "max_radius_m", "triangles", "surface_samples", "inferred_samples",
  /// "repair": {...}}
  Json describe() const;

 private:
  ObjectModel() = default;
  std::string name_;
  std::shared_ptr<const TriangleMesh> mesh_;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero(), bbox_min_ = Eigen::Vector3d::Zero(),
                  bbox_max_ = Eigen::Vector3d::Zero();
  double max_radius_ = 0.0;
  double collision_margin_ = 0.0, cloud_voxel_size_ = 0.0;
  std::optional<double> mass_;
  bool rests_flat_ = false;
  std::shared_ptr<const Eigen::Matrix3Xd> points_, normals_;
  std::shared_ptr<const std::vector<char>> observed_;  ///< per sample; null: every sample seen
  Eigen::Index num_inferred_ = 0;
  MeshRepairReport repair_;
  std::uint64_t hash_ = 0;
  std::shared_future<std::shared_ptr<fcl::CollisionGeometry<double>>> bvh_;
  std::shared_ptr<const detail::SurfaceIndex> surface_index_;
};

/// The eight corners of the object's bounding box, object frame (m): corner c has x from the max side if
/// bit 0 of c is set, y if bit 1, z if bit 2.
std::array<Eigen::Vector3d, 8> boundingBoxCorners(const ObjectModel& object);

}  // namespace tipgrasp::grasping
