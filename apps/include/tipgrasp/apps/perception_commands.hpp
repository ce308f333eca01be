#pragma once
/// `tipgrasp simulate-scene`, `tipgrasp perceive` and `tipgrasp run` as functions.

#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/perception/frame_source.hpp"
#include "tipgrasp/perception/perceive.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/shape_completion.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"
#include "tipgrasp/perception/tracking.hpp"

namespace tipgrasp::apps {

/// The catalog objects the recognizer looks for by default: everything that stands on a table and that a
/// Kinect at ~1 m sees as more than a sliver (not rivellabig and disk, too big for the hand's table scenes;
/// not pen and key, thinner than the sensor's noise on a table).
std::vector<std::string> defaultLibraryObjects();

/// The recognizer's library over `names` (default objects if empty), from the bundled catalog, plus the
/// user's models (`--model NAME=PATH[:unit]`, perception::parseUserModel).
perception::ObjectLibrary loadObjectLibrary(const std::vector<std::string>& names,
                                            const perception::RecognitionOptions& options = {},
                                            const std::vector<std::string>& user_models = {});

struct SimulateSceneOptions {
  std::vector<std::string> objects = {"rivella", "box", "ball"};
  std::uint64_t seed = 1;
  std::filesystem::path out_dir = "tipgrasp-scene";
  perception::TabletopSceneOptions placement;
  perception::SimulatedRecordingOptions recording;
};

/// Places the objects, renders one Kinect frame per camera azimuth and writes the recording; returns
/// {"recording", "frames", "objects": [{"id", "X_WO"}]}.
Json simulateScene(const SimulateSceneOptions& options);

struct PerceiveOptions {
  /// Frame of a multi-frame source to perceive (all if not given).
  std::optional<std::size_t> frame;
  /// ROS bags: the PointCloud2 topic (the first one if empty).
  std::string topic;
  /// Cloud files: metres per file unit (0.001: millimetres).
  double cloud_unit_scale = 1.0;
  perception::PerceptionOptions pipeline;
  /// If set, the scene map of the (first) perceived frame is written here (.bt).
  std::filesystem::path map_file;
  /// Track recognized objects from frame to frame (perception::ObjectTracker), detecting only on the first
  /// frame and when a track is lost.
  bool track = false;
  perception::TrackingOptions tracking;
};

/// The space over the cell's table where objects can stand: the table top's footprint (its sides, in the
/// table's orientation), from 3 cm below the top to `height` m above it; with the cell's camera for frames
/// that carry no camera pose. For SegmentationOptions::workspace.
perception::WorkspaceBox cellWorkspace(const kinematics::Cell& cell, double height = 0.5);

/// Perceives the frames of `source`. One frame: the frame's report (perception::toJson) with "source" and,
/// for recordings with ground truth, "ground_truth" (objects found vs present, cluster IoU, ADD-S per
/// object). Several: {"source", "frames": [report, ...]}. With options.track, each frame's report is the
/// tracker's (perception::toJson(TrackingResult)) with "read_s" (seconds to read the frame) and, for
/// recordings with ground truth, "ground_truth" (ADD-S per object, matched by id); several frames add
/// "tracking": {"frames", "detected", "tracked", "tracked_ms"/"detected_ms": {"median", "max"}}.
Json perceiveSource(const std::string& source, const perception::ObjectLibrary& library,
                    const PerceiveOptions& options);

/// Ground-truth comparison of one recording frame: {"objects_present", "objects_found", "objects":
/// [{"id", "label", "iou", "recognized_as", "add_s_cm"}], "all_correct"}.
Json evaluateFrame(const perception::Recording& recording, std::size_t frame,
                   const perception::PerceptionResult& result, const perception::ObjectLibrary& library);

/// Ground truth of one tracked frame: {"objects": [{"id", "tracked", "add_s_cm"}], "poses_within_1cm_add_s"}
/// (each true object matched to the reported object of its id with the smallest ADD-S).
Json evaluateTrackedFrame(const perception::Recording& recording, std::size_t frame,
                          const perception::TrackingResult& result, const perception::ObjectLibrary& library);

/// One frame of a source: the source (it owns a recording's ground truth), the frame and its index.
struct SourceFrame {
  std::unique_ptr<perception::FrameSource> source;
  perception::Frame frame;
  std::size_t index = 0;
  /// The recording behind the source, or null (cloud files, bags, live sensors).
  const perception::Recording* recording = nullptr;
};
/// Reads frame `options.frame` (default the first) of `source`. Throws InvalidArgument naming `command`
/// and the source when it has no such frame.
SourceFrame readSourceFrame(const std::string& source, const PerceiveOptions& options,
                            const std::string& command);

struct RunOptions {
  PerceiveOptions perceive;
  grasping::PlannerOptions planner;
  std::uint64_t seed = 1;
  /// Plan with the scene map and table in the collision check (off only for comparisons).
  bool scene_collisions = true;
  /// Plan on an unknown cluster completed by mirroring (perception::completeByMirroring), else on the cloud
  /// as seen (off only for comparisons).
  bool complete_shapes = true;
  perception::ShapeCompletionOptions completion;
};

/// What a grasp on a perceived object is planned on: a library object's model at its perceived pose
/// (X_CO), or an unknown cluster's cloud completed by perception::completeByMirroring (as seen without
/// RunOptions::complete_shapes) in a table frame as a catalog model stands: origin on the table under the
/// cloud's centroid, z up along the table's normal, x horizontal away from the camera (X_CO; the camera
/// frame itself when no table was found).
class PlanningTarget {
 public:
  /// Object `k` of `perceived` (from `frame`). Throws as ObjectModel::fromCloud does for a cluster too small
  /// to plan on.
  PlanningTarget(const perception::PerceptionResult& perceived, std::size_t k, const perception::Frame& frame,
                 const perception::ObjectLibrary& library, const learning::PlanningSession& session,
                 const RunOptions& options);
  PlanningTarget(const PlanningTarget&) = delete;
  PlanningTarget& operator=(const PlanningTarget&) = delete;

