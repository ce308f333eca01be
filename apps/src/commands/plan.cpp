// `tipgrasp plan`: one grasp on a catalog object or a mesh, with the kd-tree, R or R*.
#include <iostream>
#include <memory>
#include <optional>

#include "command.hpp"
#include "plan_args.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/scene_export.hpp"

namespace tipgrasp::apps::commands {
namespace {

// plan --grasps N: the distinct grasps as manyGraspsReport prints them; --record stores each, --scene shows
// the best. Exit 0 with at least one grasp, 1 with none.
int planMany(const PlanArgs& a, const learning::PlanningSession& session, const grasping::ObjectModel& obj) {
  const auto many = learning::planManyGrasps(session, obj, session.hfts(obj), a.planner, a.seed, a.many);
  auto report = manyGraspsReport(session, obj, many, a.many, a.planner, a.seed);
  if (a.record) report["recorded_experiences"] = recordGrasps(a.heuristic.memory, session.hand(), obj, many);
  printAndWrite(formatJson(report), a.json_file);
  if (!a.scene_file.empty() && !many.grasps.empty()) {
    const auto& best = many.grasps.front().plan.result;
    grasping::writeGraspScenePly(a.scene_file, obj, session.hand(), best.q, best.X_OH, best.contacts);
  }
  return many.grasps.empty() ? 1 : 0;
}

}  // namespace

Command addPlan(CLI::App& app, PlanExecution execute) {
  auto a = std::make_shared<PlanArgs>();
  auto* plan =
      app.add_subcommand("plan", "Plan one fingertip grasp on an object (JSON; object frame, metres)");
  plan->add_option("--hand", a->hand, "Bundled hand name or URDF path")->capture_default_str();
  plan->add_option("--object", a->object,
                   "Catalog name (datasets/objects/catalog.json) or a mesh file (PLY, STL, OBJ)")
      ->required();
  plan->add_option("--unit", a->unit,
                   "Unit of a mesh file: m, cm or mm (default m; catalog objects know theirs)");
  plan->add_option("--seed", a->seed, "Seed of the planner's random choices")->capture_default_str();
  plan->add_option("--time-limit", a->planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  plan->add_option_function<double>(
      "--alpha",
      [a](double alpha) {
        a->planner.search.alpha = alpha;
        a->alpha_given = true;
      },
      "Weight of reachability R in Q + alpha R (default 3 for kdtree, 0.5 for forest and rstar)");
  plan->add_option(
          "--heuristic", a->heuristic.kind,
          "kdtree (baseline), forest (learned R) or rstar (R*, falls back to R); the last two need --memory")
      ->check(CLI::IsMember({"kdtree", "forest", "rstar"}))
      ->capture_default_str();
  plan->add_option("--memory", a->heuristic.memory,
                   "Memory database (made by tipgrasp evolve; with --record, created if absent)");
  plan->add_flag("--record", a->record,
                 "Store a found grasp in --memory as an experience: the next 'tipgrasp evolve' generation "
                 "dreams on it and R* learns from it when next trained");
  plan->add_option(
          "--executor", a->executor,
          "Check the grasp by running it: sim (the object on the cell's table, planned with the arm, "
          "picked and placed in MuJoCo as execute does; --record then stores it only if it succeeded)")
      ->check(CLI::IsMember({"sim"}));
  plan->add_option("--cell", a->cell, "With --executor: cell file (default: the bundled KR5 cell)");
  plan->add_option("--pose", a->pose,
                   "With --executor: x,y,yaw of the object on the table in W (m, m, rad; default: drawn by "
                   "--seed)");
  plan->add_option_function<std::size_t>(
      "--grasps",
      [a](std::size_t n) {
        a->many.grasps = n;
        a->many_given = true;
      },
      "Plan N distinct grasps on all cores (seeds derived from --seed; the same grasps whatever the number "
      "of "
      "threads), best objective first: {\"grasps\": [...], ...} (docs/cli.md)");
  plan->add_option("--threads", a->many.threads, "With --grasps: threads (0: all cores)")
      ->capture_default_str();
  plan->add_option("--json", a->json_file, "Also write the result to this file");
  plan->add_option("--scene", a->scene_file, "Write a PLY scene (object, hand, contacts) of a found grasp");
  plan->add_option("--cache", a->cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  return {
      plan, [a, execute] {
        if (a->record && a->heuristic.memory.empty())
          throw InvalidArgument(describeMismatch("plan --record", "a memory database (--memory DB)", "none"));
        if (a->executor.empty() && (!a->cell.empty() || !a->pose.empty()))
          throw InvalidArgument(
              describeMismatch("plan --cell/--pose", "--executor sim with them", "no --executor"));
        if (!a->alpha_given) a->planner.search.alpha = learning::defaultAlpha(a->heuristic.kind);
        if (a->many_given && !a->executor.empty())
          throw InvalidArgument(describeMismatch("plan --grasps", "no --executor (one pick at a time)",
                                                 "--executor " + a->executor));
        if (!a->executor.empty()) {
          if (execute == nullptr) throw NeedsCellExecutable{};
          return execute(*a);
        }
        const auto obj = loadObjectArgument(
            a->object, a->unit.empty() ? std::nullopt : std::optional(a->unit), a->cache_dir);
        const learning::PlanningSession session(loadHand(a->hand), a->cache_dir, a->heuristic);
        if (a->many_given) return planMany(*a, session, obj);
        Rng rng(a->seed);
        const auto plan_result = session.plan(obj, session.hfts(obj), a->planner, rng);
        const auto& result = plan_result.result;
        auto report = planReport(session, obj, plan_result, a->planner, a->seed);
        if (a->record)
          report["recorded_experience"] =
              result.found() ? Json(recordExperience(a->heuristic.memory, session.hand(), obj, result))
                             : Json(nullptr);
        printAndWrite(formatJson(report), a->json_file);
        if (!a->scene_file.empty() && result.found())
          grasping::writeGraspScenePly(a->scene_file, obj, session.hand(), result.q, result.X_OH,
                                       result.contacts);
        return result.found() ? 0 : 1;
      }};
}

}  // namespace tipgrasp::apps::commands
