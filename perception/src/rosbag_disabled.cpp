// Built without TIPGRASP_WITH_ROSBAG: bags are refused with the option to turn on.
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace tipgrasp::perception {

bool rosbagSupported() {
  return false;
}

std::unique_ptr<FrameSource> openRosbagSource(const std::filesystem::path& bag, const std::string&) {
  throw InvalidArgument(describeMismatch(
      bag.string(), "a build with -DTIPGRASP_WITH_ROSBAG=ON (Debian's librosbag-storage-dev)",
      "a build without ROS bag support"));
}

}  // namespace tipgrasp::perception
