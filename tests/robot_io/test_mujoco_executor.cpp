// Simulated execution in MuJoCo, against independent oracles: MuJoCo's own forward kinematics of the scene
// it compiled agrees with tipgrasp's arm and hand kinematics; a force-closure grasp of the box (Q1 > 0) lifts
// it with millimetres of slip; the same grasp without the thumb (two fingers on one side, Q1 = 0) drops it
// as it is lifted; the same request gives the same result to the bit.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdlib>
#include <cstring>

#include "arm_fixture.hpp"
#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/grasp_quality.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;
using namespace tipgrasp::robot_io;

struct Pick {
  ObjectModel object;
  Pose X_WO;
  PlanResult plan;
  PickPlaceMotion motion;
};

// The box on the table, an arm-aware grasp of it and its planned motion.
const Pick& boxPick() {
  static const Pick pick = [] {
    Pick p{fx().catalog.loadObject("box"), Pose::Identity(), {}, {}};
    p.X_WO = onTable(p.object, 0.05, -0.05, 0.4);
    PlannerOptions o = testOptions();
    // Only the pads may touch the box: in physics, any other link the validation lets touch it bears load.
    o.validation.other_link_penetration = 0.0005;
    o.scene.obstacles = tableOnlyScene(p.X_WO);
    const auto checker =
        std::make_shared<const ArmGraspChecker>(defaultCell(), fx().hand, fx().planner.validator());
    o.scene.arm = checker;
    o.scene.X_WO = p.X_WO;
    const Hfts hfts = Hfts::build(p.object);
    Rng rng(7);
    for (int i = 0; i < 8 && !p.motion.planned(); ++i) {
      p.plan = fx().planner.plan(p.object, hfts, o, rng);
      if (!p.plan.found()) continue;
      p.motion = planPickAndPlace(*checker, p.object, p.X_WO, p.plan.q, p.plan.X_OH, p.plan.contacts,
                                  o.scene.obstacles.get(), o.validation, {}, rng);
    }
    return p;
  }();
  return pick;
}

// MuJoCo's own compilation of a scene's MJCF text (through its virtual file system); null and `error` set
// if it refuses it.
mjModel* compileScene(const std::string& xml, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "s.xml", static_cast<int>(xml.size())) != 0) {
    error = "no room in the virtual file system";
    return nullptr;
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "s.xml")], xml.data(), xml.size());
  char message[1000] = "";
  mjModel* m = mj_loadXML("s.xml", vfs.get(), message, sizeof message);
  mj_deleteVFS(vfs.get());
  error = message;
  return m;
}

TEST(MujocoExecutor, ItsSceneHasTheArmAndHandKinematicsOfTipgrasp) {
  const auto& p = boxPick();
  ASSERT_TRUE(p.motion.planned());
  const MujocoExecutor executor(defaultCell(), fx().hand);
  const std::string xml = executor.sceneXml({{&p.object, p.X_WO}, {}, &p.motion});
  std::string error;
  mjModel* m = compileScene(xml, error);
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  Rng rng(2);
  const auto& cell = *defaultCell();
  kinematics::HandData data(fx().hand);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q_arm(cell.arm->numJoints());
    const Eigen::VectorXd q_hand = randomHand(rng, Eigen::Vector3d::Zero(), 0.1).first;
    for (int j = 0; j < q_arm.size(); ++j)
      q_arm[j] = rng.uniform(cell.arm->lowerLimits()[j], cell.arm->upperLimits()[j]);
    for (int j = 0; j < q_arm.size(); ++j)
      d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("arm_" + cell.arm->joints()[j].name).c_str())]] =
          q_arm[j];
    kinematics::forwardKinematics(fx().hand, q_hand, data);
    for (const auto& joint : fx().hand.joints())
      if (joint.type != kinematics::JointType::Fixed)
        d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("hand_" + joint.name).c_str())]] =
            data.joint_positions[&joint - &fx().hand.joints()[0]];
    mj_kinematics(m, d);
    const Pose X_WH = cell.X_WH(q_arm);
    for (std::size_t l = 0; l < fx().hand.links().size(); ++l) {
      const int b = mj_name2id(m, mjOBJ_BODY, ("hand_" + fx().hand.links()[l].name).c_str());
      const Pose X_WL = X_WH * data.X_HL[l];
      if (b < 0) continue;  // the root link is the body "hand_root"
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(d->xpos[3 * b + k], X_WL.translation()[k], 1e-9);
      for (int k = 0; k < 9; ++k) EXPECT_NEAR(d->xmat[9 * b + k], X_WL.linear()(k / 3, k % 3), 1e-9);
    }
  }
  // Mass from the density and the box's volume.
  const int object = mj_name2id(m, mjOBJ_BODY, "object_0");
  const Eigen::Vector3d size = p.object.boundingBoxMax() - p.object.boundingBoxMin();
  EXPECT_NEAR(m->body_mass[object], 400.0 * size.prod(), 1e-6 * 400.0 * size.prod());
  mj_deleteData(d);
  mj_deleteModel(m);
}

