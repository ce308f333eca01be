// `tipgrasp demo`: the main job's first part, the Fig. 9 table of the kd-tree planner on the paper's objects.
#include <iostream>
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"

namespace tipgrasp::apps::commands {

Command addDemo(CLI::App& app) {
  struct Args {
    std::string hand = "sdh", cache_dir = grasping::defaultCacheDirectory().string();
    DemoOptions demo;
  };
  auto a = std::make_shared<Args>();
  auto* demo = app.add_subcommand("demo",
                                  "The main job on the bundled data: plan grasps on the paper's six objects "
                                  "with the SDH and print the Fig. 9 table (Err cm, Q, Time s, success)");
  demo->add_option("--hand", a->hand, "Bundled hand name or URDF path")->capture_default_str();
  demo->add_option("--grasps", a->demo.grasps_per_object, "Grasps per object")->capture_default_str();
  demo->add_option("--objects", a->demo.objects, "Objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  demo->add_option("--seed", a->demo.seed, "Seed")->capture_default_str();
  demo->add_option("--time-limit", a->demo.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  demo->add_option("--alpha", a->demo.planner.search.alpha, "Weight of reachability R")
      ->capture_default_str();
  demo->add_option("--out", a->demo.out_dir, "Folder for scene PLYs and demo.json")->capture_default_str();
  demo->add_option("--cache", a->cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  return {demo, [a] {
            const learning::PlanningSession session(loadHand(a->hand), a->cache_dir);
            runDemo(session, a->demo, std::cout);
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
