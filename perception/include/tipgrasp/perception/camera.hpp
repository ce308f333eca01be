#pragma once
/// Camera intrinsics and one depth frame as an organized point cloud in the camera frame.
///
/// Camera frame (C): the optical frame of a depth camera, x right, y down, z forward along the optical axis,
/// metres. Pixel (u, v) with depth z back-projects to ((u − cx) z / fx, (v − cy) z / fy, z).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"

namespace tipgrasp::perception {

/// Pinhole intrinsics, pixels.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  /// The Kinect v1 depth camera at 640×480 (the values ROS's openni driver uses: f = 525 px).
  static CameraIntrinsics kinectV1() { return {}; }
  /// Throws InvalidArgument naming `where` unless the size and focal lengths are positive and finite.
  void validate(const std::string& where) const;
  /// {"width", "height", "fx", "fy", "cx", "cy"}
  Json toJson() const;
  static CameraIntrinsics fromJson(const Json& j, const std::string& where);
};

/// One frame from a depth sensor, recording or file.
struct Frame {
  /// Organized clouds: the image size; unorganized clouds: width = number of points, height = 1.
  int width = 0;
  int height = 0;
  /// One column per pixel in row-major pixel order (index v·width + u), camera frame, metres; NaN where the
  /// sensor had no return (a Kinect writes NaN there).
  Eigen::Matrix3Xf points_C;
  /// 3 bytes (r, g, b) per pixel, or empty.
  std::vector<std::uint8_t> rgb;
  /// Seconds (the recording's or the sensor's clock; 0 for a single file).
  double timestamp = 0.0;
  /// Known for RGB-D frames and recordings.
  std::optional<CameraIntrinsics> intrinsics;
  /// The camera in the world frame, when the source knows it (recordings).
  std::optional<Pose> X_WC;
  /// Where the frame came from (file, recording frame), for messages.
  std::string origin;

  bool organized() const { return height > 1; }
  std::size_t numPoints() const { return static_cast<std::size_t>(points_C.cols()); }
  /// Points with finite coordinates.
  std::size_t numValid() const;
};

/// Back-projects a depth image (millimetres, 0 = no return, row-major) into an organized frame.
/// Throws InvalidArgument if the image size does not match the intrinsics.
Frame depthToFrame(const std::vector<std::uint16_t>& depth_mm, const CameraIntrinsics& intrinsics,
                   const std::vector<std::uint8_t>& rgb = {});

}  // namespace tipgrasp::perception
