#pragma once
/// PlanningSession: a hand, its collision checker and one heuristic (the kd-tree baseline, R, or R* with its
/// fallback to R), loaded once and planning any number of grasps, the way `tipgrasp plan --heuristic ...`
/// does. R* sessions keep a per-object record of R*'s coverage (RStarCoverage) across plans.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"
#include "tipgrasp/learning/memory.hpp"
#include "tipgrasp/learning/rstar_planner.hpp"

namespace tipgrasp::learning {

/// Which reachability heuristic plans: "kdtree" (the baseline of [14], cached on disk), "forest" (R from a
/// memory) or "rstar" (R* from a memory, falling back to the memory's R for objects it does not cover).
struct HeuristicChoice {
  std::string kind = "kdtree";
  /// The memory database (forest, rstar).
  std::filesystem::path memory;
  /// The kd-tree's options (kdtree).
  KdTreeHeuristicOptions kdtree;
};

/// α when the user gives none: 3 for the kd-tree (R = −code distance), 0.5 for the learned R (R ∈ (0, 1)).
double defaultAlpha(const std::string& heuristic_kind);

/// The stability R* grasps must reach: per object, the 5% quantile of its experiences' validated Q1; the
/// smallest over the objects (an object with naturally low Q1, a thin pen, sets the bar for all). 0 if none.
double experienceQualityFloor(const std::vector<Experience>& experiences);

/// The experiences of each object (by name) whose validated Q1 is among the top `share` of that object's
/// (at least one per object; ties broken by order), in their original order. Throws InvalidArgument unless
/// share is in (0, 1].
std::vector<Experience> strongestExperiences(const std::vector<Experience>& experiences, double share);

/// Immutable after construction but for R*'s coverage record (a thread-safe workspace); plan() is const and
/// thread-safe.
class PlanningSession {
 public:
  /// Loads the chosen heuristic for `hand`: the kd-tree from `cache_dir` (built and cached on first use,
  /// ~1 s), or R / R* from the memory. Throws FileError / InvalidArgument if the memory has no such model or
  /// belongs to another hand.
  PlanningSession(const kinematics::HandModel& hand, const std::filesystem::path& cache_dir,
                  const HeuristicChoice& choice = {});
  /// A session over learned heuristics held in memory (the evolution loop): `r` plans; with `rstar`, R* plans
  /// and falls back to `r`, requiring validated Q1 ≥ rstar_min_q1 of R*'s grasps.
  PlanningSession(const kinematics::HandModel& hand, const std::filesystem::path& cache_dir,
                  std::shared_ptr<const ForestHeuristic> r,
                  std::shared_ptr<const ForestHeuristic> rstar = nullptr, double rstar_min_q1 = 0.0);
  PlanningSession(const PlanningSession&) = delete;
  PlanningSession& operator=(const PlanningSession&) = delete;

  const kinematics::HandModel& hand() const { return hand_; }
  const kinematics::SelfCollisionChecker& checker() const { return checker_; }
  /// The planner with the primary heuristic (R* plans go through plan()).
  const grasping::GraspPlanner& planner() const { return *planner_; }
  const grasping::ReachabilityHeuristic& heuristic() const { return *heuristic_; }
  /// {"kind", and for learned ones "memory", "<kind>_generation", "rstar_min_q1"}.
  const Json& heuristicParams() const { return heuristic_params_; }
  const std::filesystem::path& cacheDirectory() const { return cache_dir_; }
  /// The object's HFTS, from the cache or built and cached.
  grasping::Hfts hfts(const grasping::ObjectModel& object) const;
  /// The options an R* plan of this session uses, derived from `options` (rstarPlannerOptions with R*'s
  /// coverage threshold and the session's Q1 floor). Only for sessions with R*.
  RStarPlannerOptions rstarOptions(const grasping::PlannerOptions& options) const;
  /// Plans one grasp with the session's heuristic. R*: rstarOptions(options), with the fallback to R, and
  /// objects R* is not expected to cover go straight to R (options.termination.time_limit is the whole
  /// budget). With `memory` (the caller's workspace), restarts may start where earlier plans' successful
  /// ones did. With `use_coverage` false, R* sessions neither consult nor update the coverage record (a plan
  /// that depends on nothing but its arguments).
  SessionPlan plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                   const grasping::PlannerOptions& options, Rng& rng,
                   grasping::RestartMemory* memory = nullptr, bool use_coverage = true) const;

 private:
  void makePlanners();
  kinematics::HandModel hand_;
  kinematics::SelfCollisionChecker checker_;
  std::filesystem::path cache_dir_;
  std::shared_ptr<const grasping::ReachabilityHeuristic> heuristic_;
  std::shared_ptr<const ForestHeuristic> r_, rstar_;
  std::unique_ptr<grasping::GraspPlanner> planner_;
  std::unique_ptr<RStarPlanner> rstar_planner_;
  /// What R* has shown about the objects this session planned on (a workspace; thread-safe).
  mutable RStarCoverage rstar_coverage_;
  double rstar_min_q1_ = 0.0;
  Json heuristic_params_ = Json::object();
};

}  // namespace tipgrasp::learning
