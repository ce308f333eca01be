#include "tipgrasp/kinematics/forward_kinematics.hpp"

#include <string>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::kinematics {

HandData::HandData(const HandModel& model)
    : joint_positions(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.joints().size()))),
      X_HJ(model.joints().size(), Pose::Identity()),
      X_HL(model.links().size(), Pose::Identity()) {}

void forwardKinematics(const HandModel& model, const Eigen::VectorXd& q, HandData& data) {
  if (q.size() != model.numActuated())
    throw InvalidArgument(describeMismatch("forwardKinematics(" + model.name() + ")",
                                           std::to_string(model.numActuated()) + " joint values",
                                           std::to_string(q.size())));
  if (!q.allFinite())
    throw InvalidArgument(
        describeMismatch("forwardKinematics(" + model.name() + ")", "finite joint values", "NaN or inf"));
  if (data.X_HL.size() != model.links().size() || data.X_HJ.size() != model.joints().size())
    throw InvalidArgument(describeMismatch("forwardKinematics(" + model.name() + ")",
                                           "a HandData made for this model", "one of another size"));
  const auto& joints = model.joints();
  data.X_HL[0] = Pose::Identity();
  for (int ji : model.jointOrder()) {
    const Joint& j = joints[ji];
    Pose& X_HJ = data.X_HJ[ji];
    X_HJ = data.X_HL[j.parent_link] * j.X_PJ;
    Pose& X_HC = data.X_HL[j.child_link];
    if (j.type == JointType::Fixed) {
      data.joint_positions[ji] = 0.0;
      X_HC = X_HJ;
      continue;
    }
    const double theta = j.multiplier * q[j.source] + j.offset;
    data.joint_positions[ji] = theta;
    if (j.type == JointType::Prismatic) {
      X_HC = X_HJ;
      X_HC.translation() += X_HJ.linear() * (theta * j.axis);
    } else {
      X_HC.translation() = X_HJ.translation();
      X_HC.linear() = X_HJ.linear() * Eigen::AngleAxisd(theta, j.axis).toRotationMatrix();
    }
  }
}

std::vector<Contact> fingertipContacts(const HandModel& model, const HandData& data) {
  std::vector<Contact> out;
  out.reserve(model.fingertips().size());
  for (const auto& f : model.fingertips()) {
    const Pose& X_HL = data.X_HL[f.link];
    out.push_back(Contact{X_HL * f.p_L, X_HL.linear() * f.n_L});
  }
  return out;
}

std::vector<Contact> fingertipContacts(const HandModel& model, const Eigen::VectorXd& q, HandData& data) {
  forwardKinematics(model, q, data);
  return fingertipContacts(model, data);
}

FingertipJacobian fingertipJacobian(const HandModel& model, const HandData& data, int fingertip) {
  if (fingertip < 0 || fingertip >= model.numFingertips())
    throw InvalidArgument(
        describeMismatch("fingertipJacobian(" + model.name() + ")",
                         "a fingertip index in [0, " + std::to_string(model.numFingertips()) + ")",
                         std::to_string(fingertip)));
  const auto& f = model.fingertips()[fingertip];
  const Pose& X_HL = data.X_HL[f.link];
  const Eigen::Vector3d p = X_HL * f.p_L;
  const Eigen::Vector3d n = X_HL.linear() * f.n_L;
  FingertipJacobian J{Eigen::Matrix3Xd::Zero(3, model.numActuated()),
                      Eigen::Matrix3Xd::Zero(3, model.numActuated())};
  for (int link = f.link; model.links()[link].parent_joint >= 0;) {
    const int ji = model.links()[link].parent_joint;
    const Joint& j = model.joints()[ji];
    link = j.parent_link;
    if (j.type == JointType::Fixed) continue;
    const Eigen::Vector3d axis_H = data.X_HJ[ji].linear() * j.axis;
    if (j.type == JointType::Prismatic) {
      J.J_p.col(j.source) += j.multiplier * axis_H;
    } else {
      J.J_p.col(j.source) += j.multiplier * axis_H.cross(p - data.X_HJ[ji].translation());
      J.J_n.col(j.source) += j.multiplier * axis_H.cross(n);
    }
  }
  return J;
}

}  // namespace tipgrasp::kinematics
