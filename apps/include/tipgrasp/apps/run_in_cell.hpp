#pragma once
/// `tipgrasp run SOURCE --executor sim`: perceive one frame, then pick every recognized object in turn with
/// the cell's arm, the plan made on the perceived pose with the scene map (the table and the other objects'
/// voxels) in the collision checks, the pick-and-place run in MuJoCo on the world as it really is.
///
/// The simulated world: a recording's ground truth (each object's catalog model at its true pose) when the
/// source has one, else the recognized objects at their perceived poses. A recognized object is matched to
/// the ground-truth object of its id nearest it (its centre within RunInCellOptions::match_distance); an
/// unknown one, planned on its cloud completed from the one view (PlanningTarget), to the ground-truth
/// object of any id nearest the completed cloud's centre (within the same distance), whose true model the
/// simulation then runs. Objects moved by earlier picks stay where the simulation left them (in the bin, or
/// wherever they fell).
/// Frames: W the cell's world (the recordings' world: table top z = 0, z up), C the camera. Units: metres,
/// radians, seconds.

#include <string>

#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/cell.hpp"

namespace tipgrasp::apps {

struct RunInCellOptions {
  /// Perception, planner budget and seed as for `run` (RunOptions::planner is the pick's planner; its scene
  /// is set per object).
  RunOptions run;
  /// The pick's trials and motion (PickOptions::planner is replaced by run.planner).
  PickOptions pick;
  /// Largest distance between a perceived object's centre and the ground-truth object's it is matched to,
  /// m (> 0). Default 0.05.
  double match_distance = 0.05;
  /// The close's squeeze (grasping::MotionOptions::squeeze) for an object planned on its completed cloud,
  /// m (≥ 0): its contacts lie up to ~1 cm off the true surface, and a fingertip whose target stops short of
  /// the surface holds nothing (the fingers' torque limit stops them where the surface is nearer). Default
  /// 0.004.
  double unknown_squeeze = 0.004;
  /// Runs the picks on this executor (the hardware: HardwareExecutor) instead of MuJoCo; then the world is
  /// the real one (report "world": "real"): no simulated world is built or matched, and every object that
  /// plans is picked at its perceived pose; a device fault ends the run (report "stopped": its reason).
  /// Null (the default): MuJoCo.
  const robot_io::Executor* executor = nullptr;
};

/// Runs the frame of `source` (RunOptions::perceive.frame, default the first) in `cell`. The camera pose is
/// the frame's (recordings) or else the cell's X_WC. Returns the perception report with "world"
/// ("ground_truth" or "perceived"), "picks": per perceived object {"object", "id", "status" (a
/// PickStatus, or "unknown_object" (an unknown object in a perceived world) / "not_in_world" /
/// "unplannable" when nothing was run), "reason", "trials", "X_WO" (perceived; an unknown object's table
/// frame, PlanningTarget), "world_id", "X_WO_world", "pose_error_m" (planned
/// centre of mass to the true one), "plan" {status, q1, X_OH, contacts}, "motion" {status, duration_s},
/// "physics", "time_s"; unknown objects also "completion" and "contacts_observed"}, and "picked": how many
/// ended in the bin. Throws InvalidArgument for a
/// missing frame or a bad option.
Json runInCell(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, std::shared_ptr<const kinematics::Cell> cell,
               const RunInCellOptions& options);

}  // namespace tipgrasp::apps
