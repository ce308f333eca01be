// The hand's pre-shape for the approach and the release (approachPreshape, declared with the motion in
// pick_place_motion.hpp), and the fingertips moved along their contact normals that it and the close use.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "detail/fingertip_offsets.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/kinematics/fingertip_motion.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {

detail::FingertipsMoved detail::moveFingertipsAlongNormals(const kinematics::HandModel& hand,
                                                           const Eigen::VectorXd& q, const Pose& X_OH,
                                                           const std::vector<Contact>& contacts,
                                                           double offset) {
  kinematics::HandData data(hand);
  const auto tips = kinematics::fingertipContacts(hand, q, data);
  const Eigen::Matrix3d R_HO = X_OH.linear().transpose();
  std::vector<Eigen::Vector3d> targets, normals;
  for (std::size_t i = 0; i < tips.size(); ++i) {
    normals.push_back(R_HO * contacts[i].n);
    targets.push_back(tips[i].p + offset * normals.back());
  }
  const auto r = kinematics::reachFingertipTargets(hand, q, targets);
  FingertipsMoved out{r.q, r.residual, {}};
  const auto moved = kinematics::fingertipContacts(hand, r.q, data);
  for (std::size_t i = 0; i < tips.size(); ++i) out.moved.push_back((moved[i].p - tips[i].p).dot(normals[i]));
  return out;
}

namespace {

// The actuated joints that move fingertip i and no other (from the fingertip Jacobians at data's q).
std::vector<int> jointsMovingOnly(const kinematics::HandModel& hand, const kinematics::HandData& data,
                                  int i) {
  std::vector<int> own;
  for (int j = 0; j < hand.numActuated(); ++j) {
    bool moves_i = false, moves_other = false;
    for (int t = 0; t < hand.numFingertips(); ++t)
      if (kinematics::fingertipJacobian(hand, data, t).J_p.col(j).norm() > 1e-12)
        (t == i ? moves_i : moves_other) = true;
    if (moves_i && !moves_other) own.push_back(j);
  }
  return own;
}

// Fingertip i's own joints `own` in q moved a quarter, half or all of the way to the open configuration,
// else to the nearest point of a 5-level grid over their limits: the first that puts the fingertip `least`
// m outside the object (along the outward normal of its nearest surface sample); false if none (q then
// holds the last candidate).
bool openOwnJoints(const kinematics::HandModel& hand, const ObjectModel& object, const Pose& X_OH, int i,
                   const std::vector<int>& own, double least, Eigen::VectorXd& q) {
  const auto n = static_cast<Eigen::Index>(own.size());
  Eigen::VectorXd now(n), open(n), lo(n), hi(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    now[k] = q[own[k]];
    open[k] = hand.openConfiguration()[own[k]];
    lo[k] = hand.lowerLimits()[own[k]];
    hi[k] = hand.upperLimits()[own[k]];
  }
  std::vector<Eigen::VectorXd> candidates, grid;
  for (double share : {0.25, 0.5, 1.0}) candidates.push_back(now + share * (open - now));
  const int levels = 5, cells = static_cast<int>(std::pow(levels, n));
  for (int c = 0; c < cells; ++c) {
    Eigen::VectorXd v(n);
    for (Eigen::Index k = 0, rest = c; k < n; ++k, rest /= levels)
      v[k] = lo[k] + (hi[k] - lo[k]) * static_cast<double>(rest % levels) / (levels - 1);
    grid.push_back(v);
  }
  std::sort(grid.begin(), grid.end(), [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - now).squaredNorm() < (b - now).squaredNorm();
  });
  candidates.insert(candidates.end(), grid.begin(), grid.end());
  kinematics::HandData data(hand);
  for (const auto& v : candidates) {
    for (Eigen::Index k = 0; k < n; ++k) q[own[k]] = v[k];
    const Eigen::Vector3d p_O = X_OH * kinematics::fingertipContacts(hand, q, data)[i].p;
    const Eigen::Index s = object.nearestSurfaceSample(p_O);
    if ((p_O - object.surfacePoints().col(s)).dot(object.surfaceNormals().col(s)) >= least) return true;
  }
  return false;
}

}  // namespace

std::optional<Eigen::VectorXd> approachPreshape(const kinematics::HandModel& hand, const ObjectModel& object,
                                                const Eigen::VectorXd& q_hand, const Pose& X_OH,
                                                const std::vector<Contact>& contacts,
                                                const MotionOptions& options) {
  const int f = hand.numFingertips();
  if (static_cast<int>(contacts.size()) != f)
    throw InvalidArgument(describeMismatch("approachPreshape contacts",
                                           std::to_string(f) + " (one per fingertip)",
                                           std::to_string(contacts.size())));
  const double least = 0.25 * options.release_opening;
  const auto backed =
      detail::moveFingertipsAlongNormals(hand, q_hand, X_OH, contacts, options.release_opening);
  Eigen::VectorXd q = backed.q;
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  // A finger that cannot back off so (a joint at its limit) opens its own joints instead (openOwnJoints);
  // with several fingertips on one joint it must have joints of its own (the SDH's fingers have two).
  for (int i = 0; i < f; ++i) {
    if (backed.moved[static_cast<std::size_t>(i)] >= least) continue;
    const auto own = jointsMovingOnly(hand, data, i);
    if (own.empty() || own.size() > 3 || !openOwnJoints(hand, object, X_OH, i, own, least, q))
      return std::nullopt;
  }
  return q;
}

}  // namespace tipgrasp::grasping
