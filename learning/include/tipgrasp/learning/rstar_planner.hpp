#pragma once
/// Pure manifold-based planning (paper Sec. III-D): search with Γ = R* alone (no Q1 while searching), and
/// fall back to Γ = Q + α R for an object R* does not cover.
///
/// "Does not cover": R* found no valid grasp (Q1 at least rstar.validation.min_q1) within its restarts and
/// share of the time budget, or its searches end below R*'s coverage threshold (the 5% quantile of the scores
/// of held-out experiences, ForestHeuristicOptions::coverage_holdout): the object asks for grasps unlike any
/// experienced one. The fallback then plans with R in the remaining time.

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace tipgrasp::learning {

/// Why a plan with R* ended with R's grasp (or R's failure). JSON names (toString) are stable.
enum class FallbackReason {
  /// R* planned the grasp, or the session has no R* ("none").
  None,
  /// No valid grasp of Q1 ≥ R*'s validation.min_q1 within R*'s restarts or time ("not_found").
  NotFound,
  /// R*'s grasp, or the best leaves of termination.max_restarts_below_min_gamma of its searches, scored
  /// below its coverage threshold ("below_coverage").
  BelowCoverage,
  /// The session's RStarCoverage expected R* not to save time on this object, so R planned alone
  /// ("known_uncovered").
  KnownUncovered,
};
const char* toString(FallbackReason reason);
/// Every reason but None, in declaration order (for tables that count them).
inline constexpr std::array<FallbackReason, 3> kFallbackReasons{
    FallbackReason::NotFound, FallbackReason::BelowCoverage, FallbackReason::KnownUncovered};

/// R*'s own attempt within a plan.
struct RStarAttempt {
  /// Wall-clock time, s (it counts in the plan's result.time_s).
  double time_s = 0.0;
  /// R*'s score of its grasp (0 if none).
  double score = 0.0;
  grasping::PlanStatistics stats;
};

/// One plan with R* and its fallback to R, or with a single heuristic (PlanningSession::plan).
struct SessionPlan {
  /// The grasp (R*'s, or the fallback's) and the statistics of the planner that produced it.
  grasping::PlanResult result;
  FallbackReason fallback = FallbackReason::None;
  bool fellBack() const { return fallback != FallbackReason::None; }
  /// R*'s attempt, whenever R* searched (none without R*, or for KnownUncovered).
  std::optional<RStarAttempt> rstar_attempt;
};

/// Options of one plan with R* and its fallback. plan() uses them as they are: start from
/// rstarPlannerOptions().
struct RStarPlannerOptions {
  /// R*'s search; search.objective must be ReachabilityOnly.
  grasping::PlannerOptions rstar;
  /// The fallback with R; search.objective must be QualityAndReachability. Its termination.time_limit is the
  /// whole plan's budget: the fallback gets what R* left of it (at least 1 ms).
  grasping::PlannerOptions fallback;
};

/// R*'s defaults, derived from the caller's options `base` (base.termination.time_limit is the whole plan's
/// budget). The fallback is `base` with objective QualityAndReachability. R*'s search is `base` with:
/// - search.objective ReachabilityOnly; termination.time_limit half of base's;
/// - termination.max_restarts 32 and search.leaf_candidates 2 (R*'s best leaves are near-duplicates of one
///   grasp kind: a new search is the better use of time than a third candidate);
/// - search.screen_pad_normals on;
/// - search.min_candidate_gamma = `coverage_threshold` (a grasp below it would be refused), with
///   termination.max_restarts_below_min_gamma 20 and search.abandon_below_min_gamma_margin 0;
/// - validation.min_q1 = max(base's, `min_q1`): R*'s grasps must be as stable as its experiences.
/// Evidence for each value: bench/results/INDEX.md.
RStarPlannerOptions rstarPlannerOptions(const grasping::PlannerOptions& base, double coverage_threshold,
                                        double min_q1 = 0.0);

/// What R* has shown about objects across plans (a mutable workspace, thread-safe), to decide per plan
/// whether trying R* first is expected to save time. Objects are told apart by content hash. Per object it
/// keeps the R* attempts n, those that covered it k, and the mean times of a covering attempt t_s, of an
/// uncovering one t_f (s; its fallback then costs t_R on top) and of a plan with R t_R (fallbacks' and
/// skipped plans'). RStarPlanner records modeled times (grasping::modeledCost), not measured ones, so that
/// its plans do not depend on the machine's load.
///
/// R* first costs p t_s + (1 − p)(t_f + t_R) in expectation and R alone t_R, so R* is worth trying while
/// p (t_R − t_s) > (1 − p) t_f, with p the probability that R* covers the object. Each plan draws p from its
/// posterior Beta(k + a, n − k + b) (Thompson sampling; a, b the prior below): an object R* covers is still
/// tried after a few unlucky plans, one R* never covers is tried ever more rarely. Until R* has failed on the
/// object once (t_f and t_R known) it is always tried; before its first covering attempt t_s counts as 0.
///
/// A fixed rule (skip after 3 uncovered plans in a row) turned a few unlucky plans at the start into falling
/// back on the whole object (bench/results/INDEX.md, "RStarCoverage").
class RStarCoverage {
 public:
  /// The prior: R* is taken to have covered a new object in `prior_covered` and not in `prior_uncovered`
  /// pseudo-plans (both > 0).
  explicit RStarCoverage(double prior_covered = 3.0, double prior_uncovered = 1.0);
  /// true: skip R* for this plan of the object (plan with R alone). Draws p from `rng`.
  bool skip(std::uint64_t object, Rng& rng);
  /// An R* attempt on the object: whether it covered it, and its time (s).
  void recordAttempt(std::uint64_t object, bool covered, double rstar_time_s);
  /// A plan with R on the object (a fallback's or a skipped plan's own time, s).
  void recordR(std::uint64_t object, double r_time_s);
  /// The posterior mean of p for the object (the prior's for an unseen one).
  double coverageProbability(std::uint64_t object) const;

 private:
  struct Entry {
    int attempts = 0, covered = 0, r_plans = 0;
    double covered_time_s = 0.0, uncovered_time_s = 0.0, r_time_s = 0.0;  // sums
  };
  mutable std::mutex mutex_;
  std::unordered_map<std::uint64_t, Entry> entries_;
  double prior_covered_, prior_uncovered_;
};

class RStarPlanner {
 public:
  /// `rstar` must be an R* heuristic and `r` an R heuristic, both for `hand`; they are kept alive.
  RStarPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
               std::shared_ptr<const ForestHeuristic> rstar, std::shared_ptr<const ForestHeuristic> r);
  /// With `coverage`, a plan of an object R* is not expected to save time on goes straight to R
  /// (FallbackReason::KnownUncovered); see RStarCoverage. Throws InvalidArgument for an objective other
  /// than the one each part requires, or options the planner refuses.
  /// With `memory`, both R*'s search and the fallback start restarts where earlier successful ones did
  /// (grasping::RestartMemory; they keep separate records by objective).
  SessionPlan plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                   const RStarPlannerOptions& options, Rng& rng, RStarCoverage* coverage = nullptr,
                   grasping::RestartMemory* memory = nullptr) const;

 private:
  std::shared_ptr<const ForestHeuristic> rstar_, r_;
  grasping::GraspPlanner rstar_planner_, r_planner_;
};

}  // namespace tipgrasp::learning
