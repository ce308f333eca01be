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

// The camera's position in the world and the horizontal axis of an object's frame that points most nearly
// along the line of sight to it.
int axisAlongTheView(const test::RenderedScene& s, const SimulatedObject& o) {
  Eigen::Vector3d view = o.X_WO * o.mesh->vertices.rowwise().mean() - s.X_WC.translation();
  view.z() = 0;
  int best = 0;
  double along = -1;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d axis = o.X_WO.linear().col(a);
    if (std::abs(axis.z()) > 0.5) continue;  // the vertical one
    if (std::abs(axis.dot(view.normalized())) > along) {
      along = std::abs(axis.dot(view.normalized()));
      best = a;
    }
  }
  return best;
}

TEST(Recognition, AModelWhereTheSensorSawFreeSpaceIsNotClaimed) {
  // The box at its true pose: (almost) none of its camera-facing surface is seen through. Lifted by 3 cm
  // its top floats above the real one and the upper part of its front over the table behind: the sensor
  // saw beyond them.
  auto s = test::renderScene({"box"}, 31, -1.2);
  const auto& box = library().model("box");
  const Pose X_CO_true = s.X_WC.inverse() * s.scene.objects[0].X_WO;
  EXPECT_LT(seenThroughShare(s.frame, box, X_CO_true), 0.02);
  Pose lifted = s.scene.objects[0].X_WO;
  lifted.translation().z() += 0.03;
  EXPECT_GT(seenThroughShare(s.frame, box, s.X_WC.inverse() * lifted), 0.2);
  // An unorganized cloud shows no free space: nothing to contradict.
  Frame cloud = s.frame;
  cloud.width = static_cast<int>(cloud.numPoints());
  cloud.height = 1;
  EXPECT_EQ(seenThroughShare(cloud, box, s.X_WC.inverse() * lifted), 0.0);

  // A box half as deep along the line of sight as the catalog's: every point the sensor sees of it lies on
  // the catalog box's surface with its front face there and covers most of its visible side, so fitness and
  // coverage accept it; but the catalog box's back half would stand where the sensor saw the table.
  TriangleMesh half = *s.scene.objects[0].mesh;
  const int a = axisAlongTheView(s, s.scene.objects[0]);
  const double mid = half.vertices.row(a).mean();
  half.vertices.row(a) = (half.vertices.row(a).array() - mid) * 0.5 + mid;
  s.scene.objects[0].mesh = std::make_shared<const TriangleMesh>(half);
  Rng rng(32);
  s.rendered = renderKinect(s.scene, s.intrinsics, s.X_WC, {}, rng);
  s.frame = depthToFrame(s.rendered.depth.data, s.intrinsics, s.rendered.color.data);
  RecognitionOptions blind;  // the same options without the free-space check
  blind.max_seen_through = 1.0;
  const auto blind_library = ObjectLibrary::build(test::catalog(), {"box"}, blind);
  const auto checked_library = ObjectLibrary::build(test::catalog(), {"box"});
  PerceptionOptions po;
  po.build_scene_map = false;
  const auto without = perceive(s.frame, &blind_library, po), with = perceive(s.frame, &checked_library, po);
  ASSERT_EQ(without.objects.size(), 1u);
  ASSERT_EQ(with.objects.size(), 1u);
  EXPECT_EQ(without.objects[0].recognition.id, "box")
      << "fitness " << without.objects[0].recognition.fitness << " coverage "
      << without.objects[0].recognition.coverage;
  EXPECT_EQ(with.objects[0].recognition.id, "unknown");
  EXPECT_GT(with.objects[0].recognition.seen_through, checked_library.options().max_seen_through);
  EXPECT_EQ(with.objects[0].recognition.best_candidate, "box");
}
