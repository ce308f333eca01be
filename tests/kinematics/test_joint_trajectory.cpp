// Joint paths and their time parametrization, against closed forms (a straight move's trapezoid) and finite
// differences of sampled positions (velocity and acceleration within the limits everywhere, rest at both
// ends, every waypoint passed).
#include <gtest/gtest.h>

#include <cmath>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/fingertip_motion.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/joint_trajectory.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

TEST(JointTrajectory, AStraightMoveIsTheClosedFormTrapezoid) {
  // One joint, 2 rad at 2 rad/s and 4 rad/s²: 0.5 s up to speed (0.5 rad), 0.5 s cruise, 0.5 s down.
  const JointTrajectory t(JointPath({vec({1.0}), vec({3.0})}), vec({2.0}), vec({4.0}));
  EXPECT_NEAR(t.duration(), 1.5, 1e-12);
  EXPECT_NEAR(t.position(0.25)[0], 1.0 + 0.5 * 4.0 * 0.25 * 0.25, 1e-12);
  EXPECT_NEAR(t.position(0.75)[0], 1.5 + 2.0 * 0.25, 1e-12);
  EXPECT_NEAR(t.velocity(0.75)[0], 2.0, 1e-12);
  EXPECT_NEAR(t.acceleration(0.25)[0], 4.0, 1e-12);
  EXPECT_NEAR(t.acceleration(1.25)[0], -4.0, 1e-12);
  EXPECT_NEAR(t.position(1.5)[0], 3.0, 1e-12);
  // Too short to reach the speed: a triangle, 2·sqrt(L/a).
  const JointTrajectory tri(JointPath({vec({0.0}), vec({0.5})}), vec({2.0}), vec({4.0}));
  EXPECT_NEAR(tri.duration(), 2.0 * std::sqrt(0.5 / 4.0), 1e-12);
  // Several joints: the slowest joint relative to its limit sets the time; it reaches its limit exactly.
  const JointTrajectory multi(JointPath({vec({0.0, 0.0}), vec({1.0, 3.0})}), vec({1.0, 1.0}),
                              vec({10.0, 10.0}));
  EXPECT_NEAR(multi.velocity(0.5 * multi.duration()).cwiseAbs().maxCoeff(), 1.0, 1e-12);
  const Eigen::VectorXd mid = multi.position(0.5 * multi.duration());
  EXPECT_NEAR(mid[1], 3.0 * mid[0], 1e-12);  // a straight line in joint space
}

TEST(JointTrajectory, CurvedPathsStayWithinTheLimitsByFiniteDifferences) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + static_cast<int>(rng.uniformIndex(6));
    std::vector<Eigen::VectorXd> waypoints;
    const int m = 2 + static_cast<int>(rng.uniformIndex(8));
    for (int i = 0; i < m; ++i) {
      Eigen::VectorXd q(n);
      for (int j = 0; j < n; ++j) q[j] = rng.uniform(-2.0, 2.0);
      waypoints.push_back(q);
    }
    Eigen::VectorXd v(n), a(n);
    for (int j = 0; j < n; ++j) {
      v[j] = rng.uniform(0.5, 7.0);
      a[j] = rng.uniform(1.0, 30.0);
    }
    const JointPath path(waypoints);
    for (int i = 0; i < m; ++i)
      EXPECT_LT((path.position(path.knot(i)) - waypoints[static_cast<std::size_t>(i)]).norm(), 1e-12);
    const JointTrajectory t(path, v, a);
    ASSERT_GT(t.duration(), 0.0);
    EXPECT_LT((t.position(0.0) - waypoints.front()).norm(), 1e-12);
    EXPECT_LT((t.position(t.duration()) - waypoints.back()).norm(), 1e-12);
    EXPECT_LT(t.velocity(0.0).norm() + t.velocity(t.duration()).norm(), 1e-12);
    const double dt = t.duration() / 20000.0;
    double worst_v = 0.0, worst_a = 0.0;
    for (int k = 1; k < 20000; ++k) {
      const Eigen::VectorXd q0 = t.position((k - 1) * dt), q1 = t.position(k * dt),
                            q2 = t.position((k + 1) * dt);
      worst_v = std::max(worst_v, ((q1 - q0) / dt).cwiseAbs().cwiseQuotient(v).maxCoeff());
      worst_a = std::max(worst_a, ((q2 - 2.0 * q1 + q0) / (dt * dt)).cwiseAbs().cwiseQuotient(a).maxCoeff());
      // The analytic velocity agrees with the finite difference.
      EXPECT_LT((t.velocity(k * dt) - (q2 - q0) / (2.0 * dt)).cwiseAbs().maxCoeff(), 1e-3 * v.maxCoeff());
    }
    EXPECT_LE(worst_v, 1.0 + 1e-6) << "trial " << trial;
    // Second differences straddle the profile's switching instants and the knots: allow their smearing.
    EXPECT_LE(worst_a, 1.0 + 1e-2) << "trial " << trial;
    // Not needlessly slow: some joint uses at least a tenth of its speed or acceleration budget.
    EXPECT_GT(std::max(worst_v, worst_a), 0.1) << "trial " << trial;
  }
}

