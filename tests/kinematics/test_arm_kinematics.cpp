// The arm model and its analytic inverse kinematics: closed-form poses, FK → IK → FK round trips, singular
// poses, limits and statuses, and sidecars that are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;
using tipgrasp::test::expectThrowWith;
using tipgrasp::test::readFile;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::filesystem::path kr5Urdf() {
  return std::filesystem::path(TIPGRASP_DATA_DIR) / "arms/kr5/kr5.urdf";
}
std::filesystem::path kr5Sidecar() {
  return std::filesystem::path(TIPGRASP_DATA_DIR) / "arms/kr5/kr5.arm.json";
}

const ArmModel& kr5() {
  static const ArmModel arm = ArmModel::fromUrdfFile(kr5Urdf());
  return arm;
}

Eigen::VectorXd randomConfiguration(const ArmModel& arm, Rng& rng) {
  Eigen::VectorXd q(arm.numJoints());
  for (int k = 0; k < arm.numJoints(); ++k) q[k] = rng.uniform(arm.lowerLimits()[k], arm.upperLimits()[k]);
  return q;
}

double positionError(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}
double rotationError(const Pose& a, const Pose& b) {
  return (a.linear() - b.linear()).cwiseAbs().maxCoeff();  // entrywise, as the angle loses precision near 0
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

TEST(ArmModel, Kr5LoadsItsChainLimitsAndBodies) {
  const ArmModel& arm = kr5();
  ASSERT_EQ(arm.numJoints(), 6);
  EXPECT_EQ(arm.baseLink(), "base_link");
  EXPECT_EQ(arm.tipLink(), "tool0");
  const double lower_deg[6] = {-170, -190, -119, -190, -120, -358};
  const double upper_deg[6] = {170, 45, 165, 190, 120, 358};
  const double velocity_deg[6] = {375, 300, 375, 410, 410, 660};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(arm.joints()[k].name, "joint_a" + std::to_string(k + 1));
    EXPECT_NEAR(arm.lowerLimits()[k], lower_deg[k] * kDeg, 1e-5);  // the URDF rounds to 6 digits
    EXPECT_NEAR(arm.upperLimits()[k], upper_deg[k] * kDeg, 1e-5);
    EXPECT_NEAR(arm.velocityLimits()[k], velocity_deg[k] * kDeg, 5e-5);
    EXPECT_GT(arm.accelerationLimits()[k], 0.0);
  }
  ASSERT_EQ(arm.bodies().size(), 7u);
  EXPECT_EQ(arm.bodies()[0].collision.size(), 1u);  // base_link's box; "base" has none
  for (std::size_t b = 1; b < 7; ++b) EXPECT_EQ(arm.bodies()[b].collision.size(), 1u) << b;
  // link_6's body carries flange and tool0 (fixed), and the tip is flange → tool0 = Ry(1.5707963).
  EXPECT_EQ(arm.bodies()[6].link_names, (std::vector<std::string>{"link_6", "flange", "tool0"}));
  const Eigen::Matrix3d R_expected =
      Eigen::AngleAxisd(1.5707963, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((arm.X_LnT().linear() - R_expected).norm(), 1e-12);
  ASSERT_TRUE(arm.opw().has_value());
}

// Closed form from the link lengths: at zero the arm is stretched along +x, tool z along +x; at home the
// upper arm is vertical, the forearm horizontal and the flange points down.
TEST(ArmModel, TipPosesMatchTheLinkLengths) {
  const Pose X0 = armTipPose(kr5(), Eigen::VectorXd::Zero(6));
  EXPECT_LT((X0.translation() - Eigen::Vector3d(0.075 + 0.365 + 0.405 + 0.080, 0, 0.335 + 0.090)).norm(),
            1e-12);
  EXPECT_LT((X0.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-7);
  const Pose Xh = armTipPose(kr5(), vec({0, -90 * kDeg, 90 * kDeg, 0, 90 * kDeg, 0}));
  EXPECT_LT((Xh.translation() - Eigen::Vector3d(0.075 + 0.405, 0, 0.335 + 0.365 + 0.090 - 0.080)).norm(),
            1e-12);
  EXPECT_LT((Xh.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-7);
  // A1 turns about −z: +90° moves the stretched arm to −y.
  const Pose X1 = armTipPose(kr5(), vec({90 * kDeg, 0, 0, 0, 0, 0}));
  EXPECT_LT((X1.translation() - Eigen::Vector3d(0, -0.925, 0.425)).norm(), 1e-12);
}

// Every returned solution reproduces the pose to 1e-9, lies within the limits, and the joint set the pose
// came from is among them.
TEST(ArmIk, RoundTripsOverTenThousandJointSets) {
  const ArmModel& arm = kr5();
  Rng rng(20261220);
  int total_solutions = 0, max_branches = 0;
  double worst_p = 0.0, worst_r = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Eigen::VectorXd q = randomConfiguration(arm, rng);
    const Pose X = armTipPose(arm, q);
    ArmIkOptions options;
    options.seed = q;
    const ArmIkResult ik = inverseKinematics(arm, X, options);
    ASSERT_TRUE(ik.solved()) << "q = " << q.transpose();
    for (const auto& sol : ik.solutions) {
      arm.checkConfiguration(sol);
      const Pose Xs = armTipPose(arm, sol);
      worst_p = std::max(worst_p, positionError(X, Xs));
      worst_r = std::max(worst_r, rotationError(X, Xs));
    }
    // The nearest solution to the seed is the seed itself.
    ASSERT_LT((ik.solutions.front() - q).cwiseAbs().maxCoeff(), 1e-7) << "q = " << q.transpose();
    options.include_turn_equivalents = false;
    max_branches =
        std::max(max_branches, static_cast<int>(inverseKinematics(arm, X, options).solutions.size()));
    total_solutions += static_cast<int>(ik.solutions.size());
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_LE(max_branches, 8);
  EXPECT_GT(total_solutions, 10000);  // more than one solution per pose on average
}

// Wrist straight (q5 = 0 and nearly), elbow stretched, and the wrist centre over the base: finite solutions
// that reproduce the pose; at the wrist singularity joint 4 keeps the seed's value.
TEST(ArmIk, NearSingularPosesGiveFiniteSolutionsThatReproduceThePose) {
  const ArmModel& arm = kr5();
  std::vector<Eigen::VectorXd> poses = {
      vec({0.3, -1.2, 1.0, 0.4, 0.0, -0.7}),
      vec({0.3, -1.2, 1.0, 0.4, 1e-12, -0.7}),
      vec({0.3, -1.2, 1.0, 0.4, 1e-8, -0.7}),
      vec({0.3, -1.2, 1.0, 0.4, -1e-6, -0.7}),
      vec({0.3, -1.2, std::atan2(-0.090, 0.405) * -1.0 + 0.0, 0.4, 0.9, -0.7}),  // elbow stretched
  };
  for (const auto& q : poses) {
    const Pose X = armTipPose(arm, q);
    ArmIkOptions options;
    options.seed = q;
    const ArmIkResult ik = inverseKinematics(arm, X, options);
    ASSERT_TRUE(ik.solved()) << q.transpose();
    for (const auto& sol : ik.solutions) {
      ASSERT_TRUE(sol.allFinite());
      EXPECT_LT(positionError(X, armTipPose(arm, sol)), 1e-9) << sol.transpose();
      EXPECT_LT(rotationError(X, armTipPose(arm, sol)), 1e-9) << sol.transpose();
    }
    EXPECT_LT((ik.solutions.front() - q).cwiseAbs().maxCoeff(), 1e-5) << q.transpose();
  }
  // The wrist centre on axis 1 at (0, 0, 0.9) m, the flange facing +x.
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0, 0, 0.9) + 0.080 * X.linear().col(2);
  for (double q1_seed : {0.0, 0.5}) {
    ArmIkOptions options;
    options.seed = vec({q1_seed, -1.5, 1.5, 0.0, 1.0, 0.0});
    const ArmIkResult ik = inverseKinematics(arm, X, options);
    ASSERT_TRUE(ik.solved());
    for (const auto& sol : ik.solutions) {
      ASSERT_TRUE(sol.allFinite());
      EXPECT_LT(positionError(X, armTipPose(arm, sol)), 1e-9);
      EXPECT_LT(rotationError(X, armTipPose(arm, sol)), 1e-9);
    }
    EXPECT_NEAR(ik.solutions.front()[0], q1_seed, 1e-9);  // joint 1 is free there: it keeps the seed's
  }
}

TEST(ArmIk, SolutionsAreOrderedByDistanceToTheSeedAndCanBeCapped) {
  const ArmModel& arm = kr5();
  const Eigen::VectorXd q = vec({0.2, -1.0, 0.8, 0.5, 0.7, 0.3});
  const Pose X = armTipPose(arm, q);
  ArmIkOptions options;
  options.seed = vec({0, 0, 0, 0, 0, 0});
  const ArmIkResult all = inverseKinematics(arm, X, options);
  ASSERT_GE(all.solutions.size(), 2u);
  for (std::size_t i = 1; i < all.solutions.size(); ++i)
    EXPECT_LE((all.solutions[i - 1] - *options.seed).norm(), (all.solutions[i] - *options.seed).norm());
  // A6's ±358° range holds each A6 value twice (2π apart) for most poses.
  int turn_pairs = 0;
  for (const auto& a : all.solutions)
    for (const auto& b : all.solutions)
      if ((a.head<5>() - b.head<5>()).norm() < 1e-12 && std::abs(b[5] - a[5] - 2 * kPi) < 1e-9) ++turn_pairs;
  EXPECT_GT(turn_pairs, 0);
  options.max_solutions = 2;
  const ArmIkResult capped = inverseKinematics(arm, X, options);
  ASSERT_EQ(capped.solutions.size(), 2u);
  EXPECT_EQ(capped.solutions[0], all.solutions[0]);
  EXPECT_EQ(capped.solutions[1], all.solutions[1]);
}

TEST(ArmIk, StatusesSayWhyThereIsNoSolution) {
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0, 0.5);
  EXPECT_EQ(inverseKinematics(kr5(), far).status, ArmIkStatus::OutOfReach);
  EXPECT_TRUE(inverseKinematics(kr5(), far).solutions.empty());
  // A1 limited to ±0.1 rad: a pose that needs A1 = 1 rad (or 1 − π) is reachable but outside the limits.
  std::string urdf = readFile(kr5Urdf());
  const std::string a1 = R"(lower="-2.96706" upper="2.96706")";
  urdf.replace(urdf.find(a1), a1.size(), R"(lower="-0.1" upper="0.1")");
  const ArmModel narrow = ArmModel::fromUrdfString(urdf, readFile(kr5Sidecar()), {}, "narrow kr5");
  const Pose X = armTipPose(kr5(), vec({1.0, -1.0, 0.8, 0.5, 0.7, 0.3}));
  EXPECT_EQ(inverseKinematics(narrow, X).status, ArmIkStatus::OutsideJointLimits);
  // Without OPW parameters there is no analytic solver.
  const ArmModel plain = ArmModel::fromUrdfString(
      readFile(kr5Urdf()), R"({"tip_link": "tool0", "acceleration_limits": [1,1,1,1,1,1]})");
  EXPECT_EQ(inverseKinematics(plain, X).status, ArmIkStatus::NoAnalyticSolver);
  Pose nan = X;
  nan.translation().x() = std::nan("");
  expectThrowWith<InvalidArgument>([&] { inverseKinematics(kr5(), nan); }, {"X_BT", "finite"});
  ArmIkOptions bad_seed;
  bad_seed.seed = vec({0, 0});
  expectThrowWith<InvalidArgument>([&] { inverseKinematics(kr5(), X, bad_seed); },
                                   {"seed", "6 joint values", "2"});
}

TEST(ArmModel, BadSidecarsAreRefusedNamingTheField) {
  const std::string urdf = readFile(kr5Urdf());
  const std::string good = readFile(kr5Sidecar());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  auto load = [&](const std::string& side) { return ArmModel::fromUrdfString(urdf, side, {}, "kr5"); };
  expectThrowWith<ModelError>([&] { load(with(R"("tip_link": "tool0",)", "")); },
                              {"tip_link", "no \"tip_link\" key"});
  expectThrowWith<ModelError>([&] { load(with(R"("tool0")", R"("tool9")")); }, {"link names", "'tool9'"});
  expectThrowWith<ModelError>([&] { load(with(R"("base_link": "base_link")", R"("base_link": "base")")); },
                              {"base_link above tip_link", "'base'"});
  expectThrowWith<ModelError>([&] { load(with(R"("base_link": "base_link")", R"("base_link": "link_6")")); },
                              {"at least one movable joint", "link_6", "none"});
  expectThrowWith<ModelError>([&] { load(with(R"("acceleration_limits")", R"("accel")")); },
                              {"acceleration_limits", "6 accelerations"});
  expectThrowWith<ModelError>([&] { load(with("[13.09, 10.47", "[-13.09, 10.47")); },
                              {"acceleration_limits[0]", "> 0", "-13.09"});
  expectThrowWith<ModelError>([&] { load(with(R"("c2": 0.365)", R"("c2": 0.366)")); },
                              {"opw", "reproduce the URDF's forward kinematics", "m,"});
  expectThrowWith<ModelError>([&] { load(with("[-1, 1, 1, -1, 1, -1]", "[-1, 2, 1, -1, 1, -1]")); },
                              {"sign_corrections[1]", "1 or -1", "2"});
  expectThrowWith<ModelError>([&] { load(with("[-1, 1, 1, -1, 1, -1]", "[1, 1, 1, -1, 1, -1]")); },
                              {"reproduce the URDF's forward kinematics"});
  expectThrowWith<ModelError>(
      [&] { load(with(R"("home_configuration": [0.0,)", R"("home_configuration": [3.5,)")); },
      {"home_configuration", "joint_a1", "3.5"});
  expectThrowWith<FileError>([&] { load("{"); }, {"arm sidecar", "valid JSON"});
  expectThrowWith<FileError>([&] { ArmModel::fromUrdfString("", good); }, {"URDF", "empty"});
  expectThrowWith<FileError>(
      [&] { ArmModel::fromUrdfFile(kr5Urdf(), kr5Urdf().parent_path() / "none.json"); },
      {"none.json", "no such file"});
}

}  // namespace
