// The scene map and scene obstacles: closed-form penetrations, which voxels a grasp must avoid, the table
// half-space in the object frame, and grasps planned on perceived objects that stay clear of the table.
#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"
#include "tipgrasp/perception/perceive.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;
using grasping::SceneObstacles;
using grasping::SolidHalfSpace;

Pose at(double x, double y, double z) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(SceneObstacles, HalfSpaceAndVoxelPenetrationsInClosedForm) {
  const SceneObstacles table(Eigen::Matrix3Xd(3, 0), 0.01, SolidHalfSpace{Eigen::Vector3d(0, 0, 2), 0.0});
  const fcl::Boxd box(0.02, 0.02, 0.02);
  EXPECT_NEAR(table.penetration(box, at(0, 0, 0.005)), 0.005, 1e-9);  // bottom face at −5 mm
  EXPECT_EQ(table.penetration(box, at(0, 0, 0.02)), 0.0);
  EXPECT_NEAR(table.tableInSceneFrame()->normal.norm(), 1.0, 1e-12);  // normalized
  // One voxel, the cell [0.10, 0.11) x [0, 0.01) x [0.05, 0.06) of the 1 cm grid (centre given).
  Eigen::Matrix3Xd centres(3, 1);
  centres << 0.105, 0.005, 0.055;
  const SceneObstacles voxels(centres, 0.01, std::nullopt);
  EXPECT_EQ(voxels.numVoxels(), 1u);
  EXPECT_EQ(voxels.penetration(box, at(0.0, 0.0, 0.05)), 0.0);
  EXPECT_EQ(voxels.penetration(box, at(0.089, 0.0, 0.05)), 0.0);  // box up to x = 0.099: 1 mm apart
  EXPECT_GT(voxels.penetration(box, at(0.093, 0.0, 0.05)), 0.0);  // up to 0.103: 3 mm in
  EXPECT_THROW(SceneObstacles(centres, 0.0, std::nullopt), InvalidArgument);
  centres(0, 0) = NAN;
  EXPECT_THROW(SceneObstacles(centres, 0.01, std::nullopt), InvalidArgument);
  EXPECT_THROW(SceneObstacles(Eigen::Matrix3Xd(3, 0), 0.01, SolidHalfSpace{Eigen::Vector3d::Zero(), 0}),
               InvalidArgument);
}

TEST(SceneMap, ObstaclesOfAnObjectAreTheOthersAndTheTableInItsFrame) {
  const auto s = test::renderScene({"box", "ball", "rivella"}, 21);
  const auto seg = segmentTabletop(s.frame);
  ASSERT_EQ(seg.status, SegmentationStatus::Ok);
  const SceneMap map(seg);
  EXPECT_GT(map.occupiedVoxels(), 500u);
  Pose X_CO = Pose::Identity();
  X_CO.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  X_CO.translation() = seg.clusters[0].points_C.rowwise().mean();
  const auto obstacles = map.obstaclesFor(0, X_CO);
  const auto table_O = obstacles.tableInObjectFrame();
  ASSERT_TRUE(table_O.has_value());
  // The table plane, carried into the object frame, holds the table's points.
  for (Eigen::Index i = 0; i < seg.table_points_C.cols(); i += 50) {
    const Eigen::Vector3d p_O = X_CO.inverse() * Eigen::Vector3d(seg.table_points_C.col(i));
    EXPECT_NEAR(table_O->normal.dot(p_O) + table_O->d, seg.table->distance(seg.table_points_C.col(i)), 1e-9);
  }
  // No obstacle voxel is the object's own, and the other clusters' points are covered by obstacle voxels.
  const fcl::Sphered probe(0.002);
  for (Eigen::Index i = 0; i < seg.clusters[0].points_C.cols(); i += 5) {
    const Eigen::Vector3d p_O = X_CO.inverse() * Eigen::Vector3d(seg.clusters[0].points_C.col(i));
    Pose X = Pose::Identity();
    X.translation() = p_O;
    // Its own points may lie on the table (the half-space) only within the segmentation's height.
    if (seg.table->distance(seg.clusters[0].points_C.col(i)) < 0.012) continue;
    EXPECT_EQ(obstacles.penetration(probe, X), 0.0) << i;
  }
  int covered = 0, probed = 0;
  for (std::size_t k = 1; k < seg.clusters.size(); ++k)
    for (Eigen::Index i = 0; i < seg.clusters[k].points_C.cols(); i += 5) {
      // Near the table the half-space stands in for the voxels.
      if (seg.table->distance(seg.clusters[k].points_C.col(i)) < 0.02) continue;
      Pose X = Pose::Identity();
      X.translation() = X_CO.inverse() * Eigen::Vector3d(seg.clusters[k].points_C.col(i));
      ++probed;
      covered += obstacles.penetration(probe, X) > 0;
    }
  EXPECT_GT(probed, 50);
  EXPECT_GT(static_cast<double>(covered) / probed, 0.97);
  EXPECT_THROW(map.obstaclesFor(seg.clusters.size(), X_CO), InvalidArgument);
  const auto dir = test::tempDir("map");
  map.save(dir / "scene.bt");
  EXPECT_GT(std::filesystem::file_size(dir / "scene.bt"), 100u);
  std::filesystem::remove_all(dir);
}

