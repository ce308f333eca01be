// `tipgrasp run`: perceive a frame and plan a grasp on every object, the scene map in the collision check.
#include <iostream>
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/hardware_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/apps/run_in_cell.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::apps::commands {

Command addRun(CLI::App& app) {
  struct Args {
    std::string source, hand = "sdh", json_file, cloud_unit,
                        cache_dir = grasping::defaultCacheDirectory().string();
    std::vector<std::string> library, models;
    std::size_t frame = 0;
    RunOptions run;
    std::string executor, cell;
    int max_trials = 3;
    HardwarePorts ports;
  };
  auto a = std::make_shared<Args>();
  auto* run = app.add_subcommand(
      "run",
      "Perceive a frame and plan a grasp on every object with the scene map in the collision check (JSON)");
  run->add_option("source", a->source, "A .pcd/.ply cloud, a recording folder, or a .bag file")->required();
  run->add_option("--hand", a->hand, "Bundled hand name or URDF path")->capture_default_str();
  run->add_option("--json", a->json_file, "Also write the result to this file");
  run->add_option("--objects", a->library, "Library objects to recognize (catalog names)")->delimiter(',');
  run->add_option(
      "--model", a->models,
      "NAME=PATH[:UNIT]: also recognize this mesh (PLY, STL, OBJ) or point-cloud model (PCD) as NAME; "
      "UNIT m (default), cm or mm (repeatable)");
  auto* frame = run->add_option("--frame", a->frame, "Frame of a multi-frame source (default 0)");
  run->add_option("--topic", a->run.perceive.topic, "ROS bag topic");
  run->add_option("--unit", a->cloud_unit, "Unit of a .pcd/.ply cloud: m, cm or mm (default m)");
  run->add_option("--seed", a->run.seed, "Seed of the planner")->capture_default_str();
  run->add_option("--time-limit", a->run.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  run->add_flag("--track", a->run.perceive.track,
                "Every frame of the source: track the recognized objects (ICP from the last pose), plan "
                "grasps when objects are detected, move each grasp with its object on tracked frames");
  run->add_option("--inferred-penalty", a->run.planner.search.inferred_contact_penalty,
                  "Unknown objects: the planner's penalty per contact on surface the completion inferred, "
                  "in units of grasp quality (0: none)")
      ->capture_default_str();
  run->add_flag("!--no-scene-collisions", a->run.scene_collisions,
                "Ignore the table and the other objects when validating grasps");
  run->add_flag("!--no-completion", a->run.complete_shapes,
                "Plan on an unknown object's cloud as seen, not completed by mirroring");
  run->add_option("--cache", a->cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  run->add_option(
         "--executor", a->executor,
         "Pick every recognized object with the cell's arm: sim (planned on the perceived pose, run in "
         "MuJoCo on the recording's ground truth, else on the perceived world) or hardware (the real cell: "
         "--hand-port, --arm-port; docs/hardware.md)")
      ->check(CLI::IsMember({"sim", "hardware"}));
  addHardwareOptions(*run, a->ports);
  run->add_option("--cell", a->cell,
                  "Cell file: keep only what stands over its table; with --executor, the cell picked in "
                  "(default: the bundled KR5 cell with --executor, else no cell)");
  run->add_option("--max-trials", a->max_trials, "With --executor: plans tried per object (>= 1)")
      ->capture_default_str();
  return {run, [a, frame] {
            if (a->executor == "hardware") installEmergencyStopSignals();
            if (*frame) a->run.perceive.frame = a->frame;
            if (!a->cloud_unit.empty()) a->run.perceive.cloud_unit_scale = grasping::unitScale(a->cloud_unit);
            const auto library = loadObjectLibrary(a->library, {}, a->models);
            const learning::PlanningSession session(loadHand(a->hand), a->cache_dir);
            if (a->executor.empty()) {
              if (!a->cell.empty())
                a->run.perceive.pipeline.segmentation.workspace =
                    cellWorkspace(kinematics::loadCell(a->cell));
              printAndWrite(formatJson(runSource(a->source, session, library, a->run)), a->json_file);
              return 0;
            }
            if (a->run.perceive.track)
              throw InvalidArgument(describeMismatch(
                  "run --track", "no --executor (a pick runs on one frame)", "--executor " + a->executor));
            if (a->max_trials < 1)
              throw InvalidArgument(describeMismatch("--max-trials", ">= 1", std::to_string(a->max_trials)));
            RunInCellOptions o;
            o.run = a->run;
            o.pick.max_trials = a->max_trials;
            const auto cell = std::make_shared<const kinematics::Cell>(
                kinematics::loadCell(a->cell.empty() ? defaultCellFile() : std::filesystem::path(a->cell)));
            o.run.perceive.pipeline.segmentation.workspace = cellWorkspace(*cell);
            const auto rig = a->executor == "hardware"
                                 ? connectHardware(a->ports, "run --executor hardware", session.hand(), cell)
                                 : HardwareRig{};
            o.executor = rig.executor.get();
            const auto report = runInCell(a->source, session, library, cell, o);
            printAndWrite(formatJson(report), a->json_file);
            if (report.contains("stopped")) {
              std::cerr << "tipgrasp run: stopped: " << report["stopped"].get<std::string>() << "\n";
              return 4;
            }
            return report["picked"].get<std::size_t>() == report["picks"].size() ? 0 : 1;
          }};
}

}  // namespace tipgrasp::apps::commands
