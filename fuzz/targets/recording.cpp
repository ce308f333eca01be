// A recording as `tipgrasp run FOLDER` replays it (perception::Recording: recording.json, then each frame's
// depth, colour and label images through OpenCV). The input is recording.json, then, each after a
// kPartSeparator, depth/000000.png, color/000000.png and labels/000000.png.
#include "tipgrasp/perception/recording.hpp"

#include "../fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  const auto parts = fuzz::splitParts(data, size);
  const auto folder = fuzz::scratchFolder();
  static constexpr const char* kFiles[] = {"recording.json", "depth/000000.png", "color/000000.png",
                                           "labels/000000.png"};
  for (std::size_t i = 0; i < parts.size() && i < 4; ++i) fuzz::writeFile(folder / kFiles[i], parts[i]);
  fuzz::refusedOrParsed([&] {
    const auto recording = perception::Recording::load(folder);
    for (std::size_t i = 0; i < recording.frames.size() && i < 3; ++i) {
      const perception::Frame frame = recording.readFrame(i);
      // A frame that reads has one point per pixel of the recording's camera.
      if (frame.points_C.cols() != static_cast<Eigen::Index>(frame.width) * frame.height) __builtin_trap();
      if (!recording.frames[i].labels.empty()) recording.readLabels(i);
      for (std::size_t k = 0; k < recording.objects.size(); ++k)
        if (!recording.objectPose(i, k).matrix().allFinite()) __builtin_trap();
    }
  });
  return 0;
}
