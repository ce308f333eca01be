#include "tipgrasp/learning/rstar_planner.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"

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

RStarCoverage::RStarCoverage(double prior_covered, double prior_uncovered)
    : prior_covered_(prior_covered), prior_uncovered_(prior_uncovered) {
  if (!(prior_covered > 0) || !(prior_uncovered > 0) || !std::isfinite(prior_covered) ||
      !std::isfinite(prior_uncovered))
    throw InvalidArgument(
        describeMismatch("RStarCoverage prior", "two finite pseudo-counts > 0",
                         std::to_string(prior_covered) + ", " + std::to_string(prior_uncovered)));
}

bool RStarCoverage::skip(std::uint64_t object, Rng& rng) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = entries_.find(object);
  if (it == entries_.end()) return false;
  const auto& e = it->second;
  const int uncovered = e.attempts - e.covered;
  if (uncovered == 0 || e.r_plans == 0) return false;
  const double t_f = e.uncovered_time_s / uncovered, t_r = e.r_time_s / e.r_plans;
  const double t_s = e.covered > 0 ? e.covered_time_s / e.covered : 0.0;
  const double p = rng.beta(e.covered + prior_covered_, uncovered + prior_uncovered_);
  return p * (t_r - t_s) <= (1.0 - p) * t_f;
}

void RStarCoverage::recordAttempt(std::uint64_t object, bool covered, double rstar_time_s) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& e = entries_[object];
  ++e.attempts;
  if (covered) {
    ++e.covered;
    e.covered_time_s += rstar_time_s;
  } else {
    e.uncovered_time_s += rstar_time_s;
  }
}

void RStarCoverage::recordR(std::uint64_t object, double r_time_s) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& e = entries_[object];
  ++e.r_plans;
  e.r_time_s += r_time_s;
}

double RStarCoverage::coverageProbability(std::uint64_t object) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = entries_.find(object);
  const Entry e = it == entries_.end() ? Entry{} : it->second;
  return (e.covered + prior_covered_) / (e.attempts + prior_covered_ + prior_uncovered_);
}

RStarPlanResult RStarPlanner::plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                   const RStarPlannerOptions& o, Rng& rng, RStarCoverage* coverage,
                                   grasping::RestartMemory* memory) const {
  RStarPlanResult out;
  // Γ = Q + αR with what is left of the budget.
  auto fallBack = [&](const char* reason, double spent_s) {
    out.fell_back = true;
    out.fallback_reason = reason;
    auto fo = o.fallback;
    fo.objective = grasping::PlannerObjective::QualityAndReachability;
    fo.time_limit = std::max(1e-3, o.fallback.time_limit - spent_s);
    out.result = r_planner_.plan(object, hfts, fo, rng, memory);
    if (coverage) coverage->recordR(object.contentHash(), grasping::modeledCost(out.result.stats));
    out.result.time_s += spent_s;
    return out;
  };
  if (o.rstar_leaf_candidates < 1 || o.rstar_max_restarts < 1 ||
      !(o.rstar_time_share > 0.0 && o.rstar_time_share <= 1.0) || o.rstar_max_uncovered_restarts < 0 ||
      !(o.rstar_abandon_margin >= 0.0))
    throw InvalidArgument(describeMismatch(
        "RStarPlannerOptions",
        "rstar_leaf_candidates >= 1, rstar_max_restarts >= 1, rstar_time_share in (0, 1], "
        "rstar_max_uncovered_restarts >= 0, rstar_abandon_margin >= 0",
        std::to_string(o.rstar_leaf_candidates) + ", " + std::to_string(o.rstar_max_restarts) + ", " +
            std::to_string(o.rstar_time_share) + ", " + std::to_string(o.rstar_max_uncovered_restarts) +
            ", " + std::to_string(o.rstar_abandon_margin)));
  if (coverage && coverage->skip(object.contentHash(), rng)) return fallBack("known_uncovered", 0.0);
  auto ro = o.rstar;
  ro.objective = grasping::PlannerObjective::ReachabilityOnly;
  ro.time_limit = o.rstar.time_limit * o.rstar_time_share;
  ro.max_restarts = o.rstar_max_restarts;
  ro.leaf_candidates = o.rstar_leaf_candidates;
  ro.screen_pad_normals = o.rstar_screen_pad_normals;
  ro.validation.min_q1 = std::max(ro.validation.min_q1, o.min_q1);  // too weak a grasp: search on
  if (o.rstar_max_uncovered_restarts > 0) {  // a grasp below coverage would be refused: search on
    ro.min_candidate_gamma = rstar_->coverageThreshold();
    ro.max_restarts_below_min_gamma = o.rstar_max_uncovered_restarts;
    ro.abandon_below_min_gamma_margin = o.rstar_abandon_margin;
  }
  auto first = rstar_planner_.plan(object, hfts, ro, rng, memory);
  out.rstar_time_s = first.time_s;
  out.rstar_score = first.reachability;
  out.rstar_stats = first.stats;
  const bool covered = first.found() && first.reachability >= rstar_->coverageThreshold();
  if (coverage) coverage->recordAttempt(object.contentHash(), covered, grasping::modeledCost(first.stats));
  if (covered) {
    out.result = std::move(first);
    return out;
  }
  const bool below =
      first.found() || (ro.max_restarts_below_min_gamma > 0 &&
                        first.stats.restarts_below_min_gamma >= ro.max_restarts_below_min_gamma);
  return fallBack(below ? "below_coverage" : "not_found", first.time_s);
}

}  // namespace tipgrasp::learning
