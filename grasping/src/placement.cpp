#include "tipgrasp/grasping/placement.hpp"

#include <numbers>

namespace tipgrasp::grasping {

namespace {

// The rotation that turns the object's bounding-box axis `up` onto W's z: its longest (standing) or its
// shortest (lying flat, the side nearer the centre of mass down).
Eigen::Matrix3d upRotation(const ObjectModel& object) {
  Eigen::Index up = 0;
  if (object.restsFlat())
    object.size().minCoeff(&up);
  else
    object.size().maxCoeff(&up);
  Eigen::Matrix3d R_up = Eigen::Matrix3d::Identity();
  if (up == 0) R_up = Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  if (up == 1) R_up = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double com = object.centerOfMass()[up],
               mid = 0.5 * (object.boundingBoxMin()[up] + object.boundingBoxMax()[up]);
  if (object.restsFlat() && com > mid)  // the heavier side down: turned over about W's x
    R_up = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix() * R_up;
  return R_up;
}

}  // namespace

Pose restingPoseOnTable(const ObjectModel& object, double x, double y, double yaw) {
  const Eigen::Matrix3d R_up = upRotation(object);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_up;
  const Eigen::Matrix3Xd V = R * object.surfacePoints();
  const Eigen::Vector3d lo = object.hasMesh()
                                 ? Eigen::Vector3d((R * object.mesh().vertices).rowwise().minCoeff())
                                 : Eigen::Vector3d(V.rowwise().minCoeff());
  const Eigen::Vector3d hi = object.hasMesh()
                                 ? Eigen::Vector3d((R * object.mesh().vertices).rowwise().maxCoeff())
                                 : Eigen::Vector3d(V.rowwise().maxCoeff());
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = Eigen::Vector3d(x - 0.5 * (lo.x() + hi.x()), y - 0.5 * (lo.y() + hi.y()), -lo.z());
  return X;
}

}  // namespace tipgrasp::grasping
