#pragma once
/// Inverse kinematics of an ArmModel: every joint solution for a tip pose, within the joint limits, ordered
/// by distance to a seed. Analytic (OPW) when the arm's sidecar gives its parameters.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"

namespace tipgrasp::kinematics {

struct ArmIkOptions {
  /// Solutions are ordered by Euclidean joint-space distance to this (rad); default: the arm's home.
  std::optional<Eigen::VectorXd> seed;
  /// Tolerance on the joint limits (rad); default 1e-9.
  double limit_tolerance = 1e-9;
  /// Return every value 2π apart that stays within a joint's limits (the KR5's A6 spans ±358°, A2 reaches
  /// −190°), each combination a solution; false: per joint only the one nearest to the seed. Default true.
  bool include_turn_equivalents = true;
  /// Return at most this many solutions, nearest first; default 0 = all.
  int max_solutions = 0;
};

enum class ArmIkStatus {
  Solved,              ///< at least one solution within the limits
  OutOfReach,          ///< no branch reaches the pose (the wrist centre is beyond the arm's span)
  OutsideJointLimits,  ///< branches reach it, but none within the joint limits
  NoAnalyticSolver,    ///< the arm's sidecar gives no OPW parameters
};

/// "solved", "out_of_reach", "outside_joint_limits", "no_analytic_solver".
const char* toString(ArmIkStatus status);

struct ArmIkResult {
  ArmIkStatus status = ArmIkStatus::OutOfReach;
  /// Joint solutions (arm convention, within the limits), nearest to the seed first.
  std::vector<Eigen::VectorXd> solutions;
  bool solved() const { return status == ArmIkStatus::Solved; }
};

/// Every joint solution q with armTipPose(arm, q) = X_BT. Throws InvalidArgument for a non-finite pose or a
/// seed of the wrong length. Thread-safe (reads the model only).
ArmIkResult inverseKinematics(const ArmModel& arm, const Pose& X_BT, const ArmIkOptions& options = {});

}  // namespace tipgrasp::kinematics
