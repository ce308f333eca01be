// The planner with the arm of a cell: every grasp it returns is executable (IK at the grasp, a continuous
// approach and lift), re-checked by an independent, ten times finer check of the arm's and hand's boxes
// against the cell's (exact separating-axis depths, no FCL); an object out of reach gives no grasp and says
// why.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "arm_fixture.hpp"
#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/placement.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

// Follows a straight hand path in 1 mm steps (the checker's are 1 cm), each step's IK nearest the last.
std::vector<Eigen::VectorXd> finePath(const kinematics::Cell& cell, const Eigen::VectorXd& q_start,
                                      const Pose& X_WH, const Eigen::Vector3d& offset_W) {
  std::vector<Eigen::VectorXd> path{q_start};
  kinematics::ArmIkOptions o;
  o.max_solutions = 1;
  for (int i = 1; i <= 100; ++i) {
    Pose X = X_WH;
    X.translation() += offset_W * (i / 100.0);
    o.seed = path.back();
    const auto ik = kinematics::inverseKinematics(*cell.arm, cell.X_BT(X), o);
    EXPECT_TRUE(ik.solved()) << "step " << i;
    if (!ik.solved()) break;
    path.push_back(ik.solutions[0]);
  }
  return path;
}

PlannerOptions armOptions(const Pose& X_WO, const ArmCheckOptions& arm = {}) {
  PlannerOptions o = testOptions();
  o.scene.obstacles = tableOnlyScene(X_WO);
  o.scene.arm =
      std::make_shared<const ArmGraspChecker>(defaultCell(), fx().hand, fx().planner.validator(), arm);
  o.scene.X_WO = X_WO;
  return o;
}

TEST(ArmGrasps, EveryGraspTheArmAwarePlannerReturnsIsExecutableByAFinerIndependentCheck) {
  const auto& cell = *defaultCell();
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  Rng rng(28);
  int found = 0;
  for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
           {0.0, 0.0, 0.0}, {0.15, -0.15, 0.8}, {-0.18, 0.1, 2.0}, {0.1, 0.12, -1.2}}) {
    const Pose X_WO = onTable(object, x, y, yaw);
    const auto r = fx().planner.plan(object, hfts, armOptions(X_WO), rng);
    if (!r.found()) continue;
    ++found;
    ASSERT_TRUE(r.arm.has_value());
    ASSERT_TRUE(r.arm->executable());
    cell.arm->checkConfiguration(r.arm->q_grasp);
    // The arm puts the hand where the plan says.
    EXPECT_LT((cell.X_WH(r.arm->q_grasp).matrix() - (X_WO * r.X_OH).matrix()).cwiseAbs().maxCoeff(), 1e-9);
    // Approach (back along the palm's z) and lift, 1 mm steps: continuous, and no arm or hand box in the
    // cell's boxes deeper than the checker's allowances.
    const Pose X_WH = X_WO * r.X_OH;
    for (const Eigen::Vector3d& offset :
         {Eigen::Vector3d(-0.10 * X_WH.linear().col(2)), Eigen::Vector3d(0, 0, 0.10)}) {
      const auto path = finePath(cell, r.arm->q_grasp, X_WH, offset);
      for (std::size_t i = 1; i < path.size(); ++i) {
        EXPECT_LT((path[i] - path[i - 1]).cwiseAbs().maxCoeff(), 0.05) << "a jump at step " << i;
        EXPECT_LE(deepestBoxPenetration(cell, path[i], r.q), 0.002 + 1e-6) << "step " << i;
      }
    }
  }
  EXPECT_GE(found, 3);
}

TEST(ArmGrasps, AnObjectOutOfReachGivesNoGraspAndSaysWhy) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  Rng rng(3);
  PlannerOptions o = armOptions(onTable(object, 1.6, -1.2, 0.0));
  o.termination.max_restarts = 6;
  const auto r = fx().planner.plan(object, hfts, o, rng);
  EXPECT_FALSE(r.found());
  EXPECT_FALSE(r.arm.has_value());
  // The screen refuses every hand pose the arm cannot reach, before any hand is refined; a hand that got
  // past it (its pose moves in the refinement) is refused after.
  EXPECT_GT(r.stats.screen_arm_rejections, 0);
  EXPECT_EQ(r.stats.screen_arm_rejections, r.stats.screen_rejections);
  EXPECT_EQ(r.stats.refinements, r.stats.arm_failures[static_cast<int>(ArmCheckFailure::GraspUnreachable)]);
  for (const int n : r.stats.validation_failures) EXPECT_EQ(n, 0);
}

// A roof just above the object: grasps the arm-free planner finds from above are refused, naming the roof.
TEST(ArmGrasps, TheCheckerNamesWhatTheArmOrHandHits) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  const Pose X_WO = onTable(object, 0.0, 0.0, 0.0);
  auto roofed = std::make_shared<kinematics::Cell>(*defaultCell());
  roofed->obstacles.push_back(
      {"roof", Pose(Eigen::Translation3d(0, 0, object.size().z() + 0.12)), {0.5, 0.5, 0.02}});
  const ArmGraspChecker checker(roofed, fx().hand, fx().planner.validator());
  PlannerOptions free = testOptions();
  free.scene.obstacles = tableOnlyScene(X_WO);
  Rng rng(5);
  int refused = 0;
  for (int i = 0; i < 6; ++i) {
    const auto r = fx().planner.plan(object, hfts, free, rng);
    if (!r.found()) continue;
    const auto check = checker.check(object, X_WO, r.q, r.X_OH, free.scene.obstacles.get());
    if (check.executable()) continue;
    ++refused;
    if (check.failure == ArmCheckFailure::ArmCollisionAtGrasp ||
        check.failure == ArmCheckFailure::CollisionOnApproach ||
        check.failure == ArmCheckFailure::CollisionOnLift) {
      EXPECT_NE(check.collision.find("roof"), std::string::npos) << check.collision;
      EXPECT_GT(check.penetration, 0.002);
    }
  }
  EXPECT_GT(refused, 0);
  ArmCheckOptions bad;
  bad.approach_distance = -0.1;
  try {
    ArmGraspChecker(defaultCell(), fx().hand, fx().planner.validator(), bad);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ArmCheckOptions.approach_distance: expected m > 0, got -0.1"),
              std::string::npos)
        << e.what();
  }
}

