// Tabletop segmentation on simulated scenes: object count, cluster IoU against the renderer's labels, the
// table plane against the camera pose, normals, and frames without data or without a table.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/segmentation.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

// IoU of each ground-truth object with the cluster that overlaps it most.
std::vector<double> bestIoU(const test::RenderedScene& s, const SegmentationResult& r) {
  std::vector<double> out;
  for (std::size_t k = 0; k < s.scene.objects.size(); ++k) {
    std::set<int> truth;
    for (std::size_t i = 0; i < s.rendered.labels.data.size(); ++i)
      if (s.rendered.labels.data[i] == k + 1) truth.insert(static_cast<int>(i));
    double best = 0;
    for (const auto& c : r.clusters) {
      std::size_t inter = 0;
      for (int p : c.pixels) inter += truth.count(p);
      best = std::max(
          best, static_cast<double>(inter) / static_cast<double>(truth.size() + c.pixels.size() - inter));
    }
    out.push_back(best);
  }
  return out;
}

// Share of each object's pixels that the other objects leave visible: the scene rendered exactly, against
// each object rendered alone.
std::vector<double> visibility(const test::RenderedScene& s) {
  KinectNoiseOptions off;
  off.enabled = false;
  Rng rng(1);
  const auto all = renderKinect(s.scene, s.intrinsics, s.X_WC, off, rng);
  std::vector<double> out;
  for (std::size_t k = 0; k < s.scene.objects.size(); ++k) {
    SimulatedScene alone = s.scene;
    alone.objects = {s.scene.objects[k]};
    const auto one = renderKinect(alone, s.intrinsics, s.X_WC, off, rng);
    const auto n_alone = std::count(one.labels.data.begin(), one.labels.data.end(), 1);
    const auto n_all =
        std::count(all.labels.data.begin(), all.labels.data.end(), static_cast<std::uint8_t>(k + 1));
    out.push_back(n_alone ? static_cast<double>(n_all) / static_cast<double>(n_alone) : 0.0);
  }
  return out;
}

TEST(Segmentation, FindsEveryVisibleObjectWithHighIoUOnSeededScenes) {
  const std::vector<std::vector<std::string>> scenes = {
      {"rivella", "box", "ball"}, {"cheezit", "jug", "glue"}, {"crayola", "box", "toblerone", "ball"}};
  int visible = 0;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto s = test::renderScene(scenes[i], 100 + i, -1.57 + 0.4 * static_cast<double>(i));
    const auto r = segmentTabletop(s.frame);
    ASSERT_EQ(r.status, SegmentationStatus::Ok) << r.reason;
    const auto iou = bestIoU(s, r);
    const auto vis = visibility(s);
    std::size_t expected_clusters = 0;
    for (std::size_t k = 0; k < iou.size(); ++k) {
      if (vis[k] < 0.7) continue;  // an object mostly hidden behind another may split or vanish
      ++visible;
      ++expected_clusters;
      EXPECT_GT(iou[k], 0.8) << scenes[i][k] << " in scene " << i << " (visible " << vis[k] << ")";
    }
    // Clusters with more than a handful of points are objects (slivers of occluded edges may remain).
    std::size_t big = 0;
    for (const auto& c : r.clusters) big += c.points_C.cols() >= 100;
    EXPECT_GE(big, expected_clusters) << "scene " << i;
    EXPECT_LE(big, scenes[i].size()) << "scene " << i;
  }
  EXPECT_GE(visible, 8);  // of 10: the scenes are not mostly occlusion
}

TEST(Segmentation, TablePlaneMatchesTheCameraPoseAndNormalsFaceTheCamera) {
  const auto s = test::renderScene({"box", "ball"}, 4);
  const auto r = segmentTabletop(s.frame);
  ASSERT_TRUE(r.table.has_value());
  // Ground truth: the table top z_W = 0 seen from X_WC: n_C = R_CW e_z, d = −n_C · p_C(origin_W).
  const Pose X_CW = s.X_WC.inverse();
  const Eigen::Vector3d n_true = X_CW.linear() * Eigen::Vector3d::UnitZ();
  const double d_true = -n_true.dot(X_CW.translation());
  EXPECT_GT(r.table->normal.dot(n_true), std::cos(1.0 * M_PI / 180));
  EXPECT_NEAR(r.table->d, d_true, 0.004);
  for (const auto& c : r.clusters)
    for (Eigen::Index i = 0; i < c.points_C.cols(); ++i) {
      EXPECT_NEAR(c.normals_C.col(i).norm(), 1.0, 1e-9);
      ASSERT_GE(c.normals_C.col(i).dot(-c.points_C.col(i)), 0.0);  // toward the camera: the outside
    }
}

