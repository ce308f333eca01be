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

const char* toString(FallbackReason reason) {
  switch (reason) {
    case FallbackReason::None:
      return "none";
    case FallbackReason::NotFound:
      return "not_found";
    case FallbackReason::BelowCoverage:
      return "below_coverage";
    case FallbackReason::KnownUncovered:
      return "known_uncovered";
  }
  return "unknown";
}

RStarPlannerOptions rstarPlannerOptions(const grasping::PlannerOptions& base, double coverage_threshold,
                                        double min_q1) {
  RStarPlannerOptions o{base, base};
  o.fallback.search.objective = grasping::PlannerObjective::QualityAndReachability;
  auto& r = o.rstar;
  r.search.objective = grasping::PlannerObjective::ReachabilityOnly;
  r.termination.time_limit = 0.5 * base.termination.time_limit;
  r.termination.max_restarts = 32;
  r.search.leaf_candidates = 2;
  r.search.screen_pad_normals = true;
  r.search.min_candidate_gamma = coverage_threshold;
  r.termination.max_restarts_below_min_gamma = 20;
  r.search.abandon_below_min_gamma_margin = 0.0;
  r.validation.min_q1 = std::max(base.validation.min_q1, min_q1);
  return o;
}

SessionPlan RStarPlanner::plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                               const RStarPlannerOptions& o, Rng& rng, RStarCoverage* coverage,
                               grasping::RestartMemory* memory) const {
  using grasping::PlannerObjective;
  if (o.rstar.search.objective != PlannerObjective::ReachabilityOnly)
    throw InvalidArgument(describeMismatch("RStarPlannerOptions.rstar.search.objective", "reachability_only",
                                           grasping::toString(o.rstar.search.objective)));
  if (o.fallback.search.objective != PlannerObjective::QualityAndReachability)
    throw InvalidArgument(describeMismatch("RStarPlannerOptions.fallback.search.objective",
                                           "quality_and_reachability",
                                           grasping::toString(o.fallback.search.objective)));
  grasping::checkPlannerOptions(o.rstar);
  grasping::checkPlannerOptions(o.fallback);
  SessionPlan out;
  // Γ = Q + αR with what is left of the budget.
  auto fallBack = [&](FallbackReason reason, double spent_s) {
    out.fallback = reason;
    auto fo = o.fallback;
    fo.termination.time_limit = std::max(1e-3, o.fallback.termination.time_limit - spent_s);
    out.result = r_planner_.plan(object, hfts, fo, rng, memory);
    if (coverage) coverage->recordR(object.contentHash(), grasping::modeledCost(out.result.stats));
    out.result.time_s += spent_s;
    return out;
  };
  if (coverage && coverage->skip(object.contentHash(), rng))
    return fallBack(FallbackReason::KnownUncovered, 0.0);
  auto first = rstar_planner_.plan(object, hfts, o.rstar, rng, memory);
  out.rstar_attempt = RStarAttempt{first.time_s, first.reachability, first.stats};
  const bool covered = first.found() && first.reachability >= rstar_->coverageThreshold();
  if (coverage) coverage->recordAttempt(object.contentHash(), covered, grasping::modeledCost(first.stats));
  if (covered) {
    out.result = std::move(first);
    return out;
  }
  const int uncovered_limit = o.rstar.termination.max_restarts_below_min_gamma;
  const bool below =
      first.found() || (uncovered_limit > 0 && first.stats.restarts_below_min_gamma >= uncovered_limit);
  return fallBack(below ? FallbackReason::BelowCoverage : FallbackReason::NotFound, first.time_s);
}

}  // namespace tipgrasp::learning
