// Recognition and pose of library objects on simulated scenes, scored by ADD-S against the ground truth;
// objects outside the library stay "unknown"; ADD-S itself against closed forms.
#include <gtest/gtest.h>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/perception/perceive.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

const ObjectLibrary& library() {
  static const auto lib = ObjectLibrary::build(
      test::catalog(), {"rivella", "box", "jug", "ball", "glue", "crayola", "cheezit", "toblerone"});
  return lib;
}

TEST(AddS, ClosedForms) {
  grasping::ObjectModelOptions o;
  o.num_surface_samples = 4000;
  const auto ball = grasping::ObjectModel::fromMesh("s", grasping::makeSphere(0.05), o);
  const Pose I = Pose::Identity();
  EXPECT_LT(addS(ball.surfacePoints(), I, I), 1e-9);
  // A sphere about its centre: any rotation is (up to sampling) the same surface.
  Pose R = Pose::Identity();
  R.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_LT(addS(ball.surfacePoints(), I, R), 0.003);
  // A translation t of a convex shape: each point's nearest neighbour is at most |t| away, and for a sphere
  // of radius r shifted by t << r the mean distance is ~ |t|/2 (the mean |cos| over the sphere).
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.01, 0, 0);
  const double a = addS(ball.surfacePoints(), I, T);
  EXPECT_LE(a, 0.01 + 1e-9);
  EXPECT_NEAR(a, 0.005, 0.0012);
  EXPECT_THROW(addS(Eigen::Matrix3Xd(3, 0), I, I), InvalidArgument);
}

TEST(Recognition, PosesWithinOneCentimetreAddSOnNinetyPercentOfObjects) {
  const std::vector<std::vector<std::string>> scenes = {{"rivella", "box", "ball"},
                                                        {"cheezit", "jug", "glue"},
                                                        {"crayola", "box", "toblerone", "ball"},
                                                        {"rivella", "glue", "cheezit"}};
  int total = 0, good = 0;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto s = test::renderScene(scenes[i], 200 + i, -2.2 + 0.5 * static_cast<double>(i));
    PerceptionOptions po;
    po.build_scene_map = false;
    const auto r = perceive(s.frame, &library(), po);
    ASSERT_EQ(r.segmentation.status, SegmentationStatus::Ok);
    const Pose X_CW = s.X_WC.inverse();
    for (std::size_t k = 0; k < s.scene.objects.size(); ++k) {
      ++total;
      const auto& truth = s.scene.objects[k];
      const Eigen::Vector3d c_true = X_CW * (truth.X_WO * truth.mesh->vertices.rowwise().mean());
      // The perceived object nearest the true one's centre.
      double best_d = 1e9, adds = 1e9;
      std::string id;
      for (const auto& o : r.objects) {
        const Eigen::Vector3d c = r.segmentation.clusters[o.cluster].points_C.rowwise().mean();
        if ((c - c_true).norm() < best_d) {
          best_d = (c - c_true).norm();
          id = o.recognition.id;
          if (id == truth.id) {
            const auto& pts = library().model(truth.id).surfacePoints();
            adds = addS(pts.leftCols(std::min<Eigen::Index>(3000, pts.cols())), X_CW * truth.X_WO,
                        o.recognition.X_CO);
          }
        }
      }
      EXPECT_EQ(id, truth.id) << "scene " << i;
      if (id == truth.id && adds < 0.01) ++good;
      RecordProperty(truth.id + "_" + std::to_string(i) + "_adds_cm", std::to_string(100 * adds));
    }
  }
  EXPECT_EQ(total, 13);
  EXPECT_GE(good, static_cast<int>(std::ceil(0.9 * total))) << good << " of " << total;
}

TEST(Recognition, ObjectsOutsideTheLibraryStayUnknownAndKeepTheirCloud) {
  // A library without the box and the ball: both clusters are "unknown", their points kept for planning.
  const auto lib = ObjectLibrary::build(test::catalog(), {"rivella", "cheezit"});
  const auto s = test::renderScene({"box", "ball"}, 7);
  PerceptionOptions po;
  po.build_scene_map = false;
  const auto r = perceive(s.frame, &lib, po);
  int big = 0;
  for (const auto& o : r.objects) {
    const auto& c = r.segmentation.clusters[o.cluster];
    if (c.points_C.cols() < 100) continue;
    ++big;
    EXPECT_EQ(o.recognition.id, "unknown");
    EXPECT_LT(o.recognition.fitness * o.recognition.coverage, 0.85);
    EXPECT_GT(c.points_C.cols(), 200);
  }
  EXPECT_EQ(big, 2);
  // No library at all: every cluster unknown; JSON in the documented shape.
  const auto none = perceive(s.frame, nullptr, po);
  const Json j = toJson(none);
  ASSERT_TRUE(j["objects"].is_array());
  for (const auto& o : j["objects"]) {
    EXPECT_EQ(o["id"], "unknown");
    EXPECT_EQ(o["X_CO"].size(), 4u);
    EXPECT_TRUE(o.contains("fitness") && o.contains("points"));
  }
  EXPECT_TRUE(j["table"]["normal"].is_array());
  EXPECT_TRUE(j["time_s"].contains("total"));
}

TEST(Recognition, SameSeedSamePose) {
  const auto s = test::renderScene({"glue", "box"}, 8);
  PerceptionOptions po;
  po.build_scene_map = false;
  const auto a = perceive(s.frame, &library(), po), b = perceive(s.frame, &library(), po);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_EQ(a.objects[k].recognition.id, b.objects[k].recognition.id);
    EXPECT_TRUE(a.objects[k].recognition.X_CO.isApprox(b.objects[k].recognition.X_CO, 1e-12));
  }
}

}  // namespace
