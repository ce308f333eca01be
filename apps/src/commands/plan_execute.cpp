// `tipgrasp plan --executor sim` (tipgrasp-cell only: it links the cell's planner and MuJoCo).
#include <iostream>
#include <memory>
#include <optional>

#include "cell_commands.hpp"
#include "plan_args.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/cell.hpp"

namespace tipgrasp::apps::commands {

// plan --executor sim: the plan as execute makes it (arm and motion in the loop), run in MuJoCo; the plan's
// report with the run's beside it ("execution"); recorded only if it succeeded. Exit 0 for a success.
int planAndExecute(const PlanArgs& a) {
  const auto obj =
      loadObjectArgument(a.object, a.unit.empty() ? std::nullopt : std::optional(a.unit), a.cache_dir);
  const learning::PlanningSession session(loadHand(a.hand), a.cache_dir, a.heuristic);
  Rng rng(a.seed);
  const auto cell = std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(a.cell.empty() ? defaultCellFile() : std::filesystem::path(a.cell)));
  std::optional<Eigen::VectorXd> pose;
  if (!a.pose.empty()) pose = parseNumberList(a.pose, "--pose");
  PickOptions pick;
  pick.planner = a.planner;
  const auto [X_WO, r] = pickInCell(session, cell, obj, session.hfts(obj), pose, a.seed, pick, rng);
  auto execution = pickReport(session, obj, X_WO, r, pick, a.seed);
  Json report = execution["plan"];
  execution.erase("plan");
  report["execution"] = execution;
  if (a.record)
    report["recorded_experience"] =
        r.status == PickStatus::Succeeded
            ? Json(recordExperience(a.heuristic.memory, session.hand(), obj, r.plan.result,
                                    robot_io::toString(r.execution.outcome)))
            : Json(nullptr);
  printAndWrite(formatJson(report), a.json_file);
  return r.status == PickStatus::Succeeded ? 0 : 1;
}

}  // namespace tipgrasp::apps::commands
