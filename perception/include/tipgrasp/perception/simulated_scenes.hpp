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

/// An object that moves while the recording runs: at time t (seconds from the first frame) it has turned by
/// yaw_rate·t (rad/s) about the vertical through its bounding-box centre and slid by velocity_W·t (m/s).
/// Objects may pass through each other; nothing checks.
struct ObjectMotion {
  /// Index into the scene's objects.
  std::size_t object = 0;
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
};

struct SimulatedRecordingOptions {
  CameraIntrinsics intrinsics = CameraIntrinsics::kinectV1();
  KinectNoiseOptions noise;
  /// Camera poses: distance to the scene centre (metres), elevation above the table (radians), azimuths
  /// (radians), one frame each, frame_period seconds apart.
  double distance = 0.9, elevation = 0.75;
  std::vector<double> azimuths = {-2.2, -1.57, -0.9};
  double frame_period = 1.0 / 30.0;
  /// Frames per azimuth (the camera stands still between them), >= 1.
  int frames_per_view = 1;
  /// Moving objects; their per-frame poses are written with the frames.
  std::vector<ObjectMotion> motions;
};

/// The scene's objects at time t under `motions` (the scene itself at t = 0). Throws InvalidArgument for a
/// motion whose object index is out of range.
SimulatedScene sceneAt(const SimulatedScene& scene, const std::vector<ObjectMotion>& motions, double t);

/// Renders frames_per_view frames per azimuth and writes a recording with the ground truth (object ids and
/// X_WO, labels).
Recording writeSimulatedRecording(const std::filesystem::path& folder, const SimulatedScene& scene,
                                  const SimulatedRecordingOptions& options, Rng& rng);

}  // namespace tipgrasp::perception
