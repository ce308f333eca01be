#include "tipgrasp/apps/execute_commands.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/placement.hpp"
#include "tipgrasp/grasping/scene_export.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace tipgrasp::apps {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// "; the arm reached none of the N hand poses ..." when every hand pose the plan tried (in the screen or
// after the refinement) had no IK solution and none got as far as the validation: the object is out of
// the arm's reach. Else "".
std::string beyondReach(const grasping::PlanStatistics& st) {
  const long unreachable = st.arm_failures[static_cast<int>(grasping::ArmCheckFailure::GraspUnreachable)] +
                           st.screen_arm_rejections;
  long validated = 0;
  for (const int n : st.validation_failures) validated += n;
  if (unreachable == 0 || validated > 0 ||
      st.refinements > st.arm_failures[static_cast<int>(grasping::ArmCheckFailure::GraspUnreachable)])
    return "";
  return "; the arm reached none of the " + std::to_string(unreachable) +
         " hand poses it tried (no inverse-kinematics solution): the object is beyond its reach";
}

}  // namespace

std::filesystem::path defaultCellFile() {
  return kinematics::defaultCellPath(TIPGRASP_DATA_DIR);
}

Pose placementOnTable(const grasping::ObjectModel& object, const kinematics::Cell& cell,
                      const Eigen::VectorXd& x_y_yaw, const std::string& what) {
  if (x_y_yaw.size() != 3 || !x_y_yaw.allFinite())
    throw InvalidArgument(
        describeMismatch(what, "x, y, yaw (m, m, rad; finite)", std::to_string(x_y_yaw.size()) + " numbers"));
  const Eigen::Vector3d p_T = cell.table.X_WBox.inverse() * Eigen::Vector3d(x_y_yaw[0], x_y_yaw[1], 0.0);
  if (std::abs(p_T.x()) > 0.5 * cell.table.size.x() || std::abs(p_T.y()) > 0.5 * cell.table.size.y())
    throw InvalidArgument(describeMismatch(
        what, "x, y on the table of " + cell.source,
        "(" + formatValue(x_y_yaw[0]) + ", " + formatValue(x_y_yaw[1]) + "), off the table"));
  return grasping::restingPoseOnTable(object, x_y_yaw[0], x_y_yaw[1], x_y_yaw[2]);
}

Pose seededPlacement(const grasping::ObjectModel& object, const kinematics::Cell& cell, std::uint64_t seed) {
  Rng rng(seed);
  const auto& region = cell.placement;
  const double x = rng.uniform(region.x[0], region.x[1]), y = rng.uniform(region.y[0], region.y[1]),
               yaw = rng.uniform(region.yaw[0], region.yaw[1]);
  return grasping::restingPoseOnTable(object, x, y, yaw);
}

const char* toString(PickStatus status) {
  switch (status) {
    case PickStatus::Succeeded:
      return "succeeded";
    case PickStatus::Failed:
      return "failed";
    case PickStatus::Unreachable:
      return "unreachable";
    case PickStatus::NoGrasp:
      return "no_grasp";
  }
  return "unknown";
}

PickResult pickAndPlace(const learning::PlanningSession& session,
                        std::shared_ptr<const grasping::ArmGraspChecker> arm,
                        const robot_io::Executor& executor, const grasping::ObjectModel& object,
                        const grasping::Hfts& hfts, const Pose& X_WO,
                        std::shared_ptr<const grasping::SceneObstacles> scene,
                        const std::vector<robot_io::SceneObject>& others, const PickOptions& options,
                        Rng& rng, const std::optional<robot_io::SceneObject>& world_target) {
  if (!arm) throw InvalidArgument(describeMismatch("pickAndPlace", "an arm checker", "none"));
  if (options.max_trials < 1)
    throw InvalidArgument(
        describeMismatch("PickOptions.max_trials", ">= 1", formatValue(options.max_trials)));
  grasping::checkMotionOptions(options.motion);
  grasping::PlannerOptions planner = options.planner;
  planner.scene.arm = arm;
  planner.scene.X_WO = X_WO;
  planner.scene.obstacles = scene;
  if (options.motion_in_planner) planner.scene.motion = options.motion;
  PickResult r;
  r.planner_options = planner;
  bool any_grasp = false;
  while (r.trials < options.max_trials) {
    if (!r.reason.empty()) r.retried.push_back(r.reason);
    ++r.trials;
    auto start = std::chrono::steady_clock::now();
    r.plan = session.plan(object, hfts, planner, rng);
    auto& g = r.plan.result;
    // Motion planning inside the planner, R*'s attempt included when the plan fell back to R.
    const double in_planner =
        g.stats.motion_time_s +
        (r.plan.fellBack() && r.plan.rstar_attempt ? r.plan.rstar_attempt->stats.motion_time_s : 0.0);
    r.plan_s += secondsSince(start) - in_planner;
    r.motion_s += in_planner;
    if (!g.found()) {
      r.reason = std::string("planner: ") + grasping::toString(g.status) + beyondReach(g.stats) + " (" +
                 grasping::refusalCounts(g.stats) + ")";
      continue;
    }
    any_grasp = true;
    if (g.motion) {
      r.motion = std::move(*g.motion);
      g.motion.reset();
      break;
    }
    start = std::chrono::steady_clock::now();
    r.motion = grasping::planPickAndPlace(*arm, object, X_WO, g.q, g.X_OH, g.contacts, scene.get(),
                                          planner.validation, options.motion, rng);
    r.motion_s += secondsSince(start);
    if (r.motion.planned()) break;
    r.reason = std::string("motion: ") + grasping::toString(r.motion.status) + ": " + r.motion.reason;
  }
  if (!r.motion.planned()) {
    r.status = any_grasp ? PickStatus::Unreachable : PickStatus::NoGrasp;
    r.execution.reason = r.reason;
    return r;
  }
  const auto start = std::chrono::steady_clock::now();
  r.execution =
      executor.execute({world_target.value_or(robot_io::SceneObject{&object, X_WO}), others, &r.motion});
  r.execute_s = secondsSince(start);
  r.status = r.execution.succeeded() ? PickStatus::Succeeded : PickStatus::Failed;
  r.reason = r.execution.succeeded()
                 ? ""
                 : std::string(robot_io::toString(r.execution.outcome)) + ": " + r.execution.reason;
  return r;
}

