#pragma once
/// Scene files a person can look at, as colour-per-vertex PLY (ASCII; opens in MeshLab, Blender,
/// CloudCompare, ...): a grasp (the object, the hand's links and the contacts, object frame) and the cell at
/// one instant of a motion (world frame). Metres.

#include <filesystem>
#include <string>
#include <vector>

#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::grasping {

/// Object grey, hand links blue, planned contacts red, fingertip pads green. Throws FileError if unwritable.
void writeGraspScenePly(const std::filesystem::path& file, const ObjectModel& object,
                        const kinematics::HandModel& hand, const Eigen::VectorXd& q, const Pose& X_OH,
                        const std::vector<Contact>& contacts_O);

/// An object resting (or moving) in the world: its model and its frame in W. The model must outlive the use.
struct PlacedObject {
  const ObjectModel* object = nullptr;
  Pose X_WO = Pose::Identity();
};

/// The cell at one instant, in the world frame W (metres): the table, the bin and the fixed obstacles brown,
/// the arm's links at q_arm (rad) orange, the hand's at q_hand blue, the objects grey. Throws InvalidArgument
/// for a cell without an arm, a null object or joint values of the wrong size or with NaN; FileError if
/// unwritable.
void writeCellScenePly(const std::filesystem::path& file, const kinematics::Cell& cell,
                       const kinematics::HandModel& hand, const Eigen::VectorXd& q_arm,
                       const Eigen::VectorXd& q_hand, const std::vector<PlacedObject>& objects);

}  // namespace tipgrasp::grasping
