#pragma once
/// Scene files a person can look at: the object, the hand's links at a grasp, and the contacts, as one
/// colour-per-vertex PLY (ASCII) in the object frame, metres. Opens in MeshLab, Blender, CloudCompare, ...

#include <filesystem>
#include <vector>

#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::grasping {

/// Object grey, hand links blue, planned contacts red, fingertip pads green. Throws FileError if unwritable.
void writeGraspScenePly(const std::filesystem::path& file, const ObjectModel& object,
                        const kinematics::HandModel& hand, const Eigen::VectorXd& q, const Pose& X_OH,
                        const std::vector<Contact>& contacts_O);

}  // namespace tipgrasp::grasping
