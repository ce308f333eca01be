#pragma once
/// `tipgrasp plan` and `tipgrasp demo` as functions: the planning session (hand, collision checker, kd-tree
/// heuristic, planner) is built once and reused for every object and grasp.

#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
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

namespace tipgrasp::apps {

/// Which reachability heuristic plans: "kdtree" (the baseline of [14], cached on disk), "forest" (R from a
/// memory) or "rstar" (R* from a memory, falling back to the memory's R for objects it does not cover).
struct HeuristicChoice {
  std::string kind = "kdtree";
  /// The memory database (forest, rstar).
  std::filesystem::path memory;
  /// The kd-tree's options (kdtree).
  learning::KdTreeHeuristicOptions kdtree;
};

/// α when the user gives none: 3 for the kd-tree (R = −code distance), 0.5 for the learned R (R ∈ (0, 1);
/// see forest_heuristic.hpp).
double defaultAlpha(const std::string& heuristic_kind);

/// The stability R* grasps must reach: per object, the 5% quantile of its experiences' validated Q1; the
/// smallest over the objects (an object with naturally low Q1, a thin pen, sets the bar for all). 0 if none.
/// Why not each object's own quantile (and the smallest for a new object): measured with bench/rstar_seeds.sh
/// (3 seeds × 100 plans, after --rstar-adapt 60, both ways alternated twice, bench/results/
/// 2026-12-16-rstar-adapt), R* on the box then reaches 0.98 of R's Q1 instead of 0.90, but takes 0.59-0.74
/// of R's time instead of 0.48-0.50 and falls back on 20-24 plans of 100 instead of 5-9; the key takes
/// 0.68-0.76 against 0.70-0.75 and the rest are within noise.
double experienceQualityFloor(const std::vector<learning::Experience>& experiences);

/// The experiences of each object (by name) whose validated Q1 is among the top `share` of that object's
/// (at least one per object; ties broken by order), in their original order. Throws InvalidArgument unless
/// share is in (0, 1].
std::vector<learning::Experience> strongestExperiences(const std::vector<learning::Experience>& experiences,
                                                       double share);

/// One plan through a session: the planner's result, and for R* whether it fell back to R.
struct SessionPlan {
  grasping::PlanResult result;
  bool fell_back = false;
  std::string fallback_reason;
  /// R*'s own attempt when it fell back (null otherwise).
  Json rstar_attempt = nullptr;
  /// Its statistics (result.stats are then the fallback's); none without a fallback.
  std::optional<grasping::PlanStatistics> rstar_attempt_stats = std::nullopt;
};

class PlanningSession {
 public:
  /// Loads the hand and the chosen heuristic: the kd-tree from `cache_dir` (built and cached on first use,
  /// ~1 s), or R / R* from the memory. Throws FileError / InvalidArgument if the memory has no such model or
  /// belongs to another hand.
  PlanningSession(const std::string& hand, const std::filesystem::path& cache_dir,
                  const HeuristicChoice& choice = {});
  /// A session over learned heuristics held in memory (the evolution loop): `r` plans; with `rstar`, R* plans
  /// and falls back to `r`.
  PlanningSession(const kinematics::HandModel& hand, const std::filesystem::path& cache_dir,
                  std::shared_ptr<const learning::ForestHeuristic> r,
                  std::shared_ptr<const learning::ForestHeuristic> rstar = nullptr,
                  double rstar_min_q1 = 0.0);
  PlanningSession(const PlanningSession&) = delete;
  PlanningSession& operator=(const PlanningSession&) = delete;

