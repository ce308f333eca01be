#pragma once
/// The Hierarchical Fingertip Space (HFTS) of an object: recursive k-means over the features [w·p, n] of its
/// surface samples (prior work [14] of the paper; docs/design.md "The planner").
///
/// Level 0 has branching·first_level_factor clusters, every deeper level splits each node into `branching`
/// (fewer if it holds fewer points). Every leaf sits at the last level; a node's points are a contiguous
/// range of pointOrder(), so children partition their parent and every point is in exactly one leaf.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::grasping {

struct HftsOptions {
  /// b: children per node below the first level (reference: 4).
  int branching = 4;
  /// The first level has branching × first_level_factor nodes (reference: 3).
  int first_level_factor = 3;
  /// w (1/m): positions are scaled by w against unit normals in the clustering features (reference: 10).
  double position_weight = 10.0;
  /// Number of levels; 0 = the reference's floor(log_b(N / first_level_factor)) − 1.
  int levels = 0;
  /// Lloyd iterations per k-means.
  int kmeans_iterations = 25;
  /// Seed of the k-means++ initializations.
  std::uint64_t seed = 1;
};

Json toJson(const HftsOptions& options);

struct HftsNode {
  int level = -1;                                ///< -1 for the root, 0.. for real nodes
  int parent = -1;                               ///< node index, -1 for the root
  int child_begin = 0, child_end = 0;            ///< children are nodes [child_begin, child_end)
  int point_begin = 0, point_end = 0;            ///< points are pointOrder()[point_begin, point_end)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();   ///< mean position, object frame
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  ///< normalized mean outward normal
  int medoid = -1;  ///< index (into the object's samples) of the point nearest the mean in feature space
};

class Hfts {
 public:
  /// Builds the hierarchy over the object's surface samples. Throws InvalidArgument for bad options or too
  /// few points (fewer than branching × first_level_factor).
  static Hfts build(const ObjectModel& object, const HftsOptions& options = {});
  /// Loads the hierarchy from `cache_dir` if a file for this object and these options is there and sound,
  /// else builds it and writes it there (a failed write is not an error). `loaded` tells which happened.
  static Hfts loadOrBuild(const ObjectModel& object, const HftsOptions& options,
                          const std::filesystem::path& cache_dir, bool* loaded = nullptr);

  int numLevels() const { return num_levels_; }
  const std::vector<HftsNode>& nodes() const { return nodes_; }
  const HftsNode& root() const { return nodes_[0]; }
  /// Node indices of one level.
  std::vector<int> level(int l) const;
  const std::vector<int>& pointOrder() const { return point_order_; }
  /// The cache key: object content hash combined with the options.
  std::uint64_t key() const { return key_; }

  /// Writes/reads the binary cache format; load returns nullopt (never throws) if the file is absent,
  /// truncated, corrupt or for another key.
  void save(const std::filesystem::path& file) const;
  static std::optional<Hfts> load(const std::filesystem::path& file, std::uint64_t expected_key);

 private:
  int num_levels_ = 0;
  std::vector<HftsNode> nodes_;
  std::vector<int> point_order_;
  std::uint64_t key_ = 0;
};

/// The key a hierarchy for `object` with `options` is cached under.
std::uint64_t hftsKey(const ObjectModel& object, const HftsOptions& options);

/// The default cache folder: $TIPGRASP_CACHE_DIR, else $XDG_CACHE_HOME/tipgrasp, else ~/.cache/tipgrasp.
std::filesystem::path defaultCacheDirectory();

}  // namespace tipgrasp::grasping
