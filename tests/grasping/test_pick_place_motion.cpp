// The pick-and-place motion of a planned grasp in the bundled cell, re-checked independently: sampled every
// millisecond, the arm's and hand's boxes (and the carried box) stay out of the cell's boxes (exact
// separating-axis depths, no FCL), finite-difference velocities and accelerations stay within the arm's and
// the SDH's limits, the hand is where the plan says at the grasp, the fingertips squeeze 1 mm past the
// contacts, and the object ends over the bin. A bin covered by a lid is refused and the lid named.
#include <gtest/gtest.h>

#include <tuple>

#include "arm_fixture.hpp"
#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

struct PlannedPick {
  ObjectModel object;
  Pose X_WO;
  PlanResult plan;
  ValidationOptions validation;
};

// The box resting on the table at (x, y, yaw), and an executable grasp of it.
PlannedPick plannedPick(double x, double y, double yaw, std::uint64_t seed) {
  PlannedPick p{fx().catalog.loadObject("box"), Pose::Identity(), {}, testOptions().validation};
  p.X_WO = onTable(p.object, x, y, yaw);
  PlannerOptions o = testOptions();
  o.scene.obstacles = tableOnlyScene(p.X_WO);
  o.scene.arm = std::make_shared<const ArmGraspChecker>(defaultCell(), fx().hand, fx().planner.validator());
  o.scene.X_WO = p.X_WO;
  const Hfts hfts = Hfts::build(p.object);
  Rng rng(seed);
  for (int i = 0; i < 4 && !p.plan.found(); ++i) p.plan = fx().planner.plan(p.object, hfts, o, rng);
  return p;
}

PickPlaceMotion motionOf(const PlannedPick& p, const std::shared_ptr<const kinematics::Cell>& cell,
                         std::uint64_t seed = 1) {
  const ArmGraspChecker checker(cell, fx().hand, fx().planner.validator());
  Rng rng(seed);
  const auto scene = tableOnlyScene(p.X_WO);
  return planPickAndPlace(checker, p.object, p.X_WO, p.plan.q, p.plan.X_OH, p.plan.contacts, scene.get(),
                          p.validation, {}, rng);
}

