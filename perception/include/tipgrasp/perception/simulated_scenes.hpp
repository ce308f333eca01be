#pragma once
/// Random tabletop scenes of catalog objects for the simulated Kinect, and recordings of them with ground
/// truth (the bundled datasets/scenes and the perception tests).

#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/simulated_kinect.hpp"

namespace tipgrasp::perception {

struct TabletopSceneOptions {
  /// Objects are placed with their centres in this rectangle around the world origin, metres.
  double region_x = 0.36, region_y = 0.30;
  /// Smallest gap between the footprints of two objects, metres (Euclidean clustering needs a gap).
  double min_gap = 0.03;
  int max_placement_tries = 500;
};

/// Each named object stands on the table (z = 0) with its longest side up, a random yaw about z and a random
/// place. Throws InvalidArgument if the objects do not fit the region after max_placement_tries.
SimulatedScene makeTabletopScene(const grasping::ObjectCatalog& catalog,
                                 const std::vector<std::string>& names, const TabletopSceneOptions& options,
                                 Rng& rng);

struct SimulatedRecordingOptions {
  CameraIntrinsics intrinsics = CameraIntrinsics::kinectV1();
  KinectNoiseOptions noise;
  /// Camera poses: distance to the scene centre (metres), elevation above the table (radians), azimuths
  /// (radians), one frame each, frame_period seconds apart.
  double distance = 0.9, elevation = 0.75;
  std::vector<double> azimuths = {-2.2, -1.57, -0.9};
  double frame_period = 1.0 / 30.0;
};

/// Renders one frame per azimuth and writes a recording with the ground truth (object ids and X_WO, labels).
Recording writeSimulatedRecording(const std::filesystem::path& folder, const SimulatedScene& scene,
                                  const SimulatedRecordingOptions& options, Rng& rng);

}  // namespace tipgrasp::perception
