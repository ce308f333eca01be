// Built without TIPGRASP_WITH_OPENNI2: the live source is refused with the option to turn on.
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace tipgrasp::perception {

bool openni2Supported() {
  return false;
}

std::unique_ptr<FrameSource> openOpenNI2Source(const std::string& device_uri) {
  throw InvalidArgument(describeMismatch("openni2:" + device_uri, "a build with -DTIPGRASP_WITH_OPENNI2=ON",
                                         "a build without OpenNI2 support"));
}

}  // namespace tipgrasp::perception