TEST(PickPlaceMotion, IsCollisionFreeWithinTheLimitsAndEndsOverTheBin) {
  const auto& cell = *defaultCell();
  const auto p = plannedPick(0.05, -0.05, 0.4, 7);
  ASSERT_TRUE(p.plan.found());
  const auto m = motionOf(p, defaultCell());
  ASSERT_TRUE(m.planned()) << toString(m.status) << ": " << m.reason;
  std::vector<std::string> names;
  for (const auto& s : m.segments) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"preshape", "to_pregrasp", "approach", "close", "lift", "to_bin",
                                             "release"}));
  // Starts at home with the hand open; at the end of the approach the hand is where the plan put it.
  EXPECT_LT((m.at(0.0).q_arm - cell.arm->homeConfiguration()).norm(), 1e-12);
  EXPECT_LT((m.at(0.0).q_hand - fx().hand.openConfiguration()).norm(), 1e-12);
  const auto at_grasp = m.at(m.segmentStart(3));
  EXPECT_LT((cell.X_WH(at_grasp.q_arm).matrix() - (p.X_WO * p.plan.X_OH).matrix()).cwiseAbs().maxCoeff(),
            1e-9);
  // The close: every fingertip 1 mm into the object along its contact normal.
  kinematics::HandData data(fx().hand);
  const auto tips0 = kinematics::fingertipContacts(fx().hand, p.plan.q, data);
  const auto tips1 = kinematics::fingertipContacts(fx().hand, m.q_hand_close, data);
  for (std::size_t i = 0; i < tips0.size(); ++i) {
    const Eigen::Vector3d n_H = p.plan.X_OH.linear().transpose() * p.plan.contacts[i].n;
    EXPECT_NEAR((tips1[i].p - tips0[i].p).dot(n_H), -0.001, 2e-4) << "fingertip " << i;
  }
  // Sampled every millisecond: limits by finite differences, boxes clear of the cell's boxes.
  const double dt = 1e-3;
  const auto& arm = *cell.arm;
  const auto& hand = fx().hand;
  double worst_v = 0.0, worst_a = 0.0, worst_depth = 0.0, worst_object = 0.0;
  const Eigen::Vector3d box_size = p.object.boundingBoxMax() - p.object.boundingBoxMin();
  const Eigen::Vector3d box_centre = 0.5 * (p.object.boundingBoxMax() + p.object.boundingBoxMin());
  const int steps = static_cast<int>(m.duration() / dt);
  for (int k = 1; k < steps; ++k) {
    const auto s0 = m.at((k - 1) * dt), s1 = m.at(k * dt), s2 = m.at((k + 1) * dt);
    worst_v = std::max(
        {worst_v, ((s1.q_arm - s0.q_arm) / dt).cwiseAbs().cwiseQuotient(arm.velocityLimits()).maxCoeff(),
         ((s1.q_hand - s0.q_hand) / dt).cwiseAbs().cwiseQuotient(hand.velocityLimits()).maxCoeff()});
    worst_a = std::max({worst_a,
                        ((s2.q_arm - 2 * s1.q_arm + s0.q_arm) / (dt * dt))
                            .cwiseAbs()
                            .cwiseQuotient(arm.accelerationLimits())
                            .maxCoeff(),
                        ((s2.q_hand - 2 * s1.q_hand + s0.q_hand) / (dt * dt))
                            .cwiseAbs()
                            .cwiseQuotient(hand.accelerationLimits())
                            .maxCoeff()});
    worst_depth = std::max(worst_depth, deepestBoxPenetration(cell, s1.q_arm, s1.q_hand));
    if (m.segments[static_cast<std::size_t>(s1.segment)].object_in_hand &&
        m.segments[s1.segment].name != "close" && m.segments[s1.segment].name != "lift") {
      Pose X_WB = cell.X_WH(s1.q_arm) * m.X_HO;
      X_WB.translation() = X_WB * box_centre;
      for (const auto& f : cell.fixedBoxes())
        worst_object = std::max(worst_object, boxIntoBox(box_size, X_WB, f.size, f.X_WBox));
    }
  }
  EXPECT_LE(worst_v, 1.0 + 1e-6);
  // Second differences across segment ends and profile switches smear the jumps of acceleration.
  EXPECT_LE(worst_a, 1.0 + 2e-2);
  EXPECT_LE(worst_depth, 0.002 + 1e-6);
  EXPECT_LE(worst_object, 0.002 + 1e-6);
  // Over the bin at the drop: the object's centre above the bin's inner footprint, its lowest point above the
  // rim.
  const auto drop = m.at(m.segmentStart(6));
  const Pose X_WObj = cell.X_WH(drop.q_arm) * m.X_HO;
  const Eigen::Vector3d c = X_WObj * p.object.centerOfMass();
  const Pose X_BinW = cell.bin.X_WBin.inverse();
  const Eigen::Vector3d c_bin = X_BinW * c;
  EXPECT_LT(std::abs(c_bin.x()), 0.5 * cell.bin.size.x() - cell.bin.wall);
  EXPECT_LT(std::abs(c_bin.y()), 0.5 * cell.bin.size.y() - cell.bin.wall);
  EXPECT_GT(c_bin.z(), cell.bin.size.z());
  EXPECT_GT(m.duration(), 1.0);
  EXPECT_GT(m.collision_checks, 100);
}

// The box's own surface samples as a cloud (the model an unknown object's completed cloud becomes): the
// same grasp at the same place gets a motion as the mesh does. Its closing fingers and its bottom resting on
// the table are measured by its points, as the validation measures a cloud, not by the octree voxels that
// stand up to their diagonal proud of them.
TEST(PickPlaceMotion, ACloudOfTheBoxSurfaceGetsTheMotionItsMeshGets) {
  const auto p = plannedPick(0.05, -0.05, 0.4, 7);
  ASSERT_TRUE(p.plan.found());
  ASSERT_TRUE(motionOf(p, defaultCell()).planned());
  PlannedPick cloud{ObjectModel::fromCloud("box_cloud", p.object.surfacePoints(), p.object.surfaceNormals()),
                    p.X_WO, p.plan, p.validation};
  ASSERT_FALSE(cloud.object.hasMesh());
  ASSERT_GT(cloud.object.cloudVoxelSize(), 0.0);
  const auto m = motionOf(cloud, defaultCell());
  EXPECT_TRUE(m.planned()) << toString(m.status) << ": " << m.reason;
}

