#pragma once
// Shared by the arm tests: the bundled cell, objects resting on its table, the table as a scene, and an
// independent exact box-into-box depth (separating axes, no FCL) of the arm's and hand's boxes in the cell's.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "planner_fixture.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping::test {

inline std::shared_ptr<const kinematics::Cell> defaultCell() {
  static const auto cell = std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(kinematics::defaultCellPath(TIPGRASP_DATA_DIR)));
  return cell;
}

// The object resting on the table (z = 0 of W) at (x, y), turned by yaw about W's z.
inline Pose onTable(const ObjectModel& object, double x, double y, double yaw) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, -object.boundingBoxMin().z());
  return X;
}

// Penetration of box A (size a, centre frame X_WA) into box B (size b, X_WB): exact, by separating axes; ≤ 0
// when they are apart.
inline double boxIntoBox(const Eigen::Vector3d& a, const Pose& X_WA, const Eigen::Vector3d& b,
                         const Pose& X_WB) {
  // Boxes whose circumscribed spheres are apart are separated: the negative gap, without the axes' test.
  const double gap = (X_WA.translation() - X_WB.translation()).norm() - 0.5 * (a.norm() + b.norm());
  if (gap > 0) return -gap;
  const Pose X_BA = X_WB.inverse() * X_WA;
  std::vector<Eigen::Vector3d> vertices, normals, edges;
  for (int i = 0; i < 8; ++i)
    vertices.push_back(X_BA * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * a.x(), (i & 2 ? 0.5 : -0.5) * a.y(),
                                              (i & 4 ? 0.5 : -0.5) * a.z()));
  for (int k = 0; k < 3; ++k) {
    normals.push_back(X_BA.linear().col(k));
    edges.push_back(X_BA.linear().col(k));
  }
  return convexPenetrationIntoBox(b / 2.0, vertices, normals, edges);
}

// The deepest penetration of any arm box (bodies 1..n) or hand box into any fixed box of the cell at arm
// joints q_arm and hand joints q_hand.
inline double deepestBoxPenetration(const kinematics::Cell& cell, const Eigen::VectorXd& q_arm,
                                    const Eigen::VectorXd& q_hand) {
  std::vector<std::pair<Eigen::Vector3d, Pose>> boxes;  // size, centre in W
  std::vector<Pose> X_BL;
  kinematics::armBodyPoses(*cell.arm, q_arm, X_BL);
  for (std::size_t b = 1; b < cell.arm->bodies().size(); ++b)
    for (const auto& s : cell.arm->bodies()[b].collision)
      if (s.type == kinematics::CollisionShape::Type::Box)
        boxes.push_back({s.size, cell.X_WB * X_BL[b] * s.X_LS});
  kinematics::HandData data(fx().hand);
  kinematics::forwardKinematics(fx().hand, q_hand, data);
  const Pose X_WH = cell.X_WH(q_arm);
  for (std::size_t l = 0; l < fx().hand.links().size(); ++l)
    for (const auto& s : fx().hand.links()[l].collision)
      if (s.type == kinematics::CollisionShape::Type::Box)
        boxes.push_back({s.size, X_WH * data.X_HL[l] * s.X_LS});
  double worst = 0.0;
  for (const auto& [size, X] : boxes)
    for (const auto& f : cell.fixedBoxes()) worst = std::max(worst, boxIntoBox(size, X, f.size, f.X_WBox));
  return worst;
}

}  // namespace tipgrasp::grasping::test
