#pragma once
/// Pure manifold-based planning (paper Sec. III-D): search with Γ = R* alone (no Q1 while searching), and
/// fall back to Γ = Q + α R for an object R* does not cover.
///
/// "Does not cover": R* found no valid grasp (Q1 at least RStarPlannerOptions::min_q1) within its restarts
/// and share of the time budget, or the grasp it found scores below R*'s coverage threshold (the score of its
/// training experiences' 5% quantile): the object asks for grasps unlike any experienced one. The fallback
/// then plans with R in the remaining time.

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace tipgrasp::learning {

struct RStarPlanResult {
  grasping::PlanResult result;
  /// true if the grasp (or the failure) came from the fallback with R.
  bool fell_back = false;
  /// Why: "" (no fallback), "not_found" (no valid grasp of Q1 >= min_q1 within R*'s restarts or time),
  /// "below_coverage", "known_uncovered".
  std::string fallback_reason;
  /// R*'s own attempt (its time counts in result.time_s).
  double rstar_time_s = 0.0;
  double rstar_score = 0.0;
  /// The R* attempt's statistics (result.stats are the fallback's when it fell back).
  grasping::PlanStatistics rstar_stats;
};

struct RStarPlannerOptions {
  /// Options of the R* search (objective forced to ReachabilityOnly).
  grasping::PlannerOptions rstar;
  /// Options of the fallback with R (objective forced to QualityAndReachability).
  grasping::PlannerOptions fallback;
  /// Share of rstar.time_limit given to R* before falling back; the fallback gets the rest of
  /// fallback.time_limit.
  double rstar_time_share = 0.5;
  /// R* searches (restarts) before falling back. Measured (bench_planner, 50 plans, memory of the balanced
  /// run): 16 instead of 8 takes box from 12.4 to 6.8 ms mean (R: 21.7 ms); with the session's coverage
  /// memory an uncovered object pays the attempts only on its first plans.
  int rstar_max_restarts = 16;
  /// R*'s grasps must reach this validated Q1 (R* is meant to plan grasps as stable as its experiences): a
  /// weaker one fails validation (LowQuality) and R* searches on, within its restarts. Sessions set it to the
  /// 5% quantile of M*_E's Q1. 0: any force closure. Measured against falling back to R for such a grasp
  /// (bench/rstar_codes with experiences of all six objects, bench/results/2026-12-14-rstar-low-quality.txt,
  /// both ways twice in one run): rivella falls back on 4 instead of 10 of 30 plans, its Q1 0.127 instead
  /// of 0.120 (R: 0.146), the pen on 1 instead of 11; plan times unchanged (within ±10%).
  double min_q1 = 0.0;
};

/// What R* has shown about objects across plans (a mutable workspace, thread-safe): after `window`
/// consecutive plans of an object in which R* did not cover it (found no grasp of Q1 >= min_q1, or only one
/// scoring below the coverage threshold), R* is skipped for it (straight to R) except every `retry_every`-th
/// plan, which tries R* again (a covering grasp clears the record). Objects are told apart by content hash.
class RStarCoverage {
 public:
  explicit RStarCoverage(int window = 3, int retry_every = 20) : window_(window), retry_every_(retry_every) {}
  /// true: skip R* for this plan of the object (and count the plan).
  bool skip(std::uint64_t object);
  void record(std::uint64_t object, bool uncovered);

 private:
  struct Entry {
    int consecutive_uncovered = 0;
    int skipped = 0;
  };
  std::mutex mutex_;
  std::unordered_map<std::uint64_t, Entry> entries_;
  int window_, retry_every_;
};

class RStarPlanner {
 public:
  /// `rstar` must be an R* heuristic and `r` an R heuristic, both for `hand`; they are kept alive.
  RStarPlanner(const kinematics::HandModel& hand, const kinematics::SelfCollisionChecker& checker,
               std::shared_ptr<const ForestHeuristic> rstar, std::shared_ptr<const ForestHeuristic> r);
  /// With `coverage`, objects R* has repeatedly not covered go straight to R (fallback_reason
  /// "known_uncovered").
  RStarPlanResult plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                       const RStarPlannerOptions& options, Rng& rng, RStarCoverage* coverage = nullptr) const;

 private:
  std::shared_ptr<const ForestHeuristic> rstar_, r_;
  grasping::GraspPlanner rstar_planner_, r_planner_;
};

}  // namespace tipgrasp::learning