struct Planning {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  std::shared_ptr<const learning::KdTreeHeuristic> heuristic = learning::KdTreeHeuristic::loadOrBuild(
      hand, checker, learning::KdTreeHeuristicOptions{20000, 1, 10.0}, grasping::defaultCacheDirectory());
  grasping::GraspPlanner planner{hand, checker, *heuristic};
};

// Lowest signed distance to the table plane (camera frame) over the corners of every link's collision box
// and the surface of its cylinders/spheres (sampled): an oracle independent of FCL.
double lowestHandPoint(const kinematics::HandModel& hand, const Eigen::VectorXd& q, const Pose& X_CH,
                       const TablePlane& table) {
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  double lowest = 1e9;
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    for (const auto& s : hand.links()[l].collision) {
      const Pose X_CS = X_CH * data.X_HL[l] * s.X_LS;
      std::vector<Eigen::Vector3d> pts;
      if (s.type == kinematics::CollisionShape::Type::Box) {
        for (int c = 0; c < 8; ++c)
          pts.push_back(0.5 * Eigen::Vector3d((c & 1 ? 1 : -1) * s.size.x(), (c & 2 ? 1 : -1) * s.size.y(),
                                              (c & 4 ? 1 : -1) * s.size.z()));
      } else if (s.type == kinematics::CollisionShape::Type::Sphere) {
        // lowest point of a sphere: centre minus radius along the normal
        lowest = std::min(lowest, table.distance(X_CS.translation()) - s.size.x());
      } else if (s.type == kinematics::CollisionShape::Type::Cylinder) {
        for (int a = 0; a < 32; ++a)
          for (double z : {-0.5, 0.5})
            pts.emplace_back(s.size.x() * std::cos(a * M_PI / 16), s.size.x() * std::sin(a * M_PI / 16),
                             z * s.size.y());
      } else if (s.mesh) {
        for (Eigen::Index i = 0; i < s.mesh->vertices.cols(); ++i) pts.push_back(s.mesh->vertices.col(i));
      }
      for (const auto& p : pts) lowest = std::min(lowest, table.distance(X_CS * p));
    }
  return lowest;
}

TEST(SceneMap, GraspsPlannedOnPerceivedObjectsStayClearOfTheTable) {
  static const Planning p;
  const auto lib = ObjectLibrary::build(test::catalog(), {"box", "ball", "rivella"});
  const auto s = test::renderScene({"box", "ball"}, 31);
  const auto r = perceive(s.frame, &lib);
  ASSERT_TRUE(r.scene_map.has_value());
  int found = 0, checked = 0;
  for (const auto& o : r.objects) {
    if (o.recognition.id == "unknown") continue;
    ++checked;
    const auto& object = lib.model(o.recognition.id);
    const auto hfts = grasping::Hfts::build(object);
    grasping::PlannerOptions opt;
    opt.termination.time_limit = 30.0;
    opt.termination.max_restarts = 150;
    opt.scene.obstacles =
        std::make_shared<SceneObstacles>(r.scene_map->obstaclesFor(o.cluster, o.recognition.X_CO));
    Rng rng(3);
    for (int g = 0; g < 3; ++g) {
      const auto plan = p.planner.plan(object, hfts, opt, rng);
      if (!plan.found()) continue;
      ++found;
      const Pose X_CH = o.recognition.X_CO * plan.X_OH;
      // No contact within the clearance of the table: a fingertip there would put its finger into it.
      const auto table_O = opt.scene.obstacles->tableInObjectFrame();
      for (const auto& c : plan.contacts)
        EXPECT_GE(table_O->normal.dot(c.p) + table_O->d, opt.scene.table_contact_clearance - 1e-12);
      EXPECT_GT(lowestHandPoint(p.hand, plan.q, X_CH, *r.segmentation.table),
                -opt.validation.scene_penetration - 1e-4)
          << o.recognition.id << " grasp " << g;
    }
  }
  EXPECT_EQ(checked, 2);
  EXPECT_GE(found, 3);  // the property under test is of found grasps; at least half of the plans find one
  // Without the scene, some grasps on these table-standing objects go through the table: the check matters.
  int through = 0;
  for (const auto& o : r.objects) {
    if (o.recognition.id != "box") continue;
    const auto& object = lib.model("box");
    const auto hfts = grasping::Hfts::build(object);
    grasping::PlannerOptions opt;
    opt.termination.time_limit = 30.0;
    opt.termination.max_restarts = 150;
    Rng rng(3);
    for (int g = 0; g < 10; ++g) {
      const auto plan = p.planner.plan(object, hfts, opt, rng);
      if (plan.found() &&
          lowestHandPoint(p.hand, plan.q, o.recognition.X_CO * plan.X_OH, *r.segmentation.table) < -0.005)
        ++through;
    }
  }
  EXPECT_GT(through, 0);
}

}  // namespace
