#pragma once
// The arguments of `tipgrasp plan` (plan.cpp registers them; plan_execute.cpp runs --executor).
#include <cstdint>
#include <string>

#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/many_grasps.hpp"
#include "tipgrasp/learning/planning_session.hpp"

namespace tipgrasp::apps::commands {

struct PlanArgs {
  std::string hand = "sdh", object, unit, json_file, scene_file, executor, cell, pose;
  std::string cache_dir = grasping::defaultCacheDirectory().string();
  std::uint64_t seed = 1;
  grasping::PlannerOptions planner;
  bool alpha_given = false, record = false;
  learning::HeuristicChoice heuristic;
  /// --grasps N: many distinct grasps (0: one, printed as a single plan).
  learning::ManyGraspsOptions many;
  bool many_given = false;
};

}  // namespace tipgrasp::apps::commands
