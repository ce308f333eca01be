#include "tipgrasp/perception/frame_source.hpp"

#include <algorithm>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace tipgrasp::perception {
namespace {

/// One PCD or PLY file: one frame.
class CloudFileSource : public FrameSource {
 public:
  CloudFileSource(std::filesystem::path file, double unit_scale) : file_(std::move(file)) {
    options_.unit_scale = unit_scale;
    if (!std::filesystem::is_regular_file(file_))
      throw FileError(describeMismatch(file_.string(), "a PCD or PLY point-cloud file", "no such file"));
  }
  std::optional<Frame> next() override {
    if (done_) return std::nullopt;
    done_ = true;
    return readCloudFile(file_, options_);
  }
  std::size_t size() const override { return 1; }
  Json describe() const override { return Json{{"kind", "cloud file"}, {"path", file_.string()}}; }

 private:
  std::filesystem::path file_;
  CloudFileOptions options_;
  bool done_ = false;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::unique_ptr<FrameSource> openFrameSource(const std::string& source, const std::string& topic,
                                             double cloud_unit_scale) {
  const std::string expected =
      "a .pcd or .ply file, a recording folder (with recording.json), a .bag file, or openni2[:URI]";
  if (source.rfind("openni2", 0) == 0) {
    const std::string uri = source.size() > 8 && source[7] == ':' ? source.substr(8) : "";
    return openOpenNI2Source(uri);
  }
  const std::filesystem::path p(source);
  if (std::filesystem::is_directory(p)) return std::make_unique<RecordingSource>(p);
  const std::string ext = lower(p.extension().string());
  if (ext == ".pcd" || ext == ".ply") return std::make_unique<CloudFileSource>(p, cloud_unit_scale);
  if (ext == ".bag") return openRosbagSource(p, topic);
  if (!std::filesystem::exists(p))
    throw FileError(describeMismatch(source, expected, "no such file or folder"));
  throw FileError(describeMismatch(source, expected, "a file with extension '" + ext + "'"));
}

}  // namespace tipgrasp::perception
