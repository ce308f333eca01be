// A learned model's bytes as the memory stores them (the models table): learning::ForestHeuristic (R, R*)
// and the learning::RegressionForest inside it. The first byte chooses: bit 0 set, the trailing FNV-1a
// checksum is recomputed over the fuzzed bytes (so the fields behind it are reached); bit 1 set, the bytes
// are a forest, else a heuristic of the SDH.
#include <cstring>

#include "../fuzz_input.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tipgrasp;
  if (size == 0) return 0;
  static const auto hand = kinematics::HandModel::fromUrdfFile(std::filesystem::path(TIPGRASP_DATA_DIR) /
                                                               "hands" / "sdh" / "sdh.urdf");
  std::vector<char> bytes(reinterpret_cast<const char*>(data) + 1,
                          reinterpret_cast<const char*>(data) + size);
  if ((data[0] & 1) && bytes.size() >= 8) {
    const std::uint64_t sum = fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  }
  fuzz::refusedOrParsed([&] {
    if (data[0] & 2) {
      const auto forest = learning::RegressionForest::deserialize(std::move(bytes));
      // A forest that loads predicts (finite or not: the stored leaves say) for any input of its width.
      (void)forest->predict(Eigen::VectorXd::Zero(forest->inputDimension()));
    } else {
      const auto heuristic = learning::ForestHeuristic::deserialize(hand, std::move(bytes));
      (void)heuristic->coverageThreshold();
    }
  });
  return 0;
}
