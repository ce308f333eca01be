#pragma once
/// Recognition of library objects in a segmented cluster and their 6-D pose: FPFH features, global
/// registration by SampleConsensusPrerejective, then ICP (PCL); candidates pruned by size first.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/perception/segmentation.hpp"
#include "tipgrasp/perception/user_models.hpp"

namespace tipgrasp::perception {

struct RecognitionOptions {
  /// Voxel size of the model clouds and of the cluster for features, metres.
  double voxel_size = 0.004;
  /// Hypotheses are ranked on clouds at this voxel size (metres), then the best refined_hypotheses refined.
  double coarse_voxel_size = 0.008;
  int refined_hypotheses = 3;
  /// Normal and FPFH radii, metres.
  double normal_radius = 0.012;
  double feature_radius = 0.03;
  /// SampleConsensusPrerejective: iterations, samples per hypothesis, nearest features to draw from, edge
  /// similarity, inlier distance (metres) and share of the cluster that must be inliers.
  int ransac_iterations = 10000;
  int samples = 3;
  int correspondence_randomness = 5;
  double similarity = 0.9;
  double inlier_distance = 0.008;
  double inlier_fraction = 0.5;
  /// Global registration attempts per candidate (different seeds); the best after ICP is kept. A candidate
  /// stops early once an attempt reaches good_fitness and good_coverage.
  int attempts = 2;
  double good_fitness = 0.95, good_coverage = 0.8;
  /// ICP (point to point): correspondence distance (metres; a first pass at twice it) and iterations per
  /// pass; hypotheses get coarse_icp_iterations at three times the distance.
  double icp_distance = 0.008;
  int icp_iterations = 30;
  int coarse_icp_iterations = 6;
  /// ICP stops early once an update changes the pose by less than this (rotation + translation, metres).
  double icp_tolerance = 1e-5;
  /// Hypotheses are ranked on at most this many of the cluster's coarse points (and of the model's for
  /// coverage), and refined by ICP on at most refine_points of its full-resolution ones (an even stride; the
  /// final scores use all points).
  int hypothesis_points = 150;
  int refine_points = 1500;
  /// A cluster is recognized as an object when at least this share of its points lie within
  /// fitness_distance of the model under the estimated pose (metres).
  /// (On simulated Kinect scenes the right object scored fitness ≥ 0.98; the best wrong one, a pen taken for
  /// the glue bottle, 0.87. Coverage stays lenient: objects partly hidden by others cover less of their
  /// model.)
  double min_fitness = 0.92;
  double fitness_distance = 0.005;
  /// ... and at least this share of the model's points that face the camera under X_CO have a cluster point
  /// within 2 fitness_distance (a view of a small part of a larger object does not match it).
  double min_coverage = 0.5;
  /// Size gate: a candidate is tried only if the cluster's diameter fits the model's (with this slack,
  /// metres) and spans at least min_extent_share of the model's largest side; a resting pose only if the
  /// cluster's height is within the slack of the model's height on that face.
  double size_slack = 0.015;
  double min_extent_share = 0.3;
  /// Free space (with the cluster's frame): a pose is not accepted when the sensor saw through more than
  /// max_seen_through of the model's points in view under it, i.e. its return there, and at every pixel
  /// within seen_through_pixels, lies more than seen_through_distance m beyond the model's surface.
  double max_seen_through = 0.1;
  double seen_through_distance = 0.01;
  int seen_through_pixels = 3;
  std::uint64_t seed = 1;
};

/// The library objects' model clouds and features, built once (immutable). recognize() must not run
/// concurrently with other PCL registration: PCL's sample consensus draws from std::rand, which it seeds.
class ObjectLibrary {
 public:
  /// Builds from the catalog objects named (all of the catalog if empty) and the user's models
  /// (loadUserModel). Throws as the catalog and loadUserModel do, and InvalidArgument for a name given twice.
  static ObjectLibrary build(const grasping::ObjectCatalog& catalog, const std::vector<std::string>& names,
                             const RecognitionOptions& options = {},
                             const std::vector<UserModel>& user_models = {});
  ~ObjectLibrary();
  ObjectLibrary(ObjectLibrary&&) noexcept;
  ObjectLibrary& operator=(ObjectLibrary&&) noexcept;

  std::vector<std::string> names() const;
  std::size_t size() const;
  /// The model (object frame = mesh file coordinates in metres).
  const grasping::ObjectModel& model(const std::string& name) const;
  const RecognitionOptions& options() const;

  struct Data;
  const Data& data() const { return *data_; }

 private:
  ObjectLibrary();
  std::unique_ptr<Data> data_;
};

struct Recognition {
  /// Catalog name, or "unknown" when no candidate reaches min_fitness.
  std::string id = "unknown";
  /// Model (object) frame in the camera frame; identity for unknown objects.
  Pose X_CO = Pose::Identity();
  /// Share of the cluster's points within fitness_distance of the model under X_CO (0..1).
  double fitness = 0.0;
  /// RMS distance of those inliers, metres.
  double rmse = 0.0;
  /// Share of the camera-facing model points the cluster covers (0..1).
  double coverage = 0.0;
  /// Share of the model's points in view under X_CO where the sensor saw free space beyond them (0..1; 0
  /// without the frame).
  double seen_through = 0.0;
  /// The best candidate, also when it was not good enough (fitness, coverage and rmse are its figures).
  std::string best_candidate;
  int candidates_tried = 0;
  double time_s = 0.0;
};

/// Recognizes one cluster against the library. With the table plane, each candidate is first tried resting
/// on the table on a face of its model axes (height-gated, 8 yaws, coarse ICP), the best refined_hypotheses
/// refined by ICP and scored by fitness × coverage; FPFH global registration runs (and its best are refined)
/// when no refined resting pose is acceptable (min_fitness, min_coverage) or explains the cluster's points
/// (fitness at least good_fitness, its coverage low: a partly hidden object): objects lying tilted, no table.
/// With the organized frame the cluster came from, a pose whose model surface lies where the sensor saw
/// free space (max_seen_through) is not accepted either: the cluster then stays "unknown".
Recognition recognize(const Cluster& cluster, const ObjectLibrary& library,
                      const std::optional<TablePlane>& table = std::nullopt, const Frame* frame = nullptr);

/// The share of the model's surface points (an even stride of at most 400) in the frame's view under X_CO
/// (object → camera) and facing the camera that the sensor saw through: the pixel's return, and those within
/// options.seen_through_pixels, lie more than options.seen_through_distance m beyond the point. 0 when the
/// frame is not organized (no free space to check against).
double seenThroughShare(const Frame& frame, const grasping::ObjectModel& model, const Pose& X_CO,
                        const RecognitionOptions& options = {});

/// ADD-S: mean over `model_points` (object frame) of the distance from the point under X_true to the nearest
/// model point under X_est, metres (Hinterstoisser et al. 2012; symmetric objects need no special case).
double addS(const Eigen::Matrix3Xd& model_points, const Pose& X_true, const Pose& X_est);

}  // namespace tipgrasp::perception
