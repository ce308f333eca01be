#pragma once
/// The optional sources: ROS bags (CMake option TIPGRASP_WITH_ROSBAG) and a live OpenNI2 sensor
/// (TIPGRASP_WITH_OPENNI2). Without the option, opening one throws InvalidArgument naming the option.

#include <filesystem>
#include <memory>
#include <string>

#include "tipgrasp/perception/frame_source.hpp"

namespace tipgrasp::perception {

/// sensor_msgs/PointCloud2 messages of `topic` (empty: the first topic of that type) in bag order; fields x,
/// y, z (float32) and optionally rgb. Throws FileError for a missing or corrupt bag or one without such
/// messages.
std::unique_ptr<FrameSource> openRosbagSource(const std::filesystem::path& bag, const std::string& topic);

/// A live OpenNI2 device (empty URI: the first one) through PCL's OpenNI2Grabber, organized XYZRGBA frames.
/// Throws FileError if no device answers.
std::unique_ptr<FrameSource> openOpenNI2Source(const std::string& device_uri);

}  // namespace tipgrasp::perception