  bool unknown() const { return cloud_.has_value(); }
  const grasping::ObjectModel& model() const { return cloud_ ? *cloud_ : *library_model_; }
  const grasping::Hfts& hfts() const { return *hfts_; }
  /// The model's frame in the camera frame.
  const Pose& X_CO() const { return X_CO_; }
  /// Unknown objects: the completion (else null).
  const perception::CompletedShape* completed() const { return completed_ ? &*completed_ : nullptr; }
  /// Unknown objects: per contact (object frame), whether it lies on an observed point; else null.
  Json contactsObserved(const std::vector<Contact>& contacts) const;

 private:
  const grasping::ObjectModel* library_model_ = nullptr;
  std::optional<perception::CompletedShape> completed_;
  std::optional<grasping::ObjectModel> cloud_;
  std::optional<grasping::Hfts> hfts_;
  Pose X_CO_ = Pose::Identity();
};

/// A grasp planned on one perceived object: the entry of runSource's "grasps", and the hand pose in the
/// object frame when a grasp was found.
struct PlannedObject {
  Json report;
  std::optional<Pose> X_OH;
};

/// Plans a grasp on object `k` of `result` (perceived in `frame`) as runSource does; errors of the object
/// (a cluster too small to plan on) are reported as status "unplannable" with a "reason".
PlannedObject planPerceivedObject(const perception::PerceptionResult& result, std::size_t k,
                                  const perception::Frame& frame, const learning::PlanningSession& session,
                                  const perception::ObjectLibrary& library, const RunOptions& options,
                                  Rng& rng);

/// `run --track` (options.perceive.track): every frame of `source` through the tracker
/// (perception::ObjectTracker). On a detection frame a grasp is planned on every object, as runSource does
/// (with the scene map); on a tracked frame each library object's grasp moves with it: X_CH = X_CO(t)·X_OH,
/// X_OH planned at the last detection (unknown clusters are not tracked: their grasps are in the detection
/// frames only). Returns {"source", "frames": [the tracker's report with "frame_index", "read_s", "grasps"
/// (detection frames: runSource's entries; tracked frames: per tracked object {"object", "id", "status",
/// "X_CO", "X_CH" (found only), "planned_at_frame"}), "plan_s" (detection frames), and for recordings with
/// ground truth "ground_truth" (as perceive --track)], "tracking": {"frames", "detected", "tracked",
/// "tracked_ms", "detected_ms", "plan_ms": {"median", "max"}}}. Throws InvalidArgument with
/// options.perceive.frame set (a track runs over every frame).
Json runTrackedSource(const std::string& source, const learning::PlanningSession& session,
                      const perception::ObjectLibrary& library, const RunOptions& options);

/// Perceives the first frame of `source` (or options.perceive.frame), then plans a grasp on every object:
/// library objects on their model placed at X_CO, unknown clusters on their cloud completed by mirroring
/// ("completion", and per contact whether it is on an observed point: "contacts_observed"); the scene map
/// (table and the other objects) is in the validation. Returns the perception report with a "grasps" array:
/// per object {"object", "id", "status", object frame (contacts, q, X_OH, ...), camera frame ("X_CH",
/// "contacts_C")}. With options.perceive.track: runTrackedSource.
Json runSource(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, const RunOptions& options);

}  // namespace tipgrasp::apps
