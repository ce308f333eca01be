#pragma once
/// Pure manifold-based planning (paper Sec. III-D): search with Γ = R* alone (no Q1 while searching), and
/// fall back to Γ = Q + α R for an object R* does not cover.
///
/// "Does not cover": R* found no valid grasp (Q1 at least RStarPlannerOptions::min_q1) within its restarts
/// and share of the time budget, or its searches end below R*'s coverage threshold (the 5% quantile
/// of the scores of held-out experiences, ForestHeuristicOptions::coverage_holdout): the object asks for
/// grasps unlike any experienced one. The fallback
/// then plans with R in the remaining time.

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace tipgrasp::learning {

/// Every RStarPlanResult::fallback_reason but "" (for tables that count them).
inline constexpr std::array<const char*, 3> kRStarFallbackReasons{"not_found", "below_coverage",
                                                                  "known_uncovered"};

struct RStarPlanResult {
  grasping::PlanResult result;
  /// true if the grasp (or the failure) came from the fallback with R.
  bool fell_back = false;
  /// Why: "" (no fallback), "not_found" (no valid grasp of Q1 >= min_q1 within R*'s restarts or time),
  /// "below_coverage" (R*'s grasp, or the best leaves of rstar_max_uncovered_restarts of its searches,
  /// scored below its coverage threshold), "known_uncovered".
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
  /// R* searches (restarts) before falling back, and the leaf tuples it turns into hands and validates per
  /// search (PlannerOptions::leaf_candidates of R*'s search; the fallback keeps its own). R*'s best leaves
  /// are near-duplicates of one grasp kind, so when the first fails the next ones mostly fail the same way,
  /// and a new search is the better use of the time; with an uncovered object the session's coverage record
  /// makes the attempts rare (RStarCoverage).
  /// Measured with bench/rstar_seeds.sh (R* retrained with seeds 1-3 on the balanced run's 1200
  /// experiences, 100 plans per object and heuristic, bench/results/2026-12-16-rstar-seeds), R*/R plan time
  /// mean (range) and fallbacks per 100 plans:
  /// - 16 restarts × 4 hands (before): rivella 0.39 (0.37-0.42), 2.7; box 0.60 (0.36-0.73), 18; key 0.77.
  /// - 32 × 4: rivella 0.36, 0.3; box 0.50 (0.36-0.64), 1.0; key 0.76.
  /// - 16 × 2: rivella 0.42, 5.0; box 0.48, 15; key 0.70.
  /// - 32 × 2 (these defaults): rivella 0.33 (0.30-0.35), 0.3; box 0.40 (0.26-0.51), 1.3; key 0.62.
  /// Q1 relative to R's within ±2% across the four. Pen, jug (100 fallbacks in all) and the ball (56-57) are
  /// not helped. For R, 2 hands per search is mixed (bench_planner: rivella +8%, box −7%, key −13%), so R
  /// keeps PlannerOptions' 4.
  int rstar_max_restarts = 32;
  int rstar_leaf_candidates = 2;
  /// R*'s search screens its tuples' pad normals (PlannerOptions::screen_pad_normals; the fallback to R
  /// keeps its own options). Measured with bench/rstar_seeds.sh (3 seeds × 100 plans per object, 5 runs on
  /// against 2 off, alternated; bench/results/2026-12-17-rstar-pad-normal-screen), R* adapted / R off → on:
  /// rivella 0.36 → 0.30, box 0.46 → 0.34, key 0.43 → 0.26, jug 0.17 → 0.16, but pen 0.32 → 0.42 and
  /// ball 0.24 → 0.27; Q1 relative to R's 0.83 → 0.79 (rivella), 0.87 → 0.82 (box), others within 0.02.
  bool rstar_screen_pad_normals = true;
  /// R*'s grasps must reach this validated Q1 (R* is meant to plan grasps as stable as its experiences): a
  /// weaker one fails validation (LowQuality) and R* searches on, within its restarts. Sessions set it to the
  /// 5% quantile of M*_E's Q1. 0: any force closure. Measured against falling back to R for such a grasp
  /// (bench/rstar_codes with experiences of all six objects, bench/results/2026-12-14-rstar-low-quality.txt,
  /// both ways twice in one run): rivella falls back on 4 instead of 10 of 30 plans, its Q1 0.127 instead
  /// of 0.120 (R: 0.146), the pen on 1 instead of 11; plan times unchanged (within ±10%).
  double min_q1 = 0.0;
  /// R* turns no leaf tuple scoring below its coverage threshold into a hand (it would refuse the grasp
  /// anyway) and searches on; after this many searches whose leaves all scored below it, it falls back
  /// ("below_coverage"). 0: such leaves are validated like the others, and the first valid grasp among
  /// them falls back (before this option: R* ended at the first valid grasp, covered or not).
  /// Measured with bench/rstar_seeds.sh on the balanced run's 1200 experiences (seeds 1-3, 100 plans per
  /// object; 0 four times, 12 three times, alternated; bench/results/2026-12-16-rstar-uncovered-leaves),
  /// R*/R plan time 0 → 12, mean over the runs and seeds:
  /// - R*: ball 0.35 → 0.29 (fallbacks per 100 plans 7 → 0), key 0.69 → 0.60 (20 → 8), rivella 0.43 →
  ///   0.42 (1 → 0); box, pen, jug within ±3% (pen and jug uncovered either way: 1.13-1.16, 1.04-1.08).
  /// - R* adapted: pen 0.89 → 0.70, box 0.56 → 0.53, rivella 0.40 → 0.38, jug 0.168 → 0.154, key 0.60 →
  ///   0.60, ball 0.27 → 0.27 (fallbacks within ±3 per 100 plans). Summed over the six objects, by seed:
  ///   0.43, 0.48, 0.33 → 0.36, 0.47, 0.31. Q1 within ±2%.
  /// Searching on without a limit (32 = rstar_max_restarts) costs more on uncovered objects (jug 1.20); 6
  /// gives up on covered ones (the pen adapted fell back on 39 of 100 plans).
  /// 20 since searches are abandoned above the leaves (rstar_abandon_margin), which makes such searches
  /// cheaper: 12 against 20 in five alternated pairs, two batches
  /// (bench/results/2026-12-17-validation-q1-bounds), R* adapted / R mean: pen 0.332 → 0.308 (fallbacks
  /// 1.3 → 0 per 100 plans), key 0.212 → 0.219, the others within ±0.01; R* before adaptation: jug 0.79 →
  /// 0.70 (fallbacks 66 → 51), key 0.36 → 0.33 (12 → 6).
  int rstar_max_uncovered_restarts = 20;
  /// With rstar_max_uncovered_restarts > 0, R*'s search abandons a restart whose incumbent above the
  /// leaves scores below its coverage threshold by more than this (log-density units; PlannerOptions::
  /// abandon_below_min_gamma_margin): such a restart counts as one below coverage. ∞: never. Measured with
  /// bench/rstar_seeds.sh (3 seeds × 100 plans per object, 0 and ∞ alternated twice in one run;
  /// bench/results/2026-12-17-rstar-abandon), R* adapted / R, ∞ → 0: pen 0.52, 0.49 → 0.41, 0.39;
  /// jug 0.128, 0.114 → 0.098, 0.100; rivella 0.31, 0.30 → 0.29, 0.29; box 0.29, 0.27 → 0.26, 0.27; ball
  /// and key within ±0.03. Q1 relative to R's within ±0.03.
  double rstar_abandon_margin = 0.0;
};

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
/// Why not a fixed rule (the first version: skip after 3 consecutive uncovered plans, retry every 20th): on
/// the R vs R* table it turned a few unlucky plans at the start into falling back on the whole object. With
/// R* retrained under 3 seeds on the balanced run's 1200 experiences, 30 plans per object, the box fell back
/// on 22 of 30 plans with one seed (3 not found, then 19 skipped) and on 1 with the others, and the ball on
/// 30, 2 and 25 (4 below the coverage threshold, then skipped). Measured with bench/rstar_seeds.sh, 3 seeds ×
/// 100 plans per object, both rules alternated twice in one run (bench/results/2026-12-15-rstar-seeds):
/// - 1200 experiences: the ball's fallbacks went from 23 (0–67) to 7 (0–17) per 100 plans, and R*/R time
///   from 0.45 to 0.34. The pen went from 1.22–1.29 to 1.05–1.16, the key from 0.65 to 0.60–0.63. Rivella
///   went from 0.51 to 0.53–0.57 (3 → 5 fallbacks). Box and jug are unchanged.
/// - 2920 experiences (generation 73): rivella's fallbacks went from 6.7 (1–17) to 2.7 (1–4), and R*/R from
///   0.50–0.52 to 0.44. The box went from 0.41–0.43 to 0.46–0.47. The other four are uncovered under
///   either rule (1.0–1.2).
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
  /// (fallback_reason "known_uncovered"); see RStarCoverage.
  /// With `memory`, both R*'s search and the fallback start restarts where earlier successful ones did
  /// (grasping::RestartMemory; they keep separate records by objective).
  RStarPlanResult plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                       const RStarPlannerOptions& options, Rng& rng, RStarCoverage* coverage = nullptr,
                       grasping::RestartMemory* memory = nullptr) const;

 private:
  std::shared_ptr<const ForestHeuristic> rstar_, r_;
  grasping::GraspPlanner rstar_planner_, r_planner_;
};

}  // namespace tipgrasp::learning
