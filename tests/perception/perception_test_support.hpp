#pragma once
// Shared fixtures of the perception tests: the catalog, seeded tabletop scenes rendered by the simulated
// Kinect, and temporary folders.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"

namespace tipgrasp::perception::test {

inline const grasping::ObjectCatalog& catalog() {
  static const auto c =
      grasping::ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
  return c;
}

// The folders tempDir made, removed when the test program exits (a recording's frames are read from its
// folder while the test runs).
struct MadeFolders {
  std::vector<std::filesystem::path> folders;
  ~MadeFolders() {
    std::error_code ec;
    for (const auto& d : folders) std::filesystem::remove_all(d, ec);
  }
};

inline std::filesystem::path tempDir(const std::string& name) {
  static MadeFolders made;
  const auto d = std::filesystem::temp_directory_path() /
                 ("tipgrasp_perception_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  made.folders.push_back(d);
  return d;
}

struct RenderedScene {
  SimulatedScene scene;
  Pose X_WC;
  CameraIntrinsics intrinsics;
  RenderedFrame rendered;
  Frame frame;
};

/// A seeded scene of `names` seen from (distance, elevation, azimuth) by the simulated Kinect.
inline RenderedScene renderScene(const std::vector<std::string>& names, std::uint64_t seed,
                                 double azimuth = -1.57, bool noise = true, double distance = 0.9,
                                 double elevation = 0.75) {
  RenderedScene s;
  Rng rng(seed);
  s.scene = makeTabletopScene(catalog(), names, {}, rng);
  s.X_WC = lookAtCamera(Eigen::Vector3d(0, 0, 0.05), distance, elevation, azimuth);
  KinectNoiseOptions n;
  n.enabled = noise;
  s.rendered = renderKinect(s.scene, s.intrinsics, s.X_WC, n, rng);
  s.frame = depthToFrame(s.rendered.depth.data, s.intrinsics, s.rendered.color.data);
  return s;
}

}  // namespace tipgrasp::perception::test
