#include "tipgrasp/perception/simulated_scenes.hpp"

#include <algorithm>
#include <cmath>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

// Distinct, saturated colours for the objects.
std::array<std::uint8_t, 3> palette(std::size_t i) {
  static const std::array<std::array<std::uint8_t, 3>, 8> colours{{{200, 40, 40},
                                                                   {40, 160, 60},
                                                                   {40, 80, 200},
                                                                   {220, 180, 30},
                                                                   {160, 60, 180},
                                                                   {30, 170, 170},
                                                                   {230, 120, 30},
                                                                   {120, 120, 120}}};
  return colours[i % colours.size()];
}

}  // namespace

SimulatedScene makeTabletopScene(const grasping::ObjectCatalog& catalog,
                                 const std::vector<std::string>& names, const TabletopSceneOptions& o,
                                 Rng& rng) {
  SimulatedScene scene;
  struct Placed {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < names.size(); ++i) {
    grasping::ObjectModelOptions mo;
    mo.num_surface_samples = 100;  // only the mesh is needed
    const auto model = catalog.loadObject(names[i], mo);
    if (!model.hasMesh())
      throw InvalidArgument(
          describeMismatch("makeTabletopScene '" + names[i] + "'", "an object with a mesh", "a point cloud"));
    auto mesh = std::make_shared<TriangleMesh>(model.mesh());
    // Longest side up: rotate the mesh's longest bounding-box axis onto z.
    const Eigen::Vector3d size = model.size();
    Eigen::Index longest = 0;
    size.maxCoeff(&longest);
    Eigen::Matrix3d R_up = Eigen::Matrix3d::Identity();
    if (longest == 0) R_up = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    if (longest == 1) R_up = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_up;
    const Eigen::Matrix3Xd V = R * mesh->vertices;
    const Eigen::Vector3d lo = V.rowwise().minCoeff(), hi = V.rowwise().maxCoeff();
    const Eigen::Vector2d mid = 0.5 * (lo + hi).head<2>();
    double radius = 0;
    for (Eigen::Index k = 0; k < V.cols(); ++k) radius = std::max(radius, (V.col(k).head<2>() - mid).norm());
    bool ok = false;
    Eigen::Vector2d c;
    for (int t = 0; t < o.max_placement_tries && !ok; ++t) {
      // Drawn y, then x: the order GCC evaluated the two arguments in before the order was fixed
      // (random_geometry.hpp), so that every scene recorded since stays the scene of its seed.
      const double y = rng.uniform(-0.5 * o.region_y, 0.5 * o.region_y);
      const double x = rng.uniform(-0.5 * o.region_x, 0.5 * o.region_x);
      c = Eigen::Vector2d(x, y);
      ok = std::all_of(placed.begin(), placed.end(),
                       [&](const Placed& p) { return (p.c - c).norm() > p.r + radius + o.min_gap; });
    }
    if (!ok)
      throw InvalidArgument(describeMismatch(
          "makeTabletopScene", "objects that fit the placement region",
          "no free place for '" + names[i] + "' after " + std::to_string(o.max_placement_tries) + " tries"));
    placed.push_back({c, radius});
    SimulatedObject so;
    so.id = names[i];
    so.mesh = mesh;
    so.X_WO.linear() = R;
    so.X_WO.translation() = Eigen::Vector3d(c.x() - mid.x(), c.y() - mid.y(), -lo.z());
    so.color = palette(i);
    scene.objects.push_back(so);
  }
  return scene;
}

SimulatedScene sceneAt(const SimulatedScene& scene, const std::vector<ObjectMotion>& motions, double t) {
  SimulatedScene out = scene;
  for (const auto& m : motions) {
    if (m.object >= out.objects.size())
      throw InvalidArgument(describeMismatch("ObjectMotion::object",
                                             "an index below " + std::to_string(out.objects.size()),
                                             std::to_string(m.object)));
    auto& o = out.objects[m.object];
    const Eigen::Vector3d lo = o.mesh->vertices.rowwise().minCoeff(),
                          hi = o.mesh->vertices.rowwise().maxCoeff();
    Eigen::Vector3d c = o.X_WO * Eigen::Vector3d(0.5 * (lo + hi));
    c.z() = 0;
    Pose turn = Pose::Identity();
    turn.linear() = Eigen::AngleAxisd(m.yaw_rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    turn.translation() = c - turn.linear() * c + m.velocity_W * t;
    o.X_WO = turn * o.X_WO;
  }
  return out;
}

Recording writeSimulatedRecording(const std::filesystem::path& folder, const SimulatedScene& scene,
                                  const SimulatedRecordingOptions& o, Rng& rng) {
  if (o.frames_per_view < 1)
    throw InvalidArgument(describeMismatch("SimulatedRecordingOptions::frames_per_view", "at least 1",
                                           std::to_string(o.frames_per_view)));
  RecordingWriter writer(folder, o.intrinsics);
  double t = 0;
  for (double az : o.azimuths) {
    const Pose X_WC = lookAtCamera(Eigen::Vector3d(0, 0, 0.05), o.distance, o.elevation, az);
    for (int k = 0; k < o.frames_per_view; ++k) {
      const SimulatedScene now = o.motions.empty() ? scene : sceneAt(scene, o.motions, t);
      const RenderedFrame f = renderKinect(now, o.intrinsics, X_WC, o.noise, rng);
      std::vector<Pose> X_WO;
      if (!o.motions.empty())
        for (const auto& obj : now.objects) X_WO.push_back(obj.X_WO);
      writer.addFrame(t, f.depth, f.color, f.labels, X_WC, X_WO);
      t += o.frame_period;
    }
  }
  std::vector<GroundTruthObject> gt;
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    gt.push_back({scene.objects[i].id, static_cast<int>(i) + 1, scene.objects[i].X_WO});
  writer.setGroundTruth(gt, std::make_pair(Eigen::Vector3d(0, 0, 1), 0.0));
  writer.finish();
  return Recording::load(folder);
}

}  // namespace tipgrasp::perception
