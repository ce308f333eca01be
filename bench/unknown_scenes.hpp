#pragma once
// The seeded scenes of the unknown-object benches (unknown_objects, unknown_picks): scene k holds the
// objects of kUnknownSceneSets[k mod 4], placed with Rng(500 + k), seen from azimuth −1.57 + 0.35 (k mod 3 −
// 1) by the simulated Kinect, written as a one-frame recording with its ground truth.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"

namespace tipgrasp::bench {

inline const std::vector<std::vector<std::string>> kUnknownSceneSets = {
    {"box", "jug", "cheezit"},
    {"rivella", "crayola", "glue"},
    {"toblerone", "box", "ball"},
    {"jug", "glue", "crayola", "rivella"}};

struct UnknownScene {
  perception::SimulatedScene scene;
  perception::Recording recording;
};

/// Scene k written to `dir` (emptied first).
inline UnknownScene writeUnknownScene(const grasping::ObjectCatalog& catalog, int k,
                                      const std::filesystem::path& dir) {
  const auto& names = kUnknownSceneSets[static_cast<std::size_t>(k) % kUnknownSceneSets.size()];
  Rng rng(500 + static_cast<std::uint64_t>(k));
  auto scene = perception::makeTabletopScene(catalog, names, {}, rng);
  perception::SimulatedRecordingOptions ro;
  ro.azimuths = {-1.57 + 0.35 * (k % 3 - 1)};
  std::filesystem::remove_all(dir);
  auto recording = perception::writeSimulatedRecording(dir, scene, ro, rng);
  return {std::move(scene), std::move(recording)};
}

/// The arguments "[SCENES] [FLAG]": the scene count (default 8) and whether FLAG was given.
inline int parseSceneArguments(int argc, char** argv, const std::string& flag, bool& flag_given) {
  int scenes = 8;
  flag_given = false;
  for (int i = 1; i < argc; ++i) {
    if (argv[i] == flag)
      flag_given = true;
    else
      scenes = std::atoi(argv[i]);
  }
  return scenes;
}

}  // namespace tipgrasp::bench
