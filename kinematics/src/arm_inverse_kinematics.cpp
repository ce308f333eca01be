#include "tipgrasp/kinematics/arm_inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::kinematics {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The values v + 2πk within [lower − tol, upper + tol]: all of them, or (turns = false) the one nearest to
// `near`.
int jointCandidates(double v, double lower, double upper, double tol, bool turns, double near,
                    double out[8]) {
  int n = 0;
  const double k_lo = std::ceil((lower - tol - v) / kTwoPi);
  for (double k = k_lo; n < 8; k += 1.0) {
    const double x = v + k * kTwoPi;
    if (x > upper + tol) break;
    out[n++] = x;
  }
  if (!turns && n > 1) {
    out[0] = *std::min_element(out, out + n,
                               [&](double a, double b) { return std::abs(a - near) < std::abs(b - near); });
    n = 1;
  }
  return n;
}

// Appends every combination of the per-joint candidates to `solutions`.
void appendCombinations(const double candidates[6][8], const int counts[6],
                        std::vector<Eigen::VectorXd>& solutions) {
  int index[6] = {0, 0, 0, 0, 0, 0};
  while (true) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = candidates[j][index[j]];
    solutions.push_back(std::move(q));
    int j = 5;
    while (j >= 0 && ++index[j] == counts[j]) index[j--] = 0;
    if (j < 0) return;
  }
}

}  // namespace

const char* toString(ArmIkStatus status) {
  switch (status) {
    case ArmIkStatus::Solved:
      return "solved";
    case ArmIkStatus::OutOfReach:
      return "out_of_reach";
    case ArmIkStatus::OutsideJointLimits:
      return "outside_joint_limits";
    case ArmIkStatus::NoAnalyticSolver:
      return "no_analytic_solver";
  }
  return "unknown";
}

ArmIkResult inverseKinematics(const ArmModel& arm, const Pose& X_BT, const ArmIkOptions& options) {
  if (!X_BT.matrix().allFinite())
    throw InvalidArgument(
        describeMismatch("inverseKinematics X_BT", "a finite pose", "NaN or infinite entries"));
  if (options.seed && options.seed->size() != arm.numJoints())
    throw InvalidArgument(describeMismatch("ArmIkOptions.seed",
                                           std::to_string(arm.numJoints()) + " joint values",
                                           std::to_string(options.seed->size())));
  requireOption(options.limit_tolerance >= 0.0, "ArmIkOptions.limit_tolerance", "rad >= 0",
                options.limit_tolerance);
  ArmIkResult result;
  if (!arm.opw()) {
    result.status = ArmIkStatus::NoAnalyticSolver;
    return result;
  }
  const Eigen::VectorXd& seed = options.seed ? *options.seed : arm.homeConfiguration();
  const OpwSolutions branches = opwInverse(*arm.opw(), X_BT * arm.X_OT().inverse(), seed[0], seed[3]);

  bool any_branch = false;
  double candidates[6][8];
  int counts[6];
  for (int s = 0; s < 8; ++s) {
    if (!branches.valid[s]) continue;
    any_branch = true;
    bool within = true;
    for (int j = 0; j < 6 && within; ++j) {
      const auto& joint = arm.joints()[j];
      counts[j] = jointCandidates(branches.q[s][j], joint.lower, joint.upper, options.limit_tolerance,
                                  options.include_turn_equivalents, seed[j], candidates[j]);
      within = counts[j] > 0;
    }
    if (within) appendCombinations(candidates, counts, result.solutions);
  }
  // Singular poses give coincident branches: keep one of each.
  std::sort(result.solutions.begin(), result.solutions.end(), [&](const auto& a, const auto& b) {
    return (a - seed).squaredNorm() < (b - seed).squaredNorm();
  });
  std::vector<Eigen::VectorXd> unique;
  for (auto& q : result.solutions) {
    const bool duplicate = std::any_of(unique.begin(), unique.end(), [&](const Eigen::VectorXd& u) {
      return (u - q).cwiseAbs().maxCoeff() < 1e-12;
    });
    if (!duplicate) unique.push_back(std::move(q));
  }
  if (options.max_solutions > 0 && static_cast<int>(unique.size()) > options.max_solutions)
    unique.resize(static_cast<std::size_t>(options.max_solutions));
  result.solutions = std::move(unique);
  result.status = !result.solutions.empty() ? ArmIkStatus::Solved
                  : any_branch              ? ArmIkStatus::OutsideJointLimits
                                            : ArmIkStatus::OutOfReach;
  return result;
}

}  // namespace tipgrasp::kinematics