TEST(PickPlaceMotion, TheSameSeedGivesTheSameMotion) {
  const auto p = plannedPick(-0.1, 0.05, -0.7, 9);
  ASSERT_TRUE(p.plan.found());
  const auto a = motionOf(p, defaultCell(), 3), b = motionOf(p, defaultCell(), 3);
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.duration(), b.duration());
  for (double t = 0.0; t < a.duration(); t += 0.1) EXPECT_EQ(a.at(t).q_arm, b.at(t).q_arm);
}

TEST(PickPlaceMotion, ALidOverTheBinIsNamed) {
  // A grasp whose motion the open cell allows (the dense re-check of the approach refuses some that the
  // planner's 1 cm steps pass: the status says so).
  auto p = plannedPick(0.05, -0.05, 0.4, 7);
  ASSERT_TRUE(p.plan.found());
  ASSERT_TRUE(motionOf(p, defaultCell()).planned());
  auto lidded = std::make_shared<kinematics::Cell>(*defaultCell());
  Pose X_WLid = lidded->bin.X_WBin;
  X_WLid.translation().z() += lidded->bin.size.z() + 0.05;
  lidded->obstacles.push_back(
      {"lid", X_WLid, {lidded->bin.size.x() + 0.1, lidded->bin.size.y() + 0.1, 0.02}});
  const auto m = motionOf(p, lidded);
  ASSERT_FALSE(m.planned());
  EXPECT_TRUE(m.status == MotionStatus::BinUnreachable || m.status == MotionStatus::NoPathToBin)
      << toString(m.status);
  EXPECT_NE(m.reason.find("lid"), std::string::npos) << m.reason;
  EXPECT_TRUE(m.segments.empty());
  MotionOptions bad;
  bad.max_point_step = 0.0;
  const ArmGraspChecker checker(defaultCell(), fx().hand, fx().planner.validator());
  Rng rng(1);
  try {
    planPickAndPlace(checker, p.object, p.X_WO, p.plan.q, p.plan.X_OH, p.plan.contacts, nullptr, {}, bad,
                     rng);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("MotionOptions.max_point_step: expected m > 0, got 0"),
              std::string::npos)
        << e.what();
  }
}

// A level carry turns the hand only about W's z on the way to the bin (sampled every 10 ms, the rotation from
// the lift's end stays about z), and with level_carry_only a motion either carries level or says it could
// not.
TEST(PickPlaceMotion, ALevelCarryTurnsTheHandOnlyAboutTheVertical) {
  const auto& cell = *defaultCell();
  int level = 0;
  for (const auto& [x, y, yaw, seed] : std::vector<std::tuple<double, double, double, int>>{
           {0.05, -0.05, 0.4, 7}, {-0.1, 0.05, -0.7, 9}, {0.12, -0.12, 2.0, 4}}) {
    const auto p = plannedPick(x, y, yaw, static_cast<std::uint64_t>(seed));
    ASSERT_TRUE(p.plan.found());
    const ArmGraspChecker checker(defaultCell(), fx().hand, fx().planner.validator());
    MotionOptions only_level;
    only_level.level_carry_only = true;
    Rng rng(1);
    const auto m = planPickAndPlace(checker, p.object, p.X_WO, p.plan.q, p.plan.X_OH, p.plan.contacts,
                                    tableOnlyScene(p.X_WO).get(), p.validation, only_level, rng);
    if (!m.planned()) {  // a grasp of the arm check alone may fail before the carry (the close, say)
      if (m.status == MotionStatus::NoPathToBin) {
        EXPECT_NE(m.reason.find("no level carry"), std::string::npos) << m.reason;
      }
      continue;
    }
    ASSERT_TRUE(m.level_carry);
    ++level;
    const double t0 = m.segmentStart(5), t1 = t0 + m.segments[5].duration();
    ASSERT_EQ(m.segments[5].name, "to_bin");
    const Eigen::Matrix3d R0 = cell.X_WH(m.at(t0).q_arm).linear();
    for (double t = t0; t <= t1; t += 0.01) {
      const Eigen::Matrix3d turn = cell.X_WH(m.at(t).q_arm).linear() * R0.transpose();
      EXPECT_NEAR(turn(2, 2), 1.0, 1e-3) << "t " << t;
    }
  }
  EXPECT_GE(level, 1);
}

