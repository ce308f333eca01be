#include "tipgrasp/grasping/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "detail/hfts_search.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {

const char* toString(PlannerObjective o) {
  return o == PlannerObjective::ReachabilityOnly ? "reachability_only" : "quality_and_reachability";
}

Json toJson(const PlannerOptions& o) {
  const Json min_gamma = std::isfinite(o.min_candidate_gamma) ? Json(o.min_candidate_gamma) : Json();
  const Json abandon =
      std::isfinite(o.abandon_below_min_gamma_margin) ? Json(o.abandon_below_min_gamma_margin) : Json();
  return Json{{"objective", toString(o.objective)},
              {"table_contact_clearance_m", o.table_contact_clearance},
              {"alpha", o.alpha},
              {"iterations_per_level", o.iterations_per_level},
              {"move_probability", o.move_probability},
              {"time_limit_s", o.time_limit},
              {"max_restarts", o.max_restarts},
              {"leaf_candidates", o.leaf_candidates},
              {"candidate_assignments", o.candidate_assignments},
              {"screen_pad_normals", o.screen_pad_normals},
              {"min_candidate_gamma", min_gamma},
              {"max_restarts_below_min_gamma", o.max_restarts_below_min_gamma},
              {"abandon_below_min_gamma_margin", abandon},
              {"restart_memory_probability", o.restart_memory_probability},
              {"q1_bound_pool", o.q1_bound_pool},
              {"q1_bound_ray", o.q1_bound_ray},
              {"search_quality", toJson(o.search_quality)},
              {"torque_scale_from_object", o.torque_scale_from_object},
              {"skip_code_match_below_m", o.skip_code_match_below},
              {"least_squares",
               {{"max_iterations", o.least_squares.max_iterations},
                {"normal_weight_m", o.least_squares.normal_weight}}},
              {"validation", toJson(o.validation)}};
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Found:
      return "found";
    case PlanStatus::TimeLimitReached:
      return "time_limit_reached";
    case PlanStatus::RestartLimitReached:
      return "no_valid_grasp";
  }
  return "unknown";
}

void checkPlannerOptions(const PlannerOptions& o) {
  if (o.iterations_per_level < 1 || !(o.time_limit > 0) || o.max_restarts < 0 || o.q1_bound_pool < 0 ||
      std::isnan(o.min_candidate_gamma) || o.max_restarts_below_min_gamma < 0 ||
      !(o.abandon_below_min_gamma_margin >= 0.0) ||
      !(o.restart_memory_probability >= 0.0 && o.restart_memory_probability <= 1.0) ||
      !(o.skip_code_match_below >= 0.0))
    throw InvalidArgument(describeMismatch("PlannerOptions", "valid options", toJson(o).dump()));
}

GraspPlanner::GraspPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                           const ReachabilityHeuristic& heuristic)
    : hand_(&hand), heuristic_(&heuristic), validator_(hand, checker) {}

PlanResult GraspPlanner::plan(const ObjectModel& object, const Hfts& hfts, const PlannerOptions& options_in,
                              Rng& rng, RestartMemory* memory) const {
  const auto t0 = std::chrono::steady_clock::now();
  checkPlannerOptions(options_in);
  PlannerOptions o = options_in;
  if (o.torque_scale_from_object) {
    o.search_quality.torque_scale = 1.0 / object.maxRadius();
    o.validation.quality.torque_scale = 1.0 / object.maxRadius();
  }
  const int f = hand_->numFingertips();
  if (static_cast<int>(hfts.level(0).size()) < f)
    throw InvalidArgument(describeMismatch("HFTS of '" + object.name() + "'",
                                           "at least " + std::to_string(f) + " top-level nodes",
                                           std::to_string(hfts.level(0).size())));
  PlanResult result;
  detail::HftsSearch(*hand_, *heuristic_, validator_, object, hfts, o, rng, memory).run(result);
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace tipgrasp::grasping