CellPick pickInCell(const learning::PlanningSession& session, std::shared_ptr<const kinematics::Cell> cell,
                    const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                    const std::optional<Eigen::VectorXd>& x_y_yaw, std::uint64_t placement_seed,
                    const PickOptions& options, Rng& rng, const robot_io::Executor* executor) {
  CellPick out;
  out.X_WO = x_y_yaw ? placementOnTable(object, *cell, *x_y_yaw, "--pose")
                     : seededPlacement(object, *cell, placement_seed);
  const auto arm =
      std::make_shared<const grasping::ArmGraspChecker>(cell, session.hand(), session.planner().validator());
  const robot_io::MujocoExecutor sim(cell, session.hand());
  out.result = pickAndPlace(session, arm, executor ? *executor : sim, object, hfts, out.X_WO,
                            grasping::tableOnlyScene(out.X_WO), {}, options, rng);
  return out;
}

Json pickReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                const Pose& X_WO, const PickResult& r, const PickOptions& options, std::uint64_t seed) {
  const bool moved = r.motion.planned();
  Json waypoints = Json::array();  // each segment's end: both groups' joints
  if (moved)
    for (std::size_t i = 0; i < r.motion.segments.size(); ++i) {
      const double t = r.motion.segmentStart(static_cast<int>(i)) + r.motion.segments[i].duration();
      const auto s = r.motion.at(t);
      waypoints.push_back(Json{{"after", r.motion.segments[i].name},
                               {"t_s", t},
                               {"q_arm", toJson(s.q_arm)},
                               {"q_hand", toJson(s.q_hand)}});
    }
  Json motion = grasping::toJson(r.motion);
  motion["key_configurations"] = waypoints;
  const auto& arm = r.plan.result.arm;
  return Json{{"status", toString(r.status)},
              {"reason", r.reason},
              {"trials", r.trials},
              {"retried", r.retried},
              {"object", object.name()},
              {"X_WO", toJson(X_WO)},
              {"plan", planReport(session, object, r.plan, r.planner_options, seed)},
              {"q_arm", arm && arm->executable() ? toJson(arm->q_grasp) : Json::array()},
              {"motion", motion},
              {"physics", moved ? robot_io::toJson(r.execution) : Json(nullptr)},
              {"time_s", {{"plan", r.plan_s}, {"motion", r.motion_s}, {"simulate", r.execute_s}}},
              {"params", {{"max_trials", options.max_trials}, {"motion", grasping::toJson(options.motion)}}}};
}

std::vector<std::filesystem::path> writeExecutionFrames(const std::filesystem::path& dir,
                                                        const kinematics::Cell& cell,
                                                        const kinematics::HandModel& hand,
                                                        const grasping::ObjectModel& object,
                                                        const std::vector<robot_io::SceneObject>& others,
                                                        const robot_io::ExecutionResult& execution) {
  std::vector<std::filesystem::path> files;
  for (std::size_t k = 0; k < execution.snapshots.size(); ++k) {
    const auto& s = execution.snapshots[k];
    std::vector<grasping::PlacedObject> placed{{&object, s.X_WO.at(0)}};
    for (std::size_t i = 0; i < others.size() && i + 1 < s.X_WO.size(); ++i)
      placed.push_back({others[i].object, s.X_WO[i + 1]});
    char name[64];
    std::snprintf(name, sizeof name, "%02zu_%s.ply", k, s.name.c_str());
    files.push_back(dir / name);
    grasping::writeCellScenePly(files.back(), cell, hand, s.q_arm, s.q_hand, placed);
  }
  return files;
}

}  // namespace tipgrasp::apps
