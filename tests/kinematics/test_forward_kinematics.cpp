#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

// SDH axis indices (sidecar order).
constexpr int kKnuckle = 0, kF22 = 1, kF23 = 2, kT2 = 3, kT3 = 4, kF12 = 5, kF13 = 6;
// Published SDH finger geometry (SDH manual / SDHLibrary): proximal 86.5 mm, distal 68.5 mm; finger base
// 16.5 mm above the knuckle axis origin, which sits 74.5 mm above the palm frame.
constexpr double kProximal = 0.0865, kDistal = 0.0685, kBase = 0.0165, kKnuckleHeight = 0.0745;
// The URDF turns fingers 1 and 2 by yaw = 3.14159265 (π to 9 digits, as the xacro writes it), not by π.
constexpr double kYaw = 3.14159265;
const Eigen::Matrix3d kRzYaw = Eigen::AngleAxisd(kYaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();

Eigen::Vector3d linkOrigin(const HandModel& m, const HandData& d, const std::string& link) {
  return d.X_HL[m.linkIndex(link)].translation();
}

TEST(ForwardKinematics, SdhOpenHandFingertipsInClosedForm) {
  const auto& m = test::sdh();
  HandData d(m);
  const auto tips = fingertipContacts(m, m.openConfiguration(), d);
  ASSERT_EQ(tips.size(), 3u);
  const double z = kKnuckleHeight + kBase + kProximal + 0.026;  // pad 26 mm up the distal link
  // Fingers 1, 2 stand at x = 19.05 mm, y = ±33 mm, turned by π about z: pad 14.85 mm towards −x, facing −x.
  const Eigen::Vector3d pad(0.01485, 0, 0);
  EXPECT_LT((tips[0].p - (Eigen::Vector3d(0.01905, -0.033, z) + kRzYaw * pad)).norm(), 1e-15)
      << tips[0].p.transpose();
  EXPECT_LT((tips[2].p - (Eigen::Vector3d(0.01905, 0.033, z) + kRzYaw * pad)).norm(), 1e-15)
      << tips[2].p.transpose();
  EXPECT_LT((tips[0].n - kRzYaw * Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((tips[2].n - kRzYaw * Eigen::Vector3d::UnitX()).norm(), 1e-15);
  // ... which is within 1e-10 m of the ideal: pad 14.85 mm towards −x, facing −x.
  EXPECT_LT((tips[2].p - Eigen::Vector3d(0.01905 - 0.01485, 0.033, z)).norm(), 1e-10);
  EXPECT_LT((tips[2].n + Eigen::Vector3d::UnitX()).norm(), 1e-8);
  // The thumb at x = −38.11 mm faces +x, towards the fingers.
  EXPECT_TRUE(tips[1].p.isApprox(Eigen::Vector3d(-0.03811 + 0.01485, 0, z), 1e-12)) << tips[1].p.transpose();
  EXPECT_TRUE(tips[1].n.isApprox(Eigen::Vector3d::UnitX(), 1e-12));
}

TEST(ForwardKinematics, SdhFingerIsAPlanarTwoLinkChainOfThePublishedLengths) {
  // With the knuckle at 0, finger 1's tip (SDHLibrary's fingertip point, 68.5 mm past the distal joint) is
  //   base + Rz(yaw) [L1 sin a + L2 sin(a+b), 0, L1 cos a + L2 cos(a+b)].
  const auto& m = test::sdh();
  HandData d(m);
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q = sampleUniformConfiguration(m, rng);
    q[kKnuckle] = 0.0;
    forwardKinematics(m, q, d);
    const double a = q[kF12], b = q[kF13];
    const Eigen::Vector3d base(0.01905, 0.033, kKnuckleHeight + kBase);
    const Eigen::Vector3d expected =
        base + kRzYaw * Eigen::Vector3d(kProximal * std::sin(a) + kDistal * std::sin(a + b), 0,
                                        kProximal * std::cos(a) + kDistal * std::cos(a + b));
    EXPECT_LT((linkOrigin(m, d, "sdh_finger_13_tip_link") - expected).norm(), 1e-12);
    // Link lengths hold for every knuckle angle too.
    q[kKnuckle] = rng.uniform(0, M_PI / 2);
    forwardKinematics(m, q, d);
    EXPECT_NEAR((linkOrigin(m, d, "sdh_finger_13_link") - linkOrigin(m, d, "sdh_finger_12_link")).norm(),
                kProximal, 1e-12);
    EXPECT_NEAR((linkOrigin(m, d, "sdh_thumb_3_tip_link") - linkOrigin(m, d, "sdh_thumb_3_link")).norm(),
                kDistal, 1e-12);
  }
}

TEST(ForwardKinematics, KnuckleMimicTurnsFingersOneAndTwoOppositeWays) {
  // The knuckle drives finger 2 through a mimic with axis −z: with equal proximal/distal angles the two
  // fingers are mirror images across the palm's xz-plane, for every knuckle angle; the thumb does not move
  // with it.
  const auto& m = test::sdh();
  HandData d(m);
  Rng rng(4);
  const Eigen::DiagonalMatrix<double, 3> mirror(1, -1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q = sampleUniformConfiguration(m, rng);
    q[kF22] = q[kF12];
    q[kF23] = q[kF13];
    const auto tips = fingertipContacts(m, q, d);
    // Exact for yaw = π; the URDF's 3.14159265 breaks the mirror by 2(π − yaw) = 7.2e-9 rad, i.e. < 2e-9 m at
    // the fingers' 0.25 m reach. A missing or wrong-signed coupling would be off by centimetres.
    EXPECT_LT((tips[0].p - mirror * tips[2].p).norm(), 3e-9);
    EXPECT_LT((tips[0].n - mirror * tips[2].n).norm(), 1e-8);
    // Yaw of finger 1's knuckle is yaw + θ, of finger 2's yaw − θ.
    const Eigen::Vector3d x1 = d.X_HL[m.linkIndex("sdh_finger_11_link")].linear().col(0);
    const Eigen::Vector3d x2 = d.X_HL[m.linkIndex("sdh_finger_21_link")].linear().col(0);
    EXPECT_NEAR(std::remainder(std::atan2(x1.y(), x1.x()) - (kYaw + q[kKnuckle]), 2 * M_PI), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(std::atan2(x2.y(), x2.x()) - (kYaw - q[kKnuckle]), 2 * M_PI), 0.0, 1e-12);
    const Eigen::Vector3d thumb = tips[1].p;
    q[kKnuckle] = rng.uniform(0, M_PI / 2);
    EXPECT_LT((fingertipContacts(m, q, d)[1].p - thumb).norm(), 1e-15);
  }
  (void)kT2;
  (void)kT3;
}

void checkJacobianAgainstFiniteDifferences(const HandModel& m, std::uint64_t seed) {
  HandData d(m), dp(m), dm(m);
  Rng rng(seed);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = sampleUniformConfiguration(m, rng);
    forwardKinematics(m, q, d);
    for (int i = 0; i < m.numFingertips(); ++i) {
      const auto J = fingertipJacobian(m, d, i);
      ASSERT_EQ(J.J_p.cols(), m.numActuated());
      for (int k = 0; k < m.numActuated(); ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        const auto tp = fingertipContacts(m, qp, dp), tm = fingertipContacts(m, qm, dm);
        const Eigen::Vector3d dp_fd = (tp[i].p - tm[i].p) / (2 * h), dn_fd = (tp[i].n - tm[i].n) / (2 * h);
        worst = std::max({worst, (J.J_p.col(k) - dp_fd).cwiseAbs().maxCoeff(),
                          (J.J_n.col(k) - dn_fd).cwiseAbs().maxCoeff()});
      }
    }
  }
  // Central differences with h = 1e-6 have O(h²) truncation and O(eps/h) rounding error: ~1e-10 here.
  EXPECT_LT(worst, 1e-7);
}

TEST(ForwardKinematics, JacobianMatchesCentralFiniteDifferencesSdh) {
  checkJacobianAgainstFiniteDifferences(test::sdh(), 5);
}

TEST(ForwardKinematics, JacobianMatchesCentralFiniteDifferencesFourFingerHand) {
  checkJacobianAgainstFiniteDifferences(test::fourFinger(), 6);
}

TEST(ForwardKinematics, RigidLinkGeometryIsPreservedAndNormalsStayUnit) {
  const auto& m = test::sdh();
  HandData d(m);
  Rng rng(8);
  for (int trial = 0; trial < 100; ++trial) {
    const auto tips = fingertipContacts(m, sampleUniformConfiguration(m, rng), d);
    for (const auto& t : tips) EXPECT_NEAR(t.n.norm(), 1.0, 1e-12);
    for (const auto& X : d.X_HL) EXPECT_TRUE((X.linear().transpose() * X.linear()).isIdentity(1e-12));
  }
}

TEST(ForwardKinematics, BadConfigurationsAreRefused) {
  const auto& m = test::sdh();
  HandData d(m);
  test::expectThrowWith<InvalidArgument>([&] { forwardKinematics(m, Eigen::VectorXd::Zero(3), d); },
                                         {"7", "3"});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(forwardKinematics(m, q, d), InvalidArgument);
  HandData other(m);
  other.X_HL.pop_back();  // a workspace that does not fit the model
  EXPECT_THROW(forwardKinematics(m, Eigen::VectorXd::Zero(7), other), InvalidArgument);
  EXPECT_THROW(fingertipJacobian(m, d, 3), InvalidArgument);
}

}  // namespace