TEST(JointTrajectory, RefusesBadInput) {
  EXPECT_THROW(JointPath({}), InvalidArgument);
  EXPECT_THROW(JointPath({vec({0.0}), vec({0.0, 1.0})}), InvalidArgument);
  EXPECT_THROW(JointPath({vec({std::nan("")})}), InvalidArgument);
  const JointPath p({vec({0.0}), vec({1.0})});
  EXPECT_THROW(JointTrajectory(p, vec({1.0, 1.0}), vec({1.0})), InvalidArgument);
  EXPECT_THROW(JointTrajectory(p, vec({0.0}), vec({1.0})), InvalidArgument);
  EXPECT_THROW(JointTrajectory::hold(vec({0.0}), -1.0), InvalidArgument);
  const auto held = JointTrajectory::hold(vec({0.3}), 2.0);
  EXPECT_EQ(held.duration(), 2.0);
  EXPECT_EQ(held.position(1.0)[0], 0.3);
  EXPECT_EQ(held.velocity(1.0)[0], 0.0);
}

HandModel sdh() {
  return HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
}

TEST(FingertipMotion, ReachesFingertipPointsOfAnotherConfiguration) {
  const HandModel hand = sdh();
  HandData data(hand);
  Rng rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q0(hand.numActuated()), q1(hand.numActuated());
    for (int k = 0; k < hand.numActuated(); ++k) {
      const double lo = hand.lowerLimits()[k], hi = hand.upperLimits()[k];
      q0[k] = rng.uniform(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo));
      q1[k] = std::clamp(q0[k] + rng.uniform(-0.1, 0.1), lo, hi);
    }
    std::vector<Eigen::Vector3d> targets;
    for (const auto& c : fingertipContacts(hand, q1, data)) targets.push_back(c.p);
    const auto r = reachFingertipTargets(hand, q0, targets);
    EXPECT_LT(r.residual, 1e-6) << "trial " << trial;
    const auto tips = fingertipContacts(hand, r.q, data);
    for (std::size_t i = 0; i < tips.size(); ++i) EXPECT_LT((tips[i].p - targets[i]).norm(), 1e-6);
    hand.checkConfiguration(r.q);
  }
  // Out of reach: the joints stay within the limits and the residual says how far it is.
  std::vector<Eigen::Vector3d> far(3, Eigen::Vector3d(1.0, 1.0, 1.0));
  const auto r = reachFingertipTargets(hand, hand.openConfiguration(), far);
  EXPECT_GT(r.residual, 1.0);
  hand.checkConfiguration(r.q);
  EXPECT_THROW(reachFingertipTargets(hand, hand.openConfiguration(), {}), InvalidArgument);
}

TEST(FingertipMotion, TheSdhSidecarGivesTheFirmwareAxisLimits) {
  const HandModel hand = sdh();
  const double deg = std::acos(-1.0) / 180.0;
  ASSERT_EQ(hand.velocityLimits().size(), 7);
  EXPECT_NEAR(hand.velocityLimits()[0], 80 * deg, 1e-6);
  EXPECT_NEAR(hand.velocityLimits()[3], 100 * deg, 1e-6);
  EXPECT_NEAR(hand.accelerationLimits()[0], 5000 * deg, 1e-5);
  EXPECT_NEAR(hand.accelerationLimits()[1], 400 * deg, 1e-5);
  EXPECT_NEAR(hand.accelerationLimits()[2], 1500 * deg, 1e-5);
}

}  // namespace