// An object of known mass (the catalog's cheezit: 411 g) weighs that in the scene, whatever the density.
TEST(MujocoExecutor, AnObjectOfKnownMassWeighsItsMass) {
  const auto& p = boxPick();
  const ObjectModel cheezit = fx().catalog.loadObject("cheezit");
  const MujocoExecutor executor(defaultCell(), fx().hand);
  const std::string xml =
      executor.sceneXml({{&p.object, p.X_WO}, {{&cheezit, onTable(cheezit, -0.1, 0.1, 0.0)}}, &p.motion});
  std::string error;
  mjModel* m = compileScene(xml, error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "object_1")], 0.411, 1e-12);
  mj_deleteModel(m);
}

TEST(MujocoExecutor, AForceClosureGraspLiftsTheBox) {
  const auto& p = boxPick();
  ASSERT_TRUE(p.motion.planned());
  EXPECT_GT(computeQ1(p.plan.contacts, p.object.centerOfMass(), {}).q1, 0.0);
  const MujocoExecutor executor(defaultCell(), fx().hand);
  const auto r = executor.execute({{&p.object, p.X_WO}, {}, &p.motion});
  // Untouched until the fingers close, then up 10 cm with millimetres of slip in the hand.
  EXPECT_LT(r.push_before_contact, 0.002);
  EXPECT_LT(r.lift_slip, 0.005);
  EXPECT_NE(r.outcome, ExecutionOutcome::TippedBeforeContact);
  EXPECT_EQ(r.reason.find("during the lift"), std::string::npos) << r.reason;
  EXPECT_GT(r.executed_s, p.motion.segmentStart(5));
  // The snapshots: the start, each segment's end as far as the run went, then "end" (or "stopped"); the arm
  // where the motion has it then (its tip within 3 mm of the motion's at the segment's end: one 1 ms step),
  // the object where the request put it until the fingers close.
  ASSERT_GE(r.snapshots.size(), 3u);
  EXPECT_EQ(r.snapshots.front().name, "start");
  EXPECT_EQ(r.snapshots.back().name, r.succeeded() ? "end" : "stopped");
  EXPECT_TRUE((r.snapshots.front().X_WO.at(0).matrix() - p.X_WO.matrix()).isZero(1e-9));
  const auto& cell = *defaultCell();
  for (std::size_t k = 1; k + 1 < r.snapshots.size(); ++k) {
    const auto& snap = r.snapshots[k];
    const auto& segment = p.motion.segments.at(k - 1);
    EXPECT_EQ(snap.name, segment.name);
    const double t_end = p.motion.segmentStart(static_cast<int>(k - 1)) + segment.duration();
    EXPECT_GE(snap.t, t_end - 1e-9);
    EXPECT_LT(snap.t, t_end + 0.0025);
    const Eigen::Vector3d tip = cell.X_WH(snap.q_arm).translation(),
                          planned = cell.X_WH(p.motion.at(t_end).q_arm).translation();
    EXPECT_LT((tip - planned).norm(), 0.003) << snap.name;
    if (segment.name == "preshape" || segment.name == "approach") {
      EXPECT_LT((snap.X_WO.at(0).translation() - p.X_WO.translation()).norm(), 0.002) << snap.name;
    }
  }
  // The same request, the same result to the bit.
  const auto again = executor.execute({{&p.object, p.X_WO}, {}, &p.motion});
  EXPECT_EQ(again.outcome, r.outcome);
  EXPECT_EQ(again.X_WO_final.matrix(), r.X_WO_final.matrix());
  EXPECT_EQ(again.lift_slip, r.lift_slip);
  EXPECT_EQ(again.executed_s, r.executed_s);
}

