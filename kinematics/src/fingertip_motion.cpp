#include "tipgrasp/kinematics/fingertip_motion.hpp"

#include <Eigen/Cholesky>
#include <string>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::kinematics {

FingertipTargetResult reachFingertipTargets(const HandModel& hand, const Eigen::VectorXd& q_start,
                                            const std::vector<Eigen::Vector3d>& targets_H, int max_iterations,
                                            double tolerance) {
  const int f = hand.numFingertips(), d = hand.numActuated();
  if (static_cast<int>(targets_H.size()) != f)
    throw InvalidArgument(describeMismatch("reachFingertipTargets targets", std::to_string(f) + " points",
                                           std::to_string(targets_H.size())));
  for (const auto& t : targets_H)
    if (!t.allFinite())
      throw InvalidArgument(describeMismatch("reachFingertipTargets targets", "finite points", "NaN"));
  hand.checkConfiguration(q_start);
  HandData data(hand);
  FingertipTargetResult r;
  r.q = q_start;
  Eigen::VectorXd e(3 * f);
  Eigen::MatrixXd J(3 * f, d);
  constexpr double kDamping = 1e-3;  // m
  for (;;) {
    const auto tips = fingertipContacts(hand, r.q, data);
    for (int i = 0; i < f; ++i) {
      e.segment<3>(3 * i) = targets_H[static_cast<std::size_t>(i)] - tips[static_cast<std::size_t>(i)].p;
      J.middleRows<3>(3 * i) = fingertipJacobian(hand, data, i).J_p;
    }
    r.residual = e.norm();
    if (r.residual < tolerance || r.iterations >= max_iterations) break;
    const Eigen::MatrixXd A = J.transpose() * J + kDamping * kDamping * Eigen::MatrixXd::Identity(d, d);
    const Eigen::VectorXd step = A.ldlt().solve(J.transpose() * e);
    const Eigen::VectorXd q_next = (r.q + step).cwiseMax(hand.lowerLimits()).cwiseMin(hand.upperLimits());
    ++r.iterations;
    if ((q_next - r.q).norm() < 1e-12) break;  // pinned at the limits
    r.q = q_next;
  }
  return r;
}

}  // namespace tipgrasp::kinematics
