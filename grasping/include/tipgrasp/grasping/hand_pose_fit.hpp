#pragma once
/// From contacts to a hand: match the grasp code with the joints, fit the hand pose H in closed form, then
/// refine joints and pose together (paper Sec. III-A "post-optimization"; docs/design.md "The planner").
///
/// The least-squares problems are small (d + 6 ≤ ~20 unknowns, 6f residuals) and solved by our own dense
/// Levenberg–Marquardt with analytic Jacobians from the kinematics module and a Lie-group (left,
/// object-frame) update of the pose; joint limits are kept by projection, and a joint at its limit whose
/// descent direction points out of the limits is held fixed for that step (the active set). We chose it
/// over Ceres for these sizes: no per-solve set-up cost, and the SE(3) update is exact at every step
/// (the comparison: bench/results/INDEX.md). test_hand_pose_fit checks that ours
/// reaches Ceres's minimum and a stationary point of the bounded problem (projected gradient by central
/// differences).

#include <Eigen/Core>
#include <span>
#include <vector>

#include "tipgrasp/core/grasp_code.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::grasping {

struct LeastSquaresOptions {
  int max_iterations = 60;
  /// Stop when the step's norm falls below this.
  double step_tolerance = 1e-9;
  /// Weight s (m) of the normal residuals s·(R n_i^H + n_i^O): one unit of pad misalignment counts as s
  /// metres.
  double normal_weight = 0.005;
};

/// Weighted Kabsch: the rigid X_OH minimizing Σ‖X_OH a_i − b_i‖² + s² Σ‖R_OH m_i + n_i‖², where a_i, m_i are
/// the fingertip points and pad normals in the hand frame, b_i, n_i the contact points and OUTWARD surface
/// normals in the object frame (pads face against the surface normals). Needs ≥ 1 contact; exact for ≥ 3
/// non-collinear.
Pose fitHandPose(std::span<const Contact> fingertips_H, std::span<const Contact> contacts_O,
                 double normal_weight);

struct CodeMatchResult {
  Eigen::VectorXd q;
  double initial_residual = 0.0;  ///< ‖C(F(q0)) − C(γ)‖
  double final_residual = 0.0;
  int iterations = 0;
};

/// Adjusts q (within the limits) so that C(F(q)) ≈ `target`, starting from q0.
CodeMatchResult matchGraspCode(const kinematics::HandModel& hand, const Eigen::VectorXd& q0,
                               const GraspCode& target, const GraspCodeOptions& code_options,
                               const LeastSquaresOptions& options = {});

struct GraspFitResult {
  Eigen::VectorXd q;
  Pose X_OH = Pose::Identity();
  /// ε: norm of the stacked fingertip position offsets from the contacts, metres.
  double epsilon = 0.0;
  int iterations = 0;
  /// Fingertip points and pad normals in the object frame at (q, X_OH).
  std::vector<Contact> fingertips_O;
};

/// Jointly refines q (within the limits) and X_OH to minimize the fingertip position error ε (plus the small
/// normal term), starting from q0 and X_OH0.
GraspFitResult refineGrasp(const kinematics::HandModel& hand, const Eigen::VectorXd& q0, const Pose& X_OH0,
                           std::span<const Contact> contacts_O, const LeastSquaresOptions& options = {});

}  // namespace tipgrasp::grasping
