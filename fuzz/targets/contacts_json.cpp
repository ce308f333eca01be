// A contacts file as `tipgrasp quality FILE` reads it (apps::readContactsFile, then the Q1 of its contacts
// about its centre of mass: nlohmann's parser, the field checks, qhull).
#include <cmath>

#include "../fuzz_input.hpp"
#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  const auto file = fuzz::scratchFolder() / "contacts.json";
  fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::refusedOrParsed([&] {
    const Json report = apps::qualityReport(apps::readContactsFile(file), grasping::GraspQualityOptions{});
    // Q1 is finite and non-negative, 0 unless force closure.
    const double q1 = report["q1"].get<double>();
    if (!std::isfinite(q1) || q1 < 0 || (!report["force_closure"].get<bool>() && q1 != 0)) __builtin_trap();
  });
  return 0;
}