// Resting on the table: the lowest vertex on z = 0, the longest side along W's z, the box's centre above
// (x, y), the yaw about z as asked.
// Standing objects rest on the end of their longest side (the toblerone on its triangular end); flat ones
// (the catalog's key, the prism laid flat) lie on their largest face: height the shortest side, the heavier
// side down, at least four corners on the table, not on an edge.
TEST(ArmGrasps, RestingPoseStandsTheObjectOnItsLongestSideOrLaysItFlat) {
  // The catalog's objects, and the Toblerone's prism laid flat (its centre of mass off mid-height).
  ObjectModelOptions flat;
  flat.rests_flat = true;
  const auto flat_prism = ObjectModel::fromMesh("flat prism", makeTriangularPrism(0.037, 0.21), flat);
  for (const std::string name : {"rivella", "cheezit", "toblerone", "key", "flat prism"}) {
    const auto object = name == "flat prism" ? flat_prism : fx().catalog.loadObject(name);
    const double height = object.restsFlat() ? object.size().minCoeff() : object.size().maxCoeff();
    for (const double yaw : {0.0, 1.0, -2.5}) {
      const Pose X_WO = restingPoseOnTable(object, 0.1, -0.05, yaw);
      const Eigen::Matrix3Xd V = X_WO * object.mesh().vertices;
      const Eigen::Vector3d lo = V.rowwise().minCoeff(), hi = V.rowwise().maxCoeff();
      EXPECT_NEAR(lo.z(), 0.0, 1e-12) << name;
      EXPECT_NEAR(hi.z() - lo.z(), height, 1e-9) << name;
      EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 0.1, 1e-9) << name;
      EXPECT_NEAR(0.5 * (lo.y() + hi.y()), -0.05, 1e-9) << name;
      EXPECT_LT((X_WO.linear() * X_WO.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      if (object.restsFlat()) {
        // The heavier side down: below mid-height (the key's, symmetric, at it).
        EXPECT_LE((X_WO * object.centerOfMass()).z(), 0.5 * height + 1e-12) << name;
        if (name == "flat prism") {
          EXPECT_LT((X_WO * object.centerOfMass()).z(), 0.4 * height);
        }
        int on_table = 0;
        for (Eigen::Index i = 0; i < V.cols(); ++i) on_table += V(2, i) < 1e-9;
        EXPECT_GE(on_table, 4) << name;
      }
    }
    // Yaw turns the placement about W's z: the up axis stays vertical, the pose differs by Rz(yaw).
    const Pose A = restingPoseOnTable(object, 0, 0, 0.0), B = restingPoseOnTable(object, 0, 0, 0.7);
    EXPECT_LT((B.linear() - Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix() * A.linear())
                  .norm(),
              1e-12);
  }
  EXPECT_TRUE(fx().catalog.loadObject("key").restsFlat());
  EXPECT_FALSE(fx().catalog.loadObject("toblerone").restsFlat());
  EXPECT_FALSE(fx().catalog.loadObject("cheezit").restsFlat());
}

// The table of tableOnlyScene against an object's mesh at random poses: its depth is the lowest vertex's
// below the table top (the box is convex: FCL's deepest triangle point is a vertex), 0 when every vertex is
// above; the quick rejection by the mesh's box changes no answer.
TEST(ArmGrasps, TheTablesDepthOfAMeshIsItsLowestVertexBelowTheTop) {
  const ObjectModel object = fx().catalog.loadObject("box");
  const auto scene = tableOnlyScene(Pose::Identity());
  const auto& mesh = object.mesh();
  Rng rng(5);
  int above = 0, below = 0;
  for (int i = 0; i < 200; ++i) {
    Pose X = Pose::Identity();
    X.linear() = tipgrasp::uniformRotation(rng).toRotationMatrix();
    X.translation() =
        tipgrasp::uniformVector3(rng, Eigen::Vector3d(-0.1, -0.1, 0.0), Eigen::Vector3d(0.1, 0.1, 0.2));
    double lowest = 1e9;
    for (Eigen::Index v = 0; v < mesh.vertices.cols(); ++v)
      lowest = std::min(lowest, (X * mesh.vertices.col(v)).z());
    const double depth = scene->penetration(*object.collisionGeometry(), X);
    if (lowest > 1e-9) {
      ++above;
      EXPECT_EQ(depth, 0.0) << "lowest vertex " << lowest;
    } else if (lowest < -1e-6) {
      ++below;
      EXPECT_NEAR(depth, -lowest, 1e-9);
    }
  }
  EXPECT_GT(above, 20);
  EXPECT_GT(below, 20);
}

}  // namespace
