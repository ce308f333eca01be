// Writes the model_blob and memory_database seeds' learned models (docs/fuzzing.md): a small forest (2 trees,
// depth 4, on 300 samples of a 3-D function) as forest.bin, and R of the SDH (2 trees on 200 random
// configurations within its limits) as heuristic.bin, both as the memory stores them.
// Usage: fuzz_write_model_seeds DIR; then /usr/bin/python3 fuzz/make_seeds.py --models DIR.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace {

void write(const std::filesystem::path& file, const std::vector<char>& bytes) {
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  std::printf("%s: %zu bytes\n", file.c_str(), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tipgrasp;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  Rng rng(1);
  learning::RegressionForestOptions small;
  small.num_trees = 2;
  small.max_depth = 4;
  Eigen::MatrixXd X(3, 300), Y(2, 300);
  for (double& x : X.reshaped()) x = rng.uniform(-1.0, 1.0);
  Y.row(0) = X.row(0).array().sin() + X.row(1).array();
  Y.row(1) = X.row(2).array().square();
  write(dir / "forest.bin", learning::RegressionForest::train(X, Y, small, rng)->serialize());
  const auto hand = kinematics::HandModel::fromUrdfFile(std::filesystem::path(TIPGRASP_DATA_DIR) / "hands" /
                                                        "sdh" / "sdh.urdf");
  const Eigen::Index d = hand.numActuated();
  Eigen::MatrixXd manifold(d, 200);
  for (Eigen::Index j = 0; j < manifold.cols(); ++j)
    for (Eigen::Index k = 0; k < d; ++k)
      manifold(k, j) = rng.uniform(hand.lowerLimits()[k], hand.upperLimits()[k]);
  learning::ForestHeuristicOptions options;
  options.forest = small;
  write(dir / "heuristic.bin", learning::ForestHeuristic::trainR(hand, manifold, options, rng)->serialize());
  return 0;
}
