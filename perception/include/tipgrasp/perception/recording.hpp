#pragma once
/// A recording: a folder of RGB-D frames with timestamps, the camera's intrinsics and pose, and, for
/// simulated or annotated scenes, the ground truth. Layout:
///
///   recording.json   {"format": "tipgrasp-recording", "version": 1, "units": "metres, depth PNGs in mm",
///                     "intrinsics": {...}, "frames": [{"t": s, "depth": "depth/000000.png",
///                     "color": "color/000000.png", "labels": "labels/000000.png", "X_WC": 4x4,
///                     "X_WO": [4x4 per ground-truth object] (optional: objects that move)}],
///                     "ground_truth": {"objects": [{"id": catalog name, "label": 1.., "X_WO": 4x4}],
///                     "table": {"normal_W": [...], "d": ...}}}
///   depth/*.png      16-bit, millimetres, 0 = no return
///   color/*.png      8-bit RGB (optional)
///   labels/*.png     8-bit, 0 = table or background, k = ground-truth object with "label" k (optional)
///
/// World frame W: the table top is the plane z = 0, z up. X_WC: camera (optical frame) in W.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/perception/frame_source.hpp"
#include "tipgrasp/perception/rgbd_io.hpp"

namespace tipgrasp::perception {

struct GroundTruthObject {
  std::string id;
  /// Pixel value of the object in the label images.
  int label = 0;
  Pose X_WO = Pose::Identity();
};

struct RecordingFrame {
  double timestamp = 0.0;
  std::filesystem::path depth, color, labels;  ///< absolute; color and labels may be empty
  Pose X_WC = Pose::Identity();
  /// The ground-truth objects' poses in this frame (same order as Recording::objects), or empty when they
  /// stand still at their ground-truth X_WO.
  std::vector<Pose> X_WO;
};

struct Recording {
  std::filesystem::path folder;
  CameraIntrinsics intrinsics;
  std::vector<RecordingFrame> frames;
  std::vector<GroundTruthObject> objects;
  /// Table plane in W: n·p + d = 0, n up.
  std::optional<std::pair<Eigen::Vector3d, double>> table_W;

  /// Reads recording.json. Throws FileError naming the file and the field for a missing folder or file,
  /// malformed JSON, another format or version, timestamps out of order, or a frame file that does not exist.
  static Recording load(const std::filesystem::path& folder);
  /// Ground-truth object `object` in W at frame `frame` (its per-frame pose if the frame has one).
  /// Precondition: both indices in range.
  Pose objectPose(std::size_t frame, std::size_t object) const;
  /// Reads frame i (depth + colour back-projected; X_WC and timestamp set).
  Frame readFrame(std::size_t i) const;
  /// The label image of frame i; throws FileError if the recording has none.
  LabelImage readLabels(std::size_t i) const;
};

/// Replays a recording's frames in timestamp order.
class RecordingSource : public FrameSource {
 public:
  explicit RecordingSource(const std::filesystem::path& folder);
  std::optional<Frame> next() override;
  std::size_t size() const override { return recording_.frames.size(); }
  Json describe() const override;
  const Recording& recording() const { return recording_; }

 private:
  Recording recording_;
  std::size_t next_ = 0;
};

/// Writes a recording frame by frame; finish() writes recording.json (written to a temporary file and
/// renamed, so a half-written recording never looks complete).
class RecordingWriter {
 public:
  /// Creates `folder` (and its depth/color/labels subfolders). Throws FileError if it cannot.
  RecordingWriter(const std::filesystem::path& folder, const CameraIntrinsics& intrinsics);
  /// Appends a frame; colour and labels may be empty images. Timestamps must increase. `X_WO`: the
  /// ground-truth objects' poses in this frame when they move (empty: they stand still).
  void addFrame(double timestamp, const DepthImage& depth, const ColorImage& color, const LabelImage& labels,
                const Pose& X_WC, const std::vector<Pose>& X_WO = {});
  void setGroundTruth(const std::vector<GroundTruthObject>& objects,
                      const std::optional<std::pair<Eigen::Vector3d, double>>& table_W);
  void finish();

 private:
  std::filesystem::path folder_;
  CameraIntrinsics intrinsics_;
  Json frames_ = Json::array();
  Json ground_truth_ = Json::object();
  double last_t_ = -1e300;
};

}  // namespace tipgrasp::perception
