// An object's mesh file as `tipgrasp plan --mesh` reads it (grasping::ObjectModel::fromFile: Assimp, the
// repair, the plausibility checks, the point-cloud fallback). The first byte chooses the format (STL, OBJ,
// PLY by its value modulo 3); the rest is the file.
#include <cmath>

#include "../fuzz_input.hpp"
#include "tipgrasp/grasping/object_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  if (size == 0) return 0;
  static constexpr const char* kNames[] = {"object.stl", "object.obj", "object.ply"};
  const auto file = fuzz::scratchFolder() / kNames[data[0] % 3];
  fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  fuzz::refusedOrParsed([&] {
    grasping::ObjectModelOptions options;
    options.num_surface_samples = 64;  // the parsers and the repair are under test, not the sampling
    const auto object = grasping::ObjectModel::fromFile("fuzzed", file, options);
    // A model that loads has finite samples with unit normals and a finite centre of mass.
    const auto& n = object.surfaceNormals();
    if (!object.surfacePoints().allFinite() || !object.centerOfMass().allFinite()) __builtin_trap();
    for (Eigen::Index i = 0; i < n.cols(); ++i)
      if (!(std::abs(n.col(i).norm() - 1.0) < 1e-6)) __builtin_trap();
  });
  return 0;
}
