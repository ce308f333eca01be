// `tipgrasp execute`: one object in the cell, planned with the arm, moved and run in physics.
#include <iostream>
#include <memory>
#include <optional>

#include "cell_commands.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/hardware_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace tipgrasp::apps::commands {
Command addExecute(CLI::App& app) {
  struct Args {
    std::string hand, object, unit, cell, pose, json_file, frames_dir, executor = "sim";
    std::string cache_dir = grasping::defaultCacheDirectory().string();
    std::uint64_t seed = 1;
    PickOptions pick;
    HardwarePorts ports;
    bool alpha_given = false, record = false;
    learning::HeuristicChoice heuristic;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "execute", "Plan a grasp the arm can execute, its pick-and-place motion, and run it in physics (JSON)");
  cmd->add_option("--object", a->object,
                  "Catalog name (datasets/objects/catalog.json) or a mesh file (PLY, STL, OBJ)")
      ->required();
  cmd->add_option("--unit", a->unit, "Unit of a mesh file: m, cm or mm (default m)");
  cmd->add_option("--cell", a->cell, "Cell file (docs/cell.md; default: the bundled KR5 cell)");
  cmd->add_option("--hand", a->hand, "Bundled hand name or URDF path (default: the cell's hand)");
  cmd->add_option("--pose", a->pose,
                  "Where the object rests on the table: x,y,yaw in W (m, m, rad; default: drawn by --seed "
                  "from the cell's placement region)");
  cmd->add_option("--seed", a->seed, "Seed of the placement, the planner and the motion")
      ->capture_default_str();
  cmd->add_option("--heuristic", a->heuristic.kind, "kdtree, forest or rstar (the last two need --memory)")
      ->check(CLI::IsMember({"kdtree", "forest", "rstar"}))
      ->capture_default_str();
  cmd->add_option("--memory", a->heuristic.memory, "Memory database (made by tipgrasp evolve)");
  cmd->add_flag("--record", a->record,
                "Store the grasp in --memory as an experience if it succeeded in physics (with its outcome)");
  cmd->add_option(
         "--executor", a->executor,
         "Where the motion runs: sim (MuJoCo) or hardware (the SDH and the KR5 over RSI: --hand-port, "
         "--arm-port, --pose; docs/hardware.md)")
      ->check(CLI::IsMember({"sim", "hardware"}))
      ->capture_default_str();
  addHardwareOptions(*cmd, a->ports);
  cmd->add_option("--time-limit", a->pick.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  cmd->add_option("--max-trials", a->pick.max_trials, "Plans tried until one has a motion (>= 1)")
      ->capture_default_str();
  cmd->add_option_function<double>(
      "--alpha",
      [a](double alpha) {
        a->pick.planner.search.alpha = alpha;
        a->alpha_given = true;
      },
      "Weight of reachability R in Q + alpha R (default 3 for kdtree, 0.5 for forest and rstar)");
  cmd->add_option("--json", a->json_file, "Also write the result to this file");
  cmd->add_option("--frames", a->frames_dir,
                  "Write the cell at the motion's key instants as PLY scenes (world frame) into this folder");
  cmd->add_option("--cache", a->cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  return {
      cmd, [a] {
        if (a->executor == "hardware") installEmergencyStopSignals();
        if (a->record && a->heuristic.memory.empty())
          throw InvalidArgument(
              describeMismatch("execute --record", "a memory database (--memory DB)", "none"));
        if (a->pick.max_trials < 1)
          throw InvalidArgument(describeMismatch("--max-trials", ">= 1", std::to_string(a->pick.max_trials)));
        const auto cell = std::make_shared<const kinematics::Cell>(
            kinematics::loadCell(a->cell.empty() ? defaultCellFile() : std::filesystem::path(a->cell)));
        const auto obj = loadObjectArgument(
            a->object, a->unit.empty() ? std::nullopt : std::optional(a->unit), a->cache_dir);
        std::optional<Eigen::VectorXd> pose;
        if (!a->pose.empty()) pose = parseNumberList(a->pose, "--pose");
        const learning::PlanningSession session(
            loadHand(a->hand.empty() ? cell->hand_urdf.string() : a->hand), a->cache_dir, a->heuristic);
        if (!a->alpha_given) a->pick.planner.search.alpha = learning::defaultAlpha(a->heuristic.kind);
        Rng rng(a->seed);
        if (a->executor == "hardware" && !pose)
          throw InvalidArgument(describeMismatch("execute --executor hardware",
                                                 "--pose x,y,yaw (where the object really is)", "none"));
        const auto rig = a->executor == "hardware"
                             ? connectHardware(a->ports, "execute --executor hardware", session.hand(), cell)
                             : HardwareRig{};
        const auto [X_WO, r] = pickInCell(session, cell, obj, session.hfts(obj), pose, a->seed, a->pick, rng,
                                          rig.executor.get());
        auto report = pickReport(session, obj, X_WO, r, a->pick, a->seed);
        if (a->record)
          report["recorded_experience"] =
              r.status == PickStatus::Succeeded
                  ? Json(recordExperience(a->heuristic.memory, session.hand(), obj, r.plan.result,
                                          robot_io::toString(r.execution.outcome)))
                  : Json(nullptr);
        if (!a->frames_dir.empty()) {
          Json files = Json::array();
          for (const auto& f :
               writeExecutionFrames(a->frames_dir, *cell, session.hand(), obj, {}, r.execution))
            files.push_back(f.string());
          report["frames"] = files;
        }
        printAndWrite(formatJson(report), a->json_file);
        if (const int stopped = stoppedExitCode(r.execution, "execute")) return stopped;
        return r.status == PickStatus::Succeeded ? 0 : 1;
      }};
}

}  // namespace tipgrasp::apps::commands
