#pragma once
/// `tipgrasp run SOURCE --executor sim`: perceive one frame, then pick every recognized object in turn with
/// the cell's arm, the plan made on the perceived pose with the scene map (the table and the other objects'
/// voxels) in the collision checks, the pick-and-place run in MuJoCo on the world as it really is.
///
/// The simulated world: a recording's ground truth (each object's catalog model at its true pose) when the
/// source has one, else the perceived objects at their perceived poses. A perceived object is matched to
/// the ground-truth object of its id nearest it (its centre within RunInCellOptions::match_distance);
/// objects moved by earlier picks stay where the simulation left them (in the bin, or wherever they fell).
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
};

/// Runs the frame of `source` (RunOptions::perceive.frame, default the first) in `cell`. The camera pose is
/// the frame's (recordings) or else the cell's X_WC. Returns the perception report with "world"
/// ("ground_truth" or "perceived"), "picks": per perceived object {"object", "id", "status" (a
/// PickStatus, or "unknown_object" / "not_in_world" when nothing was run), "reason", "trials", "X_WO"
/// (perceived), "X_WO_world", "pose_error_m", "plan" {status, q1, X_OH, contacts}, "motion" {status,
/// duration_s}, "physics", "time_s"}, and "picked": how many ended in the bin. Throws InvalidArgument for a
/// missing frame or a bad option.
Json runInCell(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, std::shared_ptr<const kinematics::Cell> cell,
               const RunInCellOptions& options);

}  // namespace tipgrasp::apps