  const kinematics::HandModel& hand() const { return hand_; }
  const kinematics::SelfCollisionChecker& checker() const { return checker_; }
  /// The planner with the primary heuristic (R* plans go through plan()).
  const grasping::GraspPlanner& planner() const { return *planner_; }
  const grasping::ReachabilityHeuristic& heuristic() const { return *heuristic_; }
  /// {"kind", and for learned ones "memory", "generation"}.
  const Json& heuristicParams() const { return heuristic_params_; }
  const std::filesystem::path& cacheDirectory() const { return cache_dir_; }
  /// The object's HFTS, from the cache or built and cached.
  grasping::Hfts hfts(const grasping::ObjectModel& object) const;
  /// Plans one grasp with the session's heuristic (R*: ReachabilityOnly with fallback, and objects R* failed
  /// to cover 3 plans in a row go straight to R; options.time_limit is the whole budget). Thread-safe.
  /// With `memory` (the caller's workspace), restarts may start where earlier plans' successful ones did.
  SessionPlan plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                   const grasping::PlannerOptions& options, Rng& rng,
                   grasping::RestartMemory* memory = nullptr) const;

 private:
  void makePlanners();
  kinematics::HandModel hand_;
  kinematics::SelfCollisionChecker checker_;
  std::filesystem::path cache_dir_;
  std::shared_ptr<const grasping::ReachabilityHeuristic> heuristic_;
  std::shared_ptr<const learning::ForestHeuristic> r_, rstar_;
  std::unique_ptr<grasping::GraspPlanner> planner_;
  std::unique_ptr<learning::RStarPlanner> rstar_planner_;
  /// What R* has shown about the objects this session planned on (a workspace; thread-safe).
  mutable learning::RStarCoverage rstar_coverage_;
  double rstar_min_q1_ = 0.0;
  Json heuristic_params_ = Json::object();
};

/// The bundled catalog (datasets/objects/catalog.json).
std::filesystem::path catalogPath();

/// --object: a catalog name, or a mesh file read in `unit` (m if not given). A unit that contradicts the
/// catalog's is refused.
grasping::ObjectModel loadObjectArgument(const std::string& object, const std::optional<std::string>& unit);

/// The JSON of one plan (DESIGN/issue format): status, contacts, q, X_OH, fingertips_achieved, com, q1,
/// epsilon_cm, time_s, params, and statistics.
Json planReport(const PlanningSession& session, const grasping::ObjectModel& object, const SessionPlan& plan,
                const grasping::PlannerOptions& options, std::uint64_t seed);

/// A found grasp as an experience of `object` (paper Sec. III-B: Θ_E the planned configuration, r the
/// distance from the centre of mass to the contacts' centroid, metres), made by `generation`'s heuristic.
/// Throws InvalidArgument for a plan that found no grasp.
learning::Experience experienceOf(const grasping::ObjectModel& object, const grasping::PlanResult& plan,
                                  int generation);

/// `tipgrasp plan --record`: stores a found grasp in the memory at `memory` (created if absent) as an
/// experience in M_E (the next `tipgrasp evolve` generation dreams on it, whatever the object) and M*_E (R*
/// learns from it when next trained); committed before returning. Returns its id. Throws FileError for a
/// memory of another hand or a corrupt one, InvalidArgument for a plan that found no grasp.
std::int64_t recordExperience(const std::filesystem::path& memory, const kinematics::HandModel& hand,
                              const grasping::ObjectModel& object, const grasping::PlanResult& plan);

struct DemoOptions {
  /// The paper's six evaluation objects.
  std::vector<std::string> objects = {"rivella", "box", "pen", "jug", "ball", "key"};
  int grasps_per_object = 10;
  std::uint64_t seed = 1;
  /// Scene files and demo.json are written here.
  std::filesystem::path out_dir = "tipgrasp-demo";
  grasping::PlannerOptions planner;
};

/// Plans the grasps, prints the paper's Fig. 9 table (Err cm, Q, Time s as mean +- std, plus success rate) to
/// `table`, writes one scene PLY per object (its first grasp) and returns the figures as JSON.
Json runDemo(const PlanningSession& session, const DemoOptions& options, std::ostream& table);

}  // namespace tipgrasp::apps
