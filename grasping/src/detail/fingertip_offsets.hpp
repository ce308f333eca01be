#pragma once
// Hand joints with the fingertips moved along their contact normals (the motion's close and the pre-shape);
// internal to tipgrasp::grasping (grasping/src/hand_preshape.cpp).

#include <Eigen/Core>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::grasping::detail {

struct FingertipsMoved {
  Eigen::VectorXd q;      ///< hand joints, within the limits, rad
  double residual = 0.0;  ///< norm of the stacked fingertip-to-target offsets at q, m
  /// How far each fingertip moved along its contact's outward normal, m.
  std::vector<double> moved;
};

/// Hand joints near q (H fixed) with each fingertip `offset` m along its contact's outward normal (object
/// frame, the hand's fingertip order) from where it is at q, as near as the joint limits let.
FingertipsMoved moveFingertipsAlongNormals(const kinematics::HandModel& hand, const Eigen::VectorXd& q,
                                           const Pose& X_OH, const std::vector<Contact>& contacts,
                                           double offset);

}  // namespace tipgrasp::grasping::detail
