#include "tipgrasp/grasping/placement.hpp"

#include <numbers>

namespace tipgrasp::grasping {

Pose restingPoseOnTable(const ObjectModel& object, double x, double y, double yaw) {
  Eigen::Index longest = 0;
  object.size().maxCoeff(&longest);
  Eigen::Matrix3d R_up = Eigen::Matrix3d::Identity();
  if (longest == 0)
    R_up = Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  if (longest == 1)
    R_up = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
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
