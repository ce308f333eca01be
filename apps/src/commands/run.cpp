// `tipgrasp run`: perceive a frame and plan a grasp on every object, the scene map in the collision check.
#include <memory>

#include "command.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"

namespace tipgrasp::apps::commands {

Command addRun(CLI::App& app) {
  struct Args {
    std::string source, hand = "sdh", json_file, cloud_unit,
                        cache_dir = grasping::defaultCacheDirectory().string();
    std::vector<std::string> library;
    std::size_t frame = 0;
    RunOptions run;
  };
  auto a = std::make_shared<Args>();
  auto* run = app.add_subcommand(
      "run",
      "Perceive a frame and plan a grasp on every object with the scene map in the collision check (JSON)");
  run->add_option("source", a->source, "A .pcd/.ply cloud, a recording folder, or a .bag file")->required();
  run->add_option("--hand", a->hand, "Bundled hand name or URDF path")->capture_default_str();
  run->add_option("--json", a->json_file, "Also write the result to this file");
  run->add_option("--objects", a->library, "Library objects to recognize (catalog names)")->delimiter(',');
  auto* frame = run->add_option("--frame", a->frame, "Frame of a multi-frame source (default 0)");
  run->add_option("--topic", a->run.perceive.topic, "ROS bag topic");
  run->add_option("--unit", a->cloud_unit, "Unit of a .pcd/.ply cloud: m, cm or mm (default m)");
  run->add_option("--seed", a->run.seed, "Seed of the planner")->capture_default_str();
  run->add_option("--time-limit", a->run.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  run->add_flag("!--no-scene-collisions", a->run.scene_collisions,
                "Ignore the table and the other objects when validating grasps");
  run->add_option("--cache", a->cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  return {run, [a, frame] {
            if (*frame) a->run.perceive.frame = a->frame;
            if (!a->cloud_unit.empty()) a->run.perceive.cloud_unit_scale = grasping::unitScale(a->cloud_unit);
            const auto library = loadObjectLibrary(a->library);
            const learning::PlanningSession session(loadHand(a->hand), a->cache_dir);
            printAndWrite(formatJson(runSource(a->source, session, library, a->run)), a->json_file);
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