TEST(Segmentation, NanHeavyFramesStillSegment) {
  auto s = test::renderScene({"rivella", "box"}, 5);
  // Knock out 60% of the returns at random, as a bad Kinect frame would.
  Rng rng(9);
  for (Eigen::Index i = 0; i < s.frame.points_C.cols(); ++i)
    if (rng.uniform01() < 0.6) s.frame.points_C.col(i).setConstant(std::numeric_limits<float>::quiet_NaN());
  const auto r = segmentTabletop(s.frame);
  ASSERT_EQ(r.status, SegmentationStatus::Ok) << r.reason;
  std::size_t big = 0;
  for (const auto& c : r.clusters) big += c.points_C.cols() >= 50;
  EXPECT_EQ(big, 2u);
}

// Mixed pixels at the object's silhouette, as a real Kinect writes them: each table pixel next to the box
// takes a depth halfway between the box's and its own. The filter drops them (and almost nothing of a clean
// frame); without it the box's cluster carries points centimetres off its surface.
TEST(Segmentation, FlyingPixelsAtDepthEdgesAreDropped) {
  auto s = test::renderScene({"box"}, 8, -1.57, /*noise=*/false);
  const auto clean = segmentTabletop(s.frame);
  ASSERT_EQ(clean.status, SegmentationStatus::Ok);
  EXPECT_LT(clean.flying_points, clean.valid_points / 200);
  const int w = s.frame.width, h = s.frame.height;
  const auto& labels = s.rendered.labels.data;
  Frame flying = s.frame;
  std::size_t injected = 0;
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const Eigen::Index i = static_cast<Eigen::Index>(v) * w + u;
      if (labels[static_cast<std::size_t>(i)] != 0 || !s.frame.points_C.col(i).allFinite()) continue;
      for (const Eigen::Index j : {i - 1, i + 1, i - w, i + w})
        if (labels[static_cast<std::size_t>(j)] == 1 && s.frame.points_C.col(j).allFinite()) {
          const float z = 0.5f * (s.frame.points_C(2, i) + s.frame.points_C(2, j));
          flying.points_C.col(i) *= z / s.frame.points_C(2, i);  // along the pixel's ray
          // Where the box stands on the table the two depths are alike and the mix stays on a surface;
          // behind the box's silhouette the table is far, and the mix hangs in free space.
          injected += s.frame.points_C(2, i) - s.frame.points_C(2, j) > 4 * 0.02 * z;
          break;
        }
    }
  ASSERT_GT(injected, 50u);
  const Pose X_OC = s.scene.objects[0].X_WO.inverse() * s.X_WC;
  const Eigen::Vector3d lo = s.scene.objects[0].mesh->vertices.rowwise().minCoeff(),
                        hi = s.scene.objects[0].mesh->vertices.rowwise().maxCoeff();
  // Points of the clusters farther than 1 cm outside the true box (its mesh's bounding box).
  auto strays = [&](const SegmentationResult& r) {
    int n = 0;
    for (const auto& c : r.clusters)
      for (Eigen::Index k = 0; k < c.points_C.cols(); ++k) {
        const Eigen::Vector3d q = X_OC * c.points_C.col(k);
        n += ((q - hi).array() > 0.01).any() || ((lo - q).array() > 0.01).any();
      }
    return n;
  };
  SegmentationOptions off;
  off.flying_pixel_jump = 0;
  const auto unfiltered = segmentTabletop(flying, off);
  const auto filtered = segmentTabletop(flying);
  ASSERT_EQ(filtered.status, SegmentationStatus::Ok);
  EXPECT_GT(filtered.flying_points, clean.flying_points + 0.9 * injected);
  EXPECT_GT(strays(unfiltered), 20);
  EXPECT_LE(strays(filtered), strays(clean) + 2);
}

