// The simulated Kinect: exact depth against ray-plane intersection, the noise model's statistics, range
// limits, labels, seeds.
#include <gtest/gtest.h>

#include <cmath>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

// A camera straight above the table looking down from height h.
Pose topDown(double h) {
  Pose X_WC = Pose::Identity();
  X_WC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // x right, y down the image, z (optical axis) down
  X_WC.translation() = Eigen::Vector3d(0, 0, h);
  return X_WC;
}

TEST(SimulatedKinect, NoiseFreeDepthIsTheRayPlaneIntersection) {
  SimulatedScene scene;  // table only
  CameraIntrinsics k;
  Rng rng(1);
  KinectNoiseOptions off;
  off.enabled = false;
  // An oblique camera: depth varies over the image; the oracle is the closed-form ray-plane intersection.
  const Pose X_WC = lookAtCamera(Eigen::Vector3d::Zero(), 1.0, 0.8, 0.3);
  const auto f = renderKinect(scene, k, X_WC, off, rng);
  int checked = 0;
  for (int v = 0; v < k.height; v += 7)
    for (int u = 0; u < k.width; u += 7) {
      const Eigen::Vector3d ray_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1 along the ray
      const Eigen::Vector3d ray_W = X_WC.linear() * ray_C, o = X_WC.translation();
      const double z = -o.z() / ray_W.z();  // camera depth where the ray meets z_W = 0
      const Eigen::Vector3d hit = o + z * ray_W;
      const auto i = static_cast<std::size_t>(v) * k.width + u;
      const bool on_table = std::abs(hit.x()) < 0.59 && std::abs(hit.y()) < 0.39 && z > 0;
      if (!on_table) continue;
      ASSERT_GT(f.depth.data[i], 0) << u << "," << v;
      EXPECT_NEAR(0.001 * f.depth.data[i], z, 0.0006) << u << "," << v;  // mm rounding
      ++checked;
    }
  EXPECT_GT(checked, 2000);
}

TEST(SimulatedKinect, AxialNoiseAndQuantizationMatchTheModel) {
  SimulatedScene scene;
  CameraIntrinsics k;
  KinectNoiseOptions n;
  for (double h : {1.0, 2.0}) {
    Rng rng(7);
    const auto f = renderKinect(scene, k, topDown(h), n, rng);
    // Central pixels (no grazing angle, no edge): residual statistics against h.
    double sum = 0, sum2 = 0;
    int count = 0;
    for (int v = 200; v < 280; ++v)
      for (int u = 280; u < 360; ++u) {
        const auto d = f.depth.data[static_cast<std::size_t>(v) * k.width + u];
        ASSERT_GT(d, 0);
        const double r = 0.001 * d - h;
        sum += r;
        sum2 += r * r;
        ++count;
      }
    const double mean = sum / count, sd = std::sqrt(sum2 / count - mean * mean);
    // Expected: axial σ(z) and the disparity step's uniform error (step in depth z² s / (f b)), both through
    // the millimetre rounding.
    const double sigma_axial = 0.0012 + 0.0019 * (h - 0.4) * (h - 0.4);
    const double step = h * h * n.disparity_step_px / (k.fx * n.baseline);
    const double expected = std::sqrt(sigma_axial * sigma_axial + step * step / 12 + 1e-6 / 12);
    EXPECT_NEAR(sd, expected, 0.2 * expected) << "h = " << h;
    EXPECT_LT(std::abs(mean), 0.5 * expected) << "h = " << h;
  }
}

TEST(SimulatedKinect, NoReturnOutsideTheRangeOrPastTheEdges) {
  SimulatedScene scene;
  CameraIntrinsics k;
  KinectNoiseOptions n;
  Rng rng(2);
  const auto far = renderKinect(scene, k, topDown(4.5), n, rng);
  for (auto d : far.depth.data) ASSERT_EQ(d, 0);  // beyond 4 m
  const auto near = renderKinect(scene, k, topDown(0.4), n, rng);
  for (auto d : near.depth.data) ASSERT_EQ(d, 0);  // closer than 0.5 m
  // A box on the table: at its silhouette most pixels lose their return (depth jump > 2 cm).
  scene.objects.push_back(
      {"box", std::make_shared<TriangleMesh>(grasping::makeBox({0.1, 0.1, 0.1})), Pose::Identity()});
  scene.objects[0].X_WO.translation() = Eigen::Vector3d(0, 0, 0.05);
  const auto f = renderKinect(scene, k, topDown(1.0), n, rng);
  KinectNoiseOptions off;
  off.enabled = false;
  const auto exact = renderKinect(scene, k, topDown(1.0), off, rng);
  int edges = 0, edge_missing = 0, labelled = 0, top = 0;
  for (int v = 1; v < k.height - 1; ++v)
    for (int u = 1; u < k.width - 1; ++u) {
      const auto i = static_cast<std::size_t>(v) * k.width + u;
      const float z = exact.true_depth[i];
      const bool edge = std::abs(exact.true_depth[i + 1] - z) > 0.02 ||
                        std::abs(exact.true_depth[i - 1] - z) > 0.02 ||
                        std::abs(exact.true_depth[i + k.width] - z) > 0.02 ||
                        std::abs(exact.true_depth[i - k.width] - z) > 0.02;
      if (edge) {
        ++edges;
        edge_missing += f.depth.data[i] == 0;
      }
      if (exact.labels.data[i] == 1) {
        ++labelled;
        top += std::abs(exact.true_depth[i] - 0.9f) < 1e-4f;  // the box top, 10 cm above the table
      }
    }
  EXPECT_GT(edges, 300);
  EXPECT_GT(static_cast<double>(edge_missing) / edges, 0.6);
  // The box top: 10 cm square at 0.9 m: (525 · 0.1 / 0.9)² ≈ 3400 pixels.
  EXPECT_NEAR(top, 3403, 150);
  EXPECT_LT(labelled - top, 0.02 * top);  // back-facing sides win only at a few silhouette pixels
}

TEST(SimulatedKinect, SameSeedSameFrame) {
  const auto a = test::renderScene({"box", "rivella"}, 11), b = test::renderScene({"box", "rivella"}, 11);
  EXPECT_EQ(a.rendered.depth.data, b.rendered.depth.data);
  EXPECT_EQ(a.rendered.labels.data, b.rendered.labels.data);
  const auto c = test::renderScene({"box", "rivella"}, 12);
  EXPECT_NE(a.rendered.depth.data, c.rendered.depth.data);
}

TEST(SimulatedKinect, BadScenesAreRefused) {
  SimulatedScene scene;
  scene.objects.push_back({"nothing", nullptr, Pose::Identity()});
  Rng rng(1);
  EXPECT_THROW(renderKinect(scene, CameraIntrinsics{}, topDown(1), {}, rng), InvalidArgument);
  EXPECT_THROW(renderKinect(SimulatedScene{}, CameraIntrinsics{0, 0, 1, 1, 0, 0}, topDown(1), {}, rng),
               InvalidArgument);
  // Objects that do not fit the placement region.
  TabletopSceneOptions tight;
  tight.region_x = tight.region_y = 0.01;
  tight.max_placement_tries = 20;
  EXPECT_THROW(makeTabletopScene(test::catalog(), {"cheezit", "cheezit", "cheezit"}, tight, rng),
               InvalidArgument);
}

}  // namespace
