// A synthetic 4-fingertip hand: nothing in the kinematics or the grasp code may assume f = 3.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/grasp_code.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

TEST(FourFingerHand, LoadsWithTenActuatedJointsAndFourFingertips) {
  const auto& m = test::fourFinger();
  EXPECT_EQ(m.numFingertips(), 4);
  // 4 yaw + 4 pitch1 + 4 pitch2 + 1 slide = 13 movable, of which 3 are mimics.
  EXPECT_EQ(m.numActuated(), 10);
  const auto& f4_yaw = m.joints()[m.jointIndex("f4_yaw")];
  // f4_yaw = 0.5·f3_yaw + 0.05 and f3_yaw = −f1_yaw  =>  f4_yaw = −0.5·f1_yaw + 0.05.
  EXPECT_EQ(m.joints()[m.actuatedJoints()[f4_yaw.source]].name, "f1_yaw");
  EXPECT_DOUBLE_EQ(f4_yaw.multiplier, -0.5);
  EXPECT_DOUBLE_EQ(f4_yaw.offset, 0.05);
  EXPECT_EQ(m.joints()[m.jointIndex("f2_slide")].type, JointType::Prismatic);
  EXPECT_EQ(m.links()[m.linkIndex("f1_dist")].collision[0].type, CollisionShape::Type::Mesh);
  EXPECT_EQ(m.links()[m.linkIndex("f1_dist")].collision[0].mesh->numTriangles(), 12u);
}

TEST(FourFingerHand, MimicJointValuesFollowTheirSources) {
  const auto& m = test::fourFinger();
  HandData d(m);
  Rng rng(20);
  for (int t = 0; t < 50; ++t) {
    const Eigen::VectorXd q = sampleUniformConfiguration(m, rng);
    forwardKinematics(m, q, d);
    auto theta = [&](const char* n) { return d.joint_positions[m.jointIndex(n)]; };
    EXPECT_NEAR(theta("f3_yaw"), -theta("f1_yaw"), 1e-15);
    EXPECT_NEAR(theta("f4_yaw"), 0.5 * theta("f3_yaw") + 0.05, 1e-15);
    EXPECT_NEAR(theta("f4_pitch2"), 0.8 * theta("f4_pitch1") + 0.1, 1e-15);
  }
}

TEST(FourFingerHand, GraspCodeOfItsFingertipsHasTwelveEntriesAndIgnoresTheHandPose) {
  const auto& m = test::fourFinger();
  HandData d(m);
  Rng rng(21);
  const auto tips = fingertipContacts(m, sampleUniformConfiguration(m, rng), d);
  ASSERT_EQ(tips.size(), 4u);
  const auto code = computeGraspCode(tips);
  EXPECT_EQ(code.size(), 12u);
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() << 0.3, -0.2, 0.5;
  std::vector<Contact> moved;
  for (const auto& t : tips) moved.push_back(transform(X, t));
  EXPECT_LT((computeGraspCode(moved).values - code.values).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FourFingerHand, FreeSamplingWorks) {
  const auto& m = test::fourFinger();
  const SelfCollisionChecker checker(m);
  Rng rng(22);
  const auto r = sampleFreeConfigurations(m, checker, 500, rng);
  EXPECT_EQ(r.samples.cols(), 500);
  EXPECT_EQ(r.samples.rows(), 10);
}

}  // namespace
