#pragma once
// The MJCF text of a cell with its arm, hand and objects (robot_io/src/mjcf_scene.cpp), and the names it
// gives them: arm joints "arm_<joint>", hand joints "hand_<joint>", the hand's root body "hand_root", objects
// "object_<i>" (the target 0, then the others), hand actuators "act_<k>" in the hand's actuated order.

#include <string>
#include <vector>

#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/robot_io/executor.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace tipgrasp::robot_io::detail {

std::string mjcfScene(const kinematics::Cell& cell, const kinematics::HandModel& hand,
                      const std::vector<SceneObject>& objects, const PhysicsOptions& options);

}  // namespace tipgrasp::robot_io::detail
