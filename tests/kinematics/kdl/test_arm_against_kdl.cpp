// The arm's forward and inverse kinematics against Orocos KDL: kdl_parser builds its own chain from the
// same URDF; KDL's numeric IK (Levenberg–Marquardt), where it converges, must land on one of the analytic
// solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

const std::string kUrdf = std::string(TIPGRASP_DATA_DIR) + "/arms/kr5/kr5.urdf";

Pose toPose(const KDL::Frame& F) {
  Pose X = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = F.M(r, c);
    X.translation()[r] = F.p[r];
  }
  return X;
}

KDL::Chain kr5Chain() {
  KDL::Tree tree;
  EXPECT_TRUE(kdl_parser::treeFromFile(kUrdf, tree));
  KDL::Chain chain;
  EXPECT_TRUE(tree.getChain("base_link", "tool0", chain));
  return chain;
}

Eigen::VectorXd randomConfiguration(const ArmModel& arm, Rng& rng) {
  Eigen::VectorXd q(arm.numJoints());
  for (int k = 0; k < arm.numJoints(); ++k) q[k] = rng.uniform(arm.lowerLimits()[k], arm.upperLimits()[k]);
  return q;
}

// Joint vectors equal modulo 2π per joint (C++17 here for the ROS headers: no std::numbers).
double angularDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double worst = 0.0;
  for (int k = 0; k < a.size(); ++k)
    worst = std::max(worst, std::abs(std::remainder(a[k] - b[k], 2.0 * 3.141592653589793)));
  return worst;
}

TEST(ArmAgainstKdl, TipPoseEqualsKdlsForwardKinematics) {
  const ArmModel arm = ArmModel::fromUrdfFile(kUrdf);
  const KDL::Chain chain = kr5Chain();
  ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), arm.numJoints());
  KDL::ChainFkSolverPos_recursive fk(chain);
  Rng rng(7);
  double worst = 0.0;
  for (int s = 0; s < 1000; ++s) {
    const Eigen::VectorXd q = randomConfiguration(arm, rng);
    KDL::JntArray jq(6);
    jq.data = q;
    KDL::Frame F;
    ASSERT_GE(fk.JntToCart(jq, F), 0);
    worst = std::max(worst, (toPose(F).matrix() - armTipPose(arm, q).matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
}

// From a seed 0.3 rad away from a known joint set, KDL's numeric IK converges; each converged answer is one
// of the analytic solutions (modulo 2π), and the analytic solutions all satisfy KDL's forward kinematics.
TEST(ArmAgainstKdl, NumericIkLandsOnAnAnalyticSolution) {
  const ArmModel arm = ArmModel::fromUrdfFile(kUrdf);
  const KDL::Chain chain = kr5Chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverPos_LMA lma(chain, 1e-16, 1000);
  Rng rng(11);
  int converged = 0, matched = 0;
  for (int s = 0; s < 300; ++s) {
    const Eigen::VectorXd q = randomConfiguration(arm, rng);
    const Pose X = armTipPose(arm, q);
    KDL::Frame target;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) target.M(r, c) = X.linear()(r, c);
      target.p[r] = X.translation()[r];
    }
    KDL::JntArray seed(6), out(6);
    for (int k = 0; k < 6; ++k) seed(k) = q[k] + rng.uniform(-0.3, 0.3);
    lma.CartToJnt(seed, target, out);  // judged by the pose it reaches, not by its return code
    KDL::Frame reached;
    fk.JntToCart(out, reached);
    // LMA stops at its own tolerance (its eps bounds a squared, weighted error): about 1e-8 here.
    if ((toPose(reached).matrix() - X.matrix()).cwiseAbs().maxCoeff() > 1e-7) continue;
    ++converged;
    ArmIkOptions options;
    options.limit_tolerance = 10.0;            // KDL ignores the limits: compare against every branch,
    options.include_turn_equivalents = false;  // one value per joint (the comparison is modulo 2π)
    const ArmIkResult ik = inverseKinematics(arm, X, options);
    double nearest = 1e9;
    for (const auto& sol : ik.solutions) {
      nearest = std::min(nearest, angularDistance(sol, out.data));
      KDL::JntArray js(6);
      js.data = sol;
      KDL::Frame F;
      fk.JntToCart(js, F);
      EXPECT_LT((toPose(F).matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    }
    // A pose error of 1e-7 moves the joints by up to 1e-7 / sin q5: near the wrist singularity, microradians.
    if (nearest < 1e-5) ++matched;
  }
  EXPECT_GT(converged, 200);  // LMA from 0.3 rad away converges on most poses
  EXPECT_EQ(matched, converged);
}

}  // namespace