// With SceneOptions::motion the planner returns only grasps whose whole motion plans: the motion it returns
// starts at home and reaches the grasp's hand pose, and an independent re-plan of the grasp's motion plans
// too. With the bin under a lid no grasp has a motion, and the planner says why it refused them.
TEST(PickPlaceMotion, WithTheMotionInThePlannerEveryGraspHasOne) {
  const auto& cell = *defaultCell();
  ObjectModel object = fx().catalog.loadObject("box");
  const Pose X_WO = onTable(object, -0.05, 0.08, 1.1);
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.scene.obstacles = tableOnlyScene(X_WO);
  o.scene.arm = std::make_shared<const ArmGraspChecker>(defaultCell(), fx().hand, fx().planner.validator());
  o.scene.X_WO = X_WO;
  o.scene.motion = MotionOptions{};
  for (std::uint64_t seed : {1, 2}) {
    Rng rng(seed);
    const auto r = fx().planner.plan(object, hfts, o, rng);
    ASSERT_TRUE(r.found()) << toString(r.status);
    ASSERT_TRUE(r.motion.has_value());
    ASSERT_TRUE(r.motion->planned()) << r.motion->reason;
    EXPECT_LT((r.motion->at(0.0).q_arm - cell.arm->homeConfiguration()).norm(), 1e-12);
    const auto at_grasp = r.motion->at(r.motion->segmentStart(3));
    EXPECT_LT((cell.X_WH(at_grasp.q_arm).matrix() - (X_WO * r.X_OH).matrix()).cwiseAbs().maxCoeff(), 1e-9);
    const ArmGraspChecker checker(defaultCell(), fx().hand, fx().planner.validator());
    Rng again(seed + 100);
    const auto m = planPickAndPlace(checker, object, X_WO, r.q, r.X_OH, r.contacts, o.scene.obstacles.get(),
                                    o.validation, {}, again);
    EXPECT_TRUE(m.planned()) << m.reason;
  }
  auto lidded = std::make_shared<kinematics::Cell>(cell);
  Pose X_WLid = lidded->bin.X_WBin;
  X_WLid.translation().z() += lidded->bin.size.z() + 0.05;
  lidded->obstacles.push_back(
      {"lid", X_WLid, {lidded->bin.size.x() + 0.1, lidded->bin.size.y() + 0.1, 0.02}});
  o.scene.arm = std::make_shared<const ArmGraspChecker>(lidded, fx().hand, fx().planner.validator());
  o.termination.max_restarts = 20;
  Rng rng(1);
  const auto r = fx().planner.plan(object, hfts, o, rng);
  EXPECT_FALSE(r.found());
  EXPECT_FALSE(r.motion.has_value());
  EXPECT_GT(r.stats.motion_failures[static_cast<int>(MotionStatus::BinUnreachable)] +
                r.stats.motion_failures[static_cast<int>(MotionStatus::NoPathToBin)],
            0);
  EXPECT_GT(r.stats.motion_time_s, 0.0);
  // A motion needs an arm.
  PlannerOptions no_arm = testOptions();
  no_arm.scene.motion = MotionOptions{};
  Rng rng2(1);
  try {
    fx().planner.plan(object, hfts, no_arm, rng2);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("PlannerOptions.scene.motion"), std::string::npos) << e.what();
  }
}

}  // namespace
