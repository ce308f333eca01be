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

namespace {

Json finiteOrNull(double x) {
  return std::isfinite(x) ? Json(x) : Json();
}

}  // namespace

Json toJson(const PlannerOptions& o) {
  const auto& s = o.search;
  return Json{{"search",
               {{"objective", toString(s.objective)},
                {"alpha", s.alpha},
                {"iterations_per_level", s.iterations_per_level},
                {"move_probability", s.move_probability},
                {"leaf_candidates", s.leaf_candidates},
                {"candidate_assignments", s.candidate_assignments},
                {"screen_pad_normals", s.screen_pad_normals},
                {"min_candidate_gamma", finiteOrNull(s.min_candidate_gamma)},
                {"abandon_below_min_gamma_margin", finiteOrNull(s.abandon_below_min_gamma_margin)},
                {"restart_memory_probability", s.restart_memory_probability},
                {"inferred_contact_penalty", s.inferred_contact_penalty},
                {"quality", toJson(s.quality)}}},
              {"termination",
               {{"time_limit_s", o.termination.time_limit},
                {"max_restarts", o.termination.max_restarts},
                {"max_restarts_below_min_gamma", o.termination.max_restarts_below_min_gamma}}},
              {"q1_bounds", {{"pool", o.q1_bounds.pool}, {"ray", o.q1_bounds.ray}}},
              {"post_optimization",
               {{"max_iterations", o.post_optimization.least_squares.max_iterations},
                {"normal_weight_m", o.post_optimization.least_squares.normal_weight},
                {"skip_code_match_below_m", o.post_optimization.skip_code_match_below}}},
              {"validation", toJson(o.validation)},
              {"scene",
               {{"obstacles", o.scene.obstacles ? o.scene.obstacles->describe() : Json(nullptr)},
                {"table_contact_clearance_m", o.scene.table_contact_clearance},
                {"arm", o.scene.arm ? Json{{"arm", o.scene.arm->cell().arm->name()},
                                           {"cell", o.scene.arm->cell().source},
                                           {"check", toJson(o.scene.arm->options())},
                                           {"X_WO", tipgrasp::toJson(o.scene.X_WO)}}
                                    : Json(nullptr)},
                {"motion", o.scene.motion ? toJson(*o.scene.motion) : Json(nullptr)}}},
              {"torque_scale_from_object", o.torque_scale_from_object}};
}

void checkPlannerOptions(const PlannerOptions& o) {
  const auto& s = o.search;
  const auto& t = o.termination;
  requireOption(s.alpha >= 0.0 && std::isfinite(s.alpha), "PlannerOptions.search.alpha",
                "a finite value >= 0", s.alpha);
  requireOption(s.iterations_per_level >= 1, "PlannerOptions.search.iterations_per_level", ">= 1",
                s.iterations_per_level);
  requireOption(s.move_probability >= 0.0 && s.move_probability <= 1.0,
                "PlannerOptions.search.move_probability", "a probability in [0, 1]", s.move_probability);
  requireOption(s.leaf_candidates >= 1, "PlannerOptions.search.leaf_candidates", ">= 1", s.leaf_candidates);
  requireOption(!std::isnan(s.min_candidate_gamma), "PlannerOptions.search.min_candidate_gamma",
                "a number or -infinity", s.min_candidate_gamma);
  requireOption(s.abandon_below_min_gamma_margin >= 0.0,
                "PlannerOptions.search.abandon_below_min_gamma_margin", ">= 0 (infinity: never)",
                s.abandon_below_min_gamma_margin);
  requireOption(s.restart_memory_probability >= 0.0 && s.restart_memory_probability <= 1.0,
                "PlannerOptions.search.restart_memory_probability", "a probability in [0, 1]",
                s.restart_memory_probability);
  requireOption(s.inferred_contact_penalty >= 0.0 && std::isfinite(s.inferred_contact_penalty),
                "PlannerOptions.search.inferred_contact_penalty", "a finite value >= 0",
                s.inferred_contact_penalty);
  requireOption(t.time_limit > 0.0, "PlannerOptions.termination.time_limit", "seconds > 0", t.time_limit);
  requireOption(t.max_restarts >= 0, "PlannerOptions.termination.max_restarts", ">= 0 (0: time only)",
                t.max_restarts);
  requireOption(t.max_restarts_below_min_gamma >= 0,
                "PlannerOptions.termination.max_restarts_below_min_gamma", ">= 0 (0: no limit)",
                t.max_restarts_below_min_gamma);
  requireOption(o.q1_bounds.pool >= 0, "PlannerOptions.q1_bounds.pool", ">= 0", o.q1_bounds.pool);
  requireOption(o.post_optimization.skip_code_match_below >= 0.0,
                "PlannerOptions.post_optimization.skip_code_match_below", "metres >= 0",
                o.post_optimization.skip_code_match_below);
  requireOption(o.post_optimization.least_squares.max_iterations >= 0,
                "PlannerOptions.post_optimization.least_squares.max_iterations", ">= 0",
                o.post_optimization.least_squares.max_iterations);
  requireOption(o.scene.table_contact_clearance >= 0.0, "PlannerOptions.scene.table_contact_clearance",
                "metres >= 0", o.scene.table_contact_clearance);
  if (o.scene.motion) {
    if (!o.scene.arm)
      throw InvalidArgument(
          describeMismatch("PlannerOptions.scene.motion", "an arm (PlannerOptions.scene.arm)", "no arm"));
    checkMotionOptions(*o.scene.motion);
  }
  if (o.scene.arm && !o.scene.X_WO.matrix().allFinite())
    throw InvalidArgument(
        describeMismatch("PlannerOptions.scene.X_WO", "a finite pose", "NaN or infinite entries"));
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

GraspPlanner::GraspPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                           const ReachabilityHeuristic& heuristic)
    : hand_(&hand), heuristic_(&heuristic), validator_(hand, checker) {}

PlanResult GraspPlanner::plan(const ObjectModel& object, const Hfts& hfts, const PlannerOptions& options_in,
                              Rng& rng, RestartMemory* memory) const {
  const auto t0 = std::chrono::steady_clock::now();
  checkPlannerOptions(options_in);
  PlannerOptions o = options_in;
  if (o.torque_scale_from_object) {
    o.search.quality.torque_scale = 1.0 / object.maxRadius();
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

std::string refusalCounts(const PlanStatistics& st) {
  std::string out = "restarts " + std::to_string(st.restarts);
  for (std::size_t k = 1; k < st.validation_failures.size(); ++k)
    if (st.validation_failures[k])
      out += std::string("; ") + toString(static_cast<ValidationFailure>(k)) + " " +
             std::to_string(st.validation_failures[k]);
  for (std::size_t k = 1; k < st.arm_failures.size(); ++k)
    if (st.arm_failures[k])
      out += std::string("; ") + toString(static_cast<ArmCheckFailure>(k)) + " " +
             std::to_string(st.arm_failures[k]);
  for (std::size_t k = 1; k < st.motion_failures.size(); ++k)
    if (st.motion_failures[k])
      out += std::string("; ") + toString(static_cast<MotionStatus>(k)) + " " +
             std::to_string(st.motion_failures[k]);
  return out;
}

}  // namespace tipgrasp::grasping
