#pragma once
/// Hand joint values that move the fingertips to given points: the close past the contacts and the open of
/// a release. Frames: H, the hand's root. Units: metres, radians.

#include <Eigen/Core>
#include <vector>

#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

struct FingertipTargetResult {
  Eigen::VectorXd q;      ///< actuated joints, within the limits, rad
  double residual = 0.0;  ///< norm of the stacked fingertip-to-target offsets at q, m
  int iterations = 0;
};

/// Joint values near `q_start` that put fingertip i's contact point at `targets_H[i]` (one target per
/// fingertip, H), by damped least squares (damping 1e-3 m) projected into the joint limits; stops at a
/// residual below `tolerance` (m, default 1e-6) or after `max_iterations` (default 50). Throws
/// InvalidArgument for a wrong number of targets, non-finite targets or a q_start outside the limits.
FingertipTargetResult reachFingertipTargets(const HandModel& hand, const Eigen::VectorXd& q_start,
                                            const std::vector<Eigen::Vector3d>& targets_H,
                                            int max_iterations = 50, double tolerance = 1e-6);

}  // namespace tipgrasp::kinematics
