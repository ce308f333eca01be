#pragma once
/// Forward kinematics F(Θ) of a HandModel into a mutable HandData workspace (Pinocchio's Model/Data split).
/// All poses are in the hand frame H (the URDF root link), metres.

#include <Eigen/Core>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

/// Per-query workspace. One per thread; reusable across calls without allocation.
struct HandData {
  explicit HandData(const HandModel& model);

  Eigen::VectorXd joint_positions;  ///< θ of every joint (index as HandModel::joints()), mimics derived
  std::vector<Pose> X_HJ;           ///< each joint's frame in H before its motion
  std::vector<Pose> X_HL;           ///< each link's frame in H
};

/// Computes every link pose for the actuated configuration q. Throws InvalidArgument if q has the wrong
/// length or is non-finite; limits are NOT checked here (use HandModel::checkConfiguration).
void forwardKinematics(const HandModel& model, const Eigen::VectorXd& q, HandData& data);

/// The fingertip contacts ζ_i = (p_i, n_i) in H, in the model's fingertip order. Needs forwardKinematics
/// first.
std::vector<Contact> fingertipContacts(const HandModel& model, const HandData& data);

/// Convenience: forwardKinematics + fingertipContacts.
std::vector<Contact> fingertipContacts(const HandModel& model, const Eigen::VectorXd& q, HandData& data);

/// Jacobians of fingertip i with respect to q (3 × d each): J_p = ∂p_i/∂q and J_n = ∂n_i/∂q, in H.
/// Needs forwardKinematics first. Mimic joints contribute through their multipliers.
struct FingertipJacobian {
  Eigen::Matrix3Xd J_p;
  Eigen::Matrix3Xd J_n;
};
FingertipJacobian fingertipJacobian(const HandModel& model, const HandData& data, int fingertip);

}  // namespace tipgrasp::kinematics
