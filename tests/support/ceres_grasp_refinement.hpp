#pragma once
// The joint-and-pose refinement of refineGrasp (grasping/hand_pose_fit.hpp) stated as a Ceres problem: the
// same residuals (fingertip offsets and s-weighted pad normals), the same analytic Jacobians from the
// kinematics module, joint limits as parameter bounds, the pose as a rotation matrix + translation on a
// left-SE(3) manifold. A second implementation for tests (same minimum) and the bench (time against our own
// Levenberg–Marquardt). Not part of the product: Ceres is only linked here.

#include <span>

#include "tipgrasp/grasping/hand_pose_fit.hpp"

namespace tipgrasp::test_support {

struct CeresRefinement {
  grasping::GraspFitResult fit;
  int iterations = 0;
  bool converged = false;
};

CeresRefinement refineGraspWithCeres(const kinematics::HandModel& hand, const Eigen::VectorXd& q0,
                                     const Pose& X_OH0, std::span<const Contact> contacts_O,
                                     const grasping::LeastSquaresOptions& options = {});

}  // namespace tipgrasp::test_support
