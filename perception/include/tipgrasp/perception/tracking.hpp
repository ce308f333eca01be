#pragma once
/// Camera-rate perception: after a detection (perceive()) has found library objects, later frames update
/// their poses by tracking from the previous pose, on the CPU: the frame's points near each object's
/// predicted pose, thinned on a voxel grid, are registered to the model surface by point-to-plane ICP.
/// Detection runs again when a track is lost (too few points near it, or too few of them on the model).
/// Unknown clusters are reported by detections only.

#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/perception/perceive.hpp"

namespace tipgrasp::perception {

struct TrackingOptions {
  /// Frame points within this distance (metres) of the model's bounding box under the predicted pose are
  /// registered to the model.
  double crop_margin = 0.02;
  /// ... except those within this distance (metres) of the support plane.
  double table_clearance = 0.006;
  /// The cropped points are thinned to one per voxel of this size (metres), then to at most max_points.
  double voxel_size = 0.005;
  int max_points = 600;
  /// Point-to-plane ICP: correspondences farther than max_correspondence (metres) are left out, the bound
  /// shrinking by 0.7 per iteration down to 1.5 fitness_distance; at most icp_iterations iterations,
  /// fewer once a step moves less than 0.1 mm and 0.5 mrad.
  double max_correspondence = 0.02;
  int icp_iterations = 20;
  /// A track holds while at least min_points points were cropped and at least min_fitness of them lie
  /// within fitness_distance (metres) of a model surface sample after ICP; otherwise it is lost.
  double fitness_distance = 0.006;
  double min_fitness = 0.7;
  int min_points = 40;
  /// Detect again every this many frames even if no track is lost, to find objects that came into view
  /// (0: only when a track is lost or no object is tracked).
  int redetect_every = 0;
  /// Predict each pose from the last two at constant velocity (in the world frame when frames carry the
  /// camera pose X_WC, else in the camera frame).
  bool predict_velocity = true;
};

struct TrackedObject {
  /// Catalog name.
  std::string id;
  /// Model (object) frame in the camera frame.
  Pose X_CO = Pose::Identity();
  /// Share of the cropped points within fitness_distance of the model under X_CO (0..1); RMS distance of
  /// those inliers (metres); cropped points registered; ICP iterations run.
  double fitness = 0.0, rmse = 0.0;
  int points = 0, iterations = 0;
};

/// One frame through the tracker.
struct TrackingResult {
  enum class Mode { Detected, Tracked };
  Mode mode = Mode::Detected;
  /// Why detection ran ("first frame", "track lost: <id>", "no object tracked", "periodic"); empty when
  /// tracked.
  std::string reason;
  /// The library objects in this frame (detected or tracked).
  std::vector<TrackedObject> objects;
  /// The detection's full result, when mode is Detected.
  std::optional<PerceptionResult> detection;
  /// Seconds per stage: tracked frames "crop", "icp", "total"; detected frames the detection's stages and
  /// "total" (including any failed tracking before it).
  std::vector<std::pair<std::string, double>> stage_seconds;
};

/// Registers `points_C` (camera frame, metres) to `model`'s surface by point-to-plane ICP from X_CO (model
/// frame in the camera frame). Returns the refined pose with fitness and rmse as in TrackedObject.
TrackedObject registerToModel(const grasping::ObjectModel& model, const Eigen::Matrix3Xd& points_C,
                              const Pose& X_CO, const TrackingOptions& options = {});

/// The tracker: a mutable workspace over an immutable library. Not thread-safe (one per frame stream).
class ObjectTracker {
 public:
  /// `library` must outlive the tracker.
  ObjectTracker(const ObjectLibrary& library, PerceptionOptions perception = {},
                TrackingOptions tracking = {});

  /// Tracks every object into `frame`, or detects when needed. Bad frames never throw: a frame with no valid
  /// point or no table, when detected, gives no objects and the detection's status says why.
  TrackingResult update(const Frame& frame);
  /// Forgets the tracks: the next frame is detected.
  void reset();

 private:
  struct Track {
    std::string id;
    const grasping::ObjectModel* model = nullptr;
    Pose X_RO, X_RO_previous;  // R: the world frame if frames carry X_WC, else the camera frame
    bool has_previous = false;
  };
  TrackingResult detect(const Frame& frame, std::string reason, double spent_s);

  const ObjectLibrary* library_;
  PerceptionOptions perception_;
  TrackingOptions tracking_;
  std::vector<Track> tracks_;
  std::optional<TablePlane> table_R_;
  bool world_frame_ = false, detected_ = false;
  std::size_t frames_since_detection_ = 0;
};

/// {"mode": "detected"|"tracked", "reason", "objects": [{"id", "X_CO", "fitness", "rmse_m", "points",
/// "icp_iterations"}], "time_s": {...}}; a detection's report (toJson(PerceptionResult)) under "detection".
Json toJson(const TrackingResult& result);

}  // namespace tipgrasp::perception