// The motion with the thumb (SDH axes 3 and 4) held open from the close on: the two fingers left press on
// one side of the box.
PickPlaceMotion withoutThumb(const PickPlaceMotion& m) {
  PickPlaceMotion out = m;
  Eigen::VectorXd q = m.q_hand_close;
  q.segment(3, 2) = m.q_hand_release.segment(3, 2);
  for (std::size_t s = 3; s < out.segments.size(); ++s) {
    auto& seg = out.segments[s];
    const double duration = seg.duration();
    seg.hand = kinematics::JointTrajectory::hold(q, duration);
  }
  return out;
}

// A ball resting on the table beside the pick, at four yaws, stays where it was while the arm picks the box
// (nothing touches it; the table's contacts carry rolling resistance, condim 6).
TEST(MujocoExecutor, ABallNobodyTouchesStaysWhereItRests) {
  const auto& p = boxPick();
  ASSERT_TRUE(p.motion.planned()) << p.motion.reason;
  const ObjectModel ball = fx().catalog.loadObject("ball");
  auto drift = [&](double yaw, const PhysicsOptions& o) {
    const Pose X_WBall = onTable(ball, -0.35, -0.3, yaw);  // a table corner away from the arm's path
    const MujocoExecutor executor(defaultCell(), fx().hand, o);
    const auto r = executor.execute({{&p.object, p.X_WO}, {{&ball, X_WBall}}, &p.motion});
    return (r.snapshots.back().X_WO.at(1).translation() - X_WBall.translation()).norm();
  };
  double worst = 0.0;
  for (double yaw : {0.3, 1.1, 2.0, 2.9}) worst = std::max(worst, drift(yaw, {}));
  EXPECT_LT(worst, 0.001);
}

TEST(MujocoExecutor, TheSameGraspWithoutItsThumbDropsTheBox) {
  const auto& p = boxPick();
  ASSERT_TRUE(p.motion.planned());
  std::vector<Contact> fingers{p.plan.contacts[0], p.plan.contacts[2]};
  EXPECT_EQ(computeQ1(fingers, p.object.centerOfMass(), {}).q1, 0.0);
  const auto motion = withoutThumb(p.motion);
  const MujocoExecutor executor(defaultCell(), fx().hand);
  const auto r = executor.execute({{&p.object, p.X_WO}, {}, &motion});
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(r.outcome, ExecutionOutcome::Slipped) << toString(r.outcome) << ": " << r.reason;
  // It slides out of the two fingers as it is lifted: gone 3 cm in the hand by the start of the carry.
  EXPECT_GT(r.lift_slip, 0.02);
  EXPECT_GT(std::max(r.lift_slip, r.carry_slip), 0.03);
  EXPECT_FALSE(r.in_bin);
}

TEST(MujocoExecutor, AnUnplannedMotionIsUnreachableAndRunsNothing) {
  const auto& p = boxPick();
  PickPlaceMotion none;
  none.status = MotionStatus::NoPathToBin;
  none.reason = "over the bin: object vs lid";
  const MujocoExecutor executor(defaultCell(), fx().hand);
  const auto r = executor.execute({{&p.object, p.X_WO}, {}, &none});
  EXPECT_EQ(r.outcome, ExecutionOutcome::Unreachable);
  EXPECT_NE(r.reason.find("no_path_to_bin: over the bin: object vs lid"), std::string::npos) << r.reason;
  EXPECT_EQ(r.executed_s, 0.0);
  PhysicsOptions bad;
  bad.contact_time_constant = 0.001;
  EXPECT_THROW(MujocoExecutor(defaultCell(), fx().hand, bad), InvalidArgument);
}

}  // namespace
