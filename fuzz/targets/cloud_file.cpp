// A point-cloud file as `tipgrasp perceive` reads it (perception::readCloudFile, PCL's readers): PCD
// (ASCII, binary, binary-compressed) or PLY, chosen by the input's first line ("ply" or not).
#include "../fuzz_input.hpp"
#include "tipgrasp/perception/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto file = fuzz::scratchFolder() / (bytes.starts_with("ply") ? "cloud.ply" : "cloud.pcd");
  fuzz::writeFile(file, bytes);
  fuzz::refusedOrParsed([&] {
    const perception::Frame frame = perception::readCloudFile(file);
    // The frame keeps its promises: width × height points, no colour or one rgb triple per point.
    const auto n = static_cast<std::size_t>(frame.points_C.cols());
    if (static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height) != n) __builtin_trap();
    if (!frame.rgb.empty() && frame.rgb.size() != 3 * n) __builtin_trap();
    if (frame.numValid() > n) __builtin_trap();
  });
  return 0;
}
