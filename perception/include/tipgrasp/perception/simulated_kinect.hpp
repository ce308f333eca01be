#pragma once
/// A simulated Kinect v1: renders depth, colour and per-pixel object labels of meshes standing on a table,
/// seen from a camera pose, with the sensor's noise (Nguyen, Izadi, Lovell, "Modeling Kinect Sensor Noise for
/// Improved 3D Reconstruction and Tracking", 3DIMPVT 2012; Khoshelham & Elberink, Sensors 2012).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/perception/camera.hpp"
#include "tipgrasp/perception/rgbd_io.hpp"

namespace tipgrasp::perception {

struct SimulatedObject {
  std::string id;
  /// The object's mesh in its own frame, metres.
  std::shared_ptr<const TriangleMesh> mesh;
  /// The object in the world frame (table top z = 0, z up).
  Pose X_WO = Pose::Identity();
  std::array<std::uint8_t, 3> color{200, 60, 40};
};

struct SimulatedScene {
  std::vector<SimulatedObject> objects;
  /// Table top: a rectangle in z = 0 centred at the world origin, metres; the table is a slab this thick.
  double table_length = 1.2, table_width = 0.8, table_thickness = 0.03;
  std::array<std::uint8_t, 3> table_color{150, 120, 90};
};

/// Kinect v1 depth noise. Defaults are the published figures.
struct KinectNoiseOptions {
  bool enabled = true;
  /// Axial σ(z) = a + b (z − z0)² metres (Nguyen et al.).
  double axial_a = 0.0012, axial_b = 0.0019, axial_z0 = 0.4;
  /// Lateral σ in pixels (Nguyen et al.: 0.8 px, rising near grazing angles as 0.035 θ/(π/2 − θ)).
  double lateral_sigma_px = 0.8;
  /// Disparity quantization: depth z = fx·baseline / d with d in steps of 1/8 pixel (Khoshelham & Elberink).
  double baseline = 0.075;
  double disparity_step_px = 0.125;
  /// Working range, metres; outside it no return.
  double min_range = 0.5, max_range = 4.0;
  /// No return at a depth discontinuity larger than this (metres) to a 4-neighbour, with this probability.
  double edge_jump = 0.02;
  double edge_dropout_probability = 0.8;
  /// No return where the angle between the viewing ray and the surface normal exceeds this (radians, 78°),
  /// and with rising probability from grazing_start (radians, 65°).
  double grazing_angle = 1.3614, grazing_start = 1.1345;
};

struct RenderedFrame {
  DepthImage depth;   ///< millimetres, 0 = no return
  ColorImage color;   ///< Lambertian shading of the object colours
  LabelImage labels;  ///< 0 table or background, k = scene.objects[k − 1], where depth is valid
  /// Noise-free depth (metres, 0 = nothing), for tests of the noise model.
  std::vector<float> true_depth;
};

/// Renders the scene from camera pose X_WC (optical frame, z forward). Seeded: the same seed gives the same
/// frame. Throws InvalidArgument for a scene object without a mesh or with non-finite vertices.
RenderedFrame renderKinect(const SimulatedScene& scene, const CameraIntrinsics& intrinsics, const Pose& X_WC,
                           const KinectNoiseOptions& noise, Rng& rng);

/// A camera at `distance` metres from `target_W`, `elevation` radians above the table plane, `azimuth`
/// radians about z, looking at the target with the image's x axis parallel to the table.
Pose lookAtCamera(const Eigen::Vector3d& target_W, double distance, double elevation, double azimuth);

}  // namespace tipgrasp::perception
