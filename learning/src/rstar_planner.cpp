#include "tipgrasp/learning/rstar_planner.hpp"

#include <algorithm>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::learning {

RStarPlanner::RStarPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
                           std::shared_ptr<const ForestHeuristic> rstar,
                           std::shared_ptr<const ForestHeuristic> r)
    : rstar_(std::move(rstar)),
      r_(std::move(r)),
      rstar_planner_(hand, checker, *rstar_),
      r_planner_(hand, checker, *r_) {
  if (rstar_->kind() != ForestHeuristic::Kind::RStar || r_->kind() != ForestHeuristic::Kind::R)
    throw InvalidArgument(
        describeMismatch("RStarPlanner", "an R* and an R heuristic", rstar_->name() + " and " + r_->name()));
}

bool RStarCoverage::skip(std::uint64_t object) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& e = entries_[object];
  if (e.consecutive_uncovered < window_) return false;
  return ++e.skipped % retry_every_ != 0;
}

void RStarCoverage::record(std::uint64_t object, bool uncovered) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& e = entries_[object];
  e.consecutive_uncovered = uncovered ? e.consecutive_uncovered + 1 : 0;
}

RStarPlanResult RStarPlanner::plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                   const RStarPlannerOptions& o, Rng& rng, RStarCoverage* coverage) const {
  RStarPlanResult out;
  // Γ = Q + αR with what is left of the budget.
  auto fallBack = [&](const char* reason, double spent_s) {
    out.fell_back = true;
    out.fallback_reason = reason;
    auto fo = o.fallback;
    fo.objective = grasping::PlannerObjective::QualityAndReachability;
    fo.time_limit = std::max(1e-3, o.fallback.time_limit - spent_s);
    out.result = r_planner_.plan(object, hfts, fo, rng);
    out.result.time_s += spent_s;
    return out;
  };
  if (coverage && coverage->skip(object.contentHash())) return fallBack("known_uncovered", 0.0);
  auto ro = o.rstar;
  ro.objective = grasping::PlannerObjective::ReachabilityOnly;
  ro.time_limit = o.rstar.time_limit * o.rstar_time_share;
  ro.max_restarts = o.rstar_max_restarts;
  ro.validation.min_q1 = std::max(ro.validation.min_q1, o.min_q1);  // too weak a grasp: search on
  auto first = rstar_planner_.plan(object, hfts, ro, rng);
  out.rstar_time_s = first.time_s;
  out.rstar_score = first.reachability;
  out.rstar_stats = first.stats;
  const bool covered = first.found() && first.reachability >= rstar_->coverageThreshold();
  if (coverage) coverage->record(object.contentHash(), !covered);
  if (covered) {
    out.result = std::move(first);
    return out;
  }
  return fallBack(first.found() ? "below_coverage" : "not_found", first.time_s);
}

}  // namespace tipgrasp::learning
