// A cell file as `--cell FILE` loads it (kinematics::loadCell: the JSON, its fields, the arm's and the
// hand's URDFs it names). The input is cells/cell.json of a folder whose arms/ and hands/ are the bundled
// ones, so "../arms/kr5/kr5.urdf" resolves as in datasets/.
#include "../fuzz_input.hpp"
#include "tipgrasp/kinematics/cell.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  const auto folder = fuzz::scratchFolder();
  for (const char* models : {"arms", "hands"})
    std::filesystem::create_directory_symlink(std::filesystem::path(TIPGRASP_DATA_DIR) / models,
                                              folder / models);
  const auto file = folder / "cells" / "cell.json";
  fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::refusedOrParsed([&] {
    const kinematics::Cell cell = kinematics::loadCell(file);
    // A cell that loads has an arm, finite poses and boxes of finite, non-negative sizes.
    if (!cell.arm) __builtin_trap();
    for (const Pose* X : {&cell.X_WB, &cell.X_TH, &cell.X_WC})
      if (!X->matrix().allFinite()) __builtin_trap();
    for (const auto& box : cell.fixedBoxes())
      if (!box.X_WBox.matrix().allFinite() || !box.size.allFinite() || (box.size.array() < 0).any())
        __builtin_trap();
  });
  return 0;
}