// A cell's workspace box crops what stands outside it: three objects in a row along x, the box ending between
// the second and the third. The box is in the world frame: the frame's own camera pose places it, else the
// box's; a wrong camera pose puts every return outside and says so.
TEST(Segmentation, TheWorkspaceBoxCropsWhatStandsOutsideIt) {
  auto s = test::renderScene({"rivella", "box", "ball"}, 12, -1.57, /*noise=*/false);
  const double xs[] = {-0.15, 0.0, 0.16};
  for (int k = 0; k < 3; ++k) {
    auto& o = s.scene.objects[static_cast<std::size_t>(k)];
    const Eigen::Vector3d c = o.X_WO * o.mesh->vertices.rowwise().mean();
    o.X_WO.translation() += Eigen::Vector3d(xs[k] - c.x(), -c.y(), 0.0);
  }
  auto extent = [&](int k) {  // the object's x range in W
    const auto& o = s.scene.objects[static_cast<std::size_t>(k)];
    const Eigen::Matrix3Xd V = o.X_WO * o.mesh->vertices;
    return std::pair{V.row(0).minCoeff(), V.row(0).maxCoeff()};
  };
  ASSERT_GT(extent(2).first - extent(1).second, 0.02);
  const double cut = 0.5 * (extent(1).second + extent(2).first);
  Rng rng(13);
  KinectNoiseOptions quiet;
  quiet.enabled = false;
  s.rendered = renderKinect(s.scene, s.intrinsics, s.X_WC, quiet, rng);
  s.frame = depthToFrame(s.rendered.depth.data, s.intrinsics, s.rendered.color.data);
  auto centresX = [&](const SegmentationResult& r) {  // cluster centroids' x in W, big clusters only
    std::vector<double> out;
    for (const auto& c : r.clusters)
      if (c.points_C.cols() >= 100)
        out.push_back((s.X_WC * Eigen::Vector3d(c.points_C.rowwise().mean())).x());
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto all = segmentTabletop(s.frame);
  ASSERT_EQ(all.status, SegmentationStatus::Ok);
  ASSERT_EQ(centresX(all).size(), 3u);
  EXPECT_EQ(all.outside_workspace_points, 0u);

  SegmentationOptions boxed;
  boxed.workspace = WorkspaceBox{};
  boxed.workspace->X_WBox.translation() = Eigen::Vector3d(0.5 * (cut - 0.6), 0.0, 0.2);
  boxed.workspace->size = Eigen::Vector3d(cut + 0.6, 0.8, 0.46);  // x from −0.6 to the cut, z from −0.03
  boxed.workspace->X_WC = s.X_WC;
  const auto in_box = segmentTabletop(s.frame, boxed);
  ASSERT_EQ(in_box.status, SegmentationStatus::Ok) << in_box.reason;
  const auto kept = centresX(in_box);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_NEAR(kept[0], xs[0], 0.03);
  EXPECT_NEAR(kept[1], xs[1], 0.03);
  EXPECT_GT(in_box.outside_workspace_points, 500u);
  // The frame's own camera pose wins over the box's.
  Frame posed = s.frame;
  posed.X_WC = s.X_WC;
  SegmentationOptions stale = boxed;
  stale.workspace->X_WC = Pose::Identity();
  EXPECT_EQ(segmentTabletop(posed, stale).clusters.size(), in_box.clusters.size());
  // A camera pose nowhere near the truth: nothing is inside, and the reason says where to look.
  const auto lost = segmentTabletop(s.frame, stale);
  EXPECT_EQ(lost.status, SegmentationStatus::NoValidPoints);
  EXPECT_NE(lost.reason.find("workspace box"), std::string::npos) << lost.reason;
  SegmentationOptions empty = boxed;
  empty.workspace->size.z() = 0.0;
  EXPECT_THROW(segmentTabletop(s.frame, empty), InvalidArgument);
}

TEST(Segmentation, EmptyAndTablelessFramesGiveAReasonNotACrash) {
  Frame empty;
  EXPECT_EQ(segmentTabletop(empty).status, SegmentationStatus::NoValidPoints);
  auto s = test::renderScene({"box"}, 6);
  Frame nan = s.frame;
  nan.points_C.setConstant(std::numeric_limits<float>::quiet_NaN());
  const auto r = segmentTabletop(nan);
  EXPECT_EQ(r.status, SegmentationStatus::NoValidPoints);
  EXPECT_NE(r.reason.find("NaN"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.clusters.empty());
  // Only the object's points (no table in view): no plane holds 15% of the points... or the box's own face
  // does; either way the result must not invent a table under a box.
  Frame object_only = s.frame;
  for (std::size_t i = 0; i < s.rendered.labels.data.size(); ++i)
    if (s.rendered.labels.data[i] == 0)
      object_only.points_C.col(static_cast<Eigen::Index>(i)).setConstant(NAN);
  const auto t = segmentTabletop(object_only);
  if (t.status == SegmentationStatus::Ok) {
    EXPECT_TRUE(t.clusters.empty());  // a box face as the "table": nothing stands on it
  } else {
    EXPECT_EQ(t.status, SegmentationStatus::NoTable);
    EXPECT_FALSE(t.reason.empty());
  }
  SegmentationOptions bad;
  bad.voxel_size = -1;
  EXPECT_THROW(segmentTabletop(s.frame, bad), InvalidArgument);
}

}  // namespace
