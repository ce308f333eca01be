#pragma once
/// FrameSource: one interface over every place frames come from (a PCD/PLY file, a recording folder, a ROS
/// bag, a live OpenNI2 sensor), replayed in order.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "tipgrasp/perception/camera.hpp"

namespace tipgrasp::perception {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame in order, or nothing when the source is exhausted. Throws FileError for a frame that
  /// cannot be read (the message names the frame).
  virtual std::optional<Frame> next() = 0;
  /// Frames in the source if known in advance (files, recordings, bags), else 0 (live sensors).
  virtual std::size_t size() const = 0;
  /// What the source is, for messages and reports: {"kind", "path", ...}.
  virtual Json describe() const = 0;
};

/// Whether this build has the optional sources.
bool rosbagSupported();
bool openni2Supported();

/// Opens `source` by what it is: a .pcd or .ply file (one frame); a folder with recording.json (a
/// recording); a .bag file (sensor_msgs/PointCloud2 messages, `topic` or the first PointCloud2 topic);
/// "openni2" or "openni2:<device URI>" (a live sensor). Throws FileError naming what was expected for
/// anything else, and InvalidArgument if the build lacks the needed option. `cloud_unit_scale`: metres per
/// unit of a .pcd/.ply file (0.001 for millimetres; recordings, bags and sensors are in metres).
std::unique_ptr<FrameSource> openFrameSource(const std::string& source, const std::string& topic = "",
                                             double cloud_unit_scale = 1.0);

}  // namespace tipgrasp::perception
