#pragma once
/// A robot cell: the arm and where it stands, the hand on its flange, the table, the bin, the camera and any
/// fixed obstacles, read from a JSON cell file (format: docs/cell.md).
///
/// Frames: W is the world (the table top is the plane z = 0, z up, as in tipgrasp's recordings); B the arm's
/// base link; T the arm's tip link; H the hand's root link; C the camera's optical frame. Units: metres,
/// radians.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"

namespace tipgrasp::kinematics {

/// A box obstacle: its centre frame in W and its full side lengths (m).
struct CellBox {
  std::string name;
  Pose X_WBox = Pose::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

/// An open-topped bin: outer size (m) and wall thickness (m); X_WBin is the centre of its floor's underside.
struct CellBin {
  Pose X_WBin = Pose::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double wall = 0.01;
  /// The floor and four walls as boxes.
  std::vector<CellBox> boxes() const;
  /// True if the point (W) is inside the bin's inner volume.
  bool contains(const Eigen::Vector3d& p_W) const;
};

/// Where objects may be placed on the table: x, y (m, W) and yaw (rad) ranges.
struct PlacementRegion {
  Eigen::Vector2d x{0.0, 0.0}, y{0.0, 0.0}, yaw{-3.141592653589793, 3.141592653589793};
};

struct Cell {
  std::string source;  ///< the file it was read from (for messages)
  std::shared_ptr<const ArmModel> arm;
  Pose X_WB = Pose::Identity();  ///< the arm's base link in W
  std::filesystem::path hand_urdf;
  /// The hand's root frame in the arm's tip frame (the mount, adapter included).
  Pose X_TH = Pose::Identity();
  CellBox table;
  CellBin bin;
  Pose X_WC = Pose::Identity();
  std::vector<CellBox> obstacles;  ///< fixed obstacles other than the table and the bin (a pedestal, a wall)
  PlacementRegion placement;

  /// The table, the bin's boxes and the obstacles: everything fixed the arm and hand must not touch.
  std::vector<CellBox> fixedBoxes() const;
  /// The arm's tip pose in B that puts the hand's root at X_WH.
  Pose X_BT(const Pose& X_WH) const { return X_WB.inverse() * X_WH * X_TH.inverse(); }
  /// The hand's root in W for arm joint values q.
  Pose X_WH(const Eigen::VectorXd& q) const { return X_WB * armTipPose(*arm, q) * X_TH; }
};

/// Reads a cell file; relative model paths resolve against its folder. Throws FileError (missing, not JSON)
/// or ModelError naming the field (a NaN pose, a non-positive size, a placement region not over the table, a
/// mount link the arm does not have).
Cell loadCell(const std::filesystem::path& file);
/// The same from parsed JSON.
Cell cellFromJson(const Json& j, const std::filesystem::path& base_dir, const std::string& source);

/// The bundled default cell (datasets/cells/kr5_table.json): the KR5 beside a table, a bin next to the table.
std::filesystem::path defaultCellPath(const std::filesystem::path& data_dir);

}  // namespace tipgrasp::kinematics
