#pragma once
/// `tipgrasp execute`: one object in the cell, from the plan to the bin. Plans a grasp the arm can execute
/// (the planner with the arm: learning::PlanningSession with PlannerOptions::scene.arm), plans its
/// pick-and-place motion (grasping::planPickAndPlace) and runs it on an executor (robot_io::Executor, the
/// MuJoCo simulation or a driver). Frames: W the world, O the object. Units: metres, radians, seconds.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/arm_grasp_check.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/learning/planning_session.hpp"
#include "tipgrasp/robot_io/executor.hpp"

namespace tipgrasp::apps {

/// The bundled default cell (datasets/cells/kr5_table.json).
std::filesystem::path defaultCellFile();

/// The object resting on the cell's table (grasping::restingPoseOnTable) at x_y_yaw = (x, y, yaw) in W (m,
/// m, rad). Throws InvalidArgument, naming `what`, for other than three finite numbers or a point off the
/// table.
Pose placementOnTable(const grasping::ObjectModel& object, const kinematics::Cell& cell,
                      const Eigen::VectorXd& x_y_yaw, const std::string& what = "placement");
/// The object resting on the table at (x, y, yaw) drawn uniformly from the cell's placement region with
/// Rng(seed).
Pose seededPlacement(const grasping::ObjectModel& object, const kinematics::Cell& cell, std::uint64_t seed);

struct PickOptions {
  /// The planner's options; pickAndPlace sets scene.arm, scene.X_WO and scene.obstacles from its arguments.
  grasping::PlannerOptions planner;
  grasping::MotionOptions motion;
  /// Plans tried until one has a planned motion (≥ 1): the paper's #Trials, counted the same way (a plan
  /// that finds no grasp counts). Default 3.
  int max_trials = 3;
  /// The planner plans each grasp's motion before it returns it (PlannerOptions::scene.motion), so that
  /// a plan's grasp is executable end to end; else it checks the arm's reach, approach and lift only and a
  /// grasp whose motion fails costs a trial. Default on.
  bool motion_in_planner = true;
};

enum class PickStatus {
  Succeeded,    ///< executed, and the object ended in the bin
  Failed,       ///< executed, and it did not (ExecutionResult::outcome says how)
  Unreachable,  ///< grasps were found, but none had a motion within max_trials
  NoGrasp,      ///< no plan found a grasp within max_trials
};
/// "succeeded", "failed", "unreachable", "no_grasp".
const char* toString(PickStatus status);

struct PickResult {
  PickStatus status = PickStatus::NoGrasp;
  /// Why it failed, in words (the executor's reason, the motion's, or the planner's status).
  std::string reason;
  /// Plans made (1..max_trials), and why each plan before the last was not used ("planner: <status>" or
  /// "motion: <status>: <reason>").
  int trials = 0;
  std::vector<std::string> retried;
  /// The last plan, its motion (planned when status is Succeeded or Failed) and the execution (outcome
  /// Unreachable and nothing run unless the motion was planned).
  learning::SessionPlan plan;
  /// The planner's options as the plans used them (PickOptions::planner with its scene set).
  grasping::PlannerOptions planner_options;
  grasping::PickPlaceMotion motion;
  robot_io::ExecutionResult execution;
  /// Wall-clock time of the plans (all trials, without their motion planning), of the motion planning (all
  /// trials, inside the planner or after it) and of the execution, s.
  double plan_s = 0.0, motion_s = 0.0, execute_s = 0.0;
};

/// Picks `object` resting at X_WO in `arm`'s cell (not null) and drops it in the bin. `scene`: what the hand
/// and the arm must not touch besides the cell's fixed boxes, in the object frame (the table's half-space,
/// other objects; may be null). `others`: the other objects for the executor (may be empty). `rng` draws the
/// planner's and the motion's random choices. `world_target`: the object as the executor's world has it
/// when that differs from what the plan believes (a perceived pose, or an unknown object planned on its
/// completed cloud, while the simulation runs the ground truth: the true model at its true pose; it must
/// outlive the call); default `object` at X_WO.
PickResult pickAndPlace(const learning::PlanningSession& session,
                        std::shared_ptr<const grasping::ArmGraspChecker> arm,
                        const robot_io::Executor& executor, const grasping::ObjectModel& object,
                        const grasping::Hfts& hfts, const Pose& X_WO,
                        std::shared_ptr<const grasping::SceneObstacles> scene,
                        const std::vector<robot_io::SceneObject>& others, const PickOptions& options,
                        Rng& rng, const std::optional<robot_io::SceneObject>& world_target = std::nullopt);

/// One pick in a cell as the commands run it: the object at `x_y_yaw` (x, y, yaw in W; see
/// placementOnTable) or, without it, at seededPlacement(object, cell, placement_seed); the table as the only
/// obstacle; the arm checked with the session's hand and validator; the motion run by `executor`, or in
/// MuJoCo (robot_io::MujocoExecutor) when it is null; the planner's and the motion's random choices from
/// `rng`.
struct CellPick {
  Pose X_WO = Pose::Identity();
  PickResult result;
};
CellPick pickInCell(const learning::PlanningSession& session, std::shared_ptr<const kinematics::Cell> cell,
                    const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                    const std::optional<Eigen::VectorXd>& x_y_yaw, std::uint64_t placement_seed,
                    const PickOptions& options, Rng& rng, const robot_io::Executor* executor = nullptr);

/// The JSON of `tipgrasp execute` (docs/cli.md "execute"): status, reason, trials, plan (planReport),
/// q_arm, motion {status, duration_s, waypoints, segments}, physics (the executor's result), time_s {plan,
/// motion, simulate}.
Json pickReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                const Pose& X_WO, const PickResult& result, const PickOptions& options, std::uint64_t seed);

/// --frames DIR: one cell scene PLY per snapshot of the execution (world frame; NN_<instant>.ply), the
/// objects where the executor saw them. Returns the files written.
std::vector<std::filesystem::path> writeExecutionFrames(const std::filesystem::path& dir,
                                                        const kinematics::Cell& cell,
                                                        const kinematics::HandModel& hand,
                                                        const grasping::ObjectModel& object,
                                                        const std::vector<robot_io::SceneObject>& others,
                                                        const robot_io::ExecutionResult& execution);

}  // namespace tipgrasp::apps
