#pragma once
/// Many distinct grasps of one object at once, planned on all cores (`tipgrasp plan --grasps N`, the
/// service's "grasps"). Plan k uses its own generator seeded with seeds[k] (seeds[0] = the caller's seed,
/// the others drawn from a generator seeded with it), so each grasp is the one `plan --seed seeds[k]` finds
/// and the result does not depend on the number of threads.

#include <cstdint>
#include <string>
#include <vector>

#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/planning_session.hpp"

namespace tipgrasp::learning {

struct ManyGraspsOptions {
  /// N, the distinct grasps wanted (≥ 1).
  std::size_t grasps = 10;
  /// Plans made at most before giving up on N (0: 4 N). Plans run in rounds of the grasps still missing.
  std::size_t max_plans = 0;
  /// Two grasps are the same when every fingertip's planned contact is within this distance of the other's,
  /// metres (> 0; default 5 mm); the later plan's is dropped.
  double contact_tolerance = 0.005;
  /// Threads (0: all cores). Only the time depends on it.
  int threads = 0;
  /// Wall-clock budget of the whole request, s (0: none beyond the plans' own time limits). Plans of a round
  /// not started when it ends are not made.
  double time_limit = 0.0;
};

enum class ManyGraspsStatus {
  Complete,  ///< N distinct grasps
  Partial,   ///< fewer: max_plans made, or the time limit reached, with at least one grasp
  None,      ///< no grasp found
};
std::string toString(ManyGraspsStatus status);

struct PlannedGrasp {
  SessionPlan plan;
  /// The seed of its plan.
  std::uint64_t seed = 0;
  /// Its objective Γ = search Q1 + α R (α of the options), by which the grasps are ordered.
  double objective = 0.0;
};

struct ManyGrasps {
  ManyGraspsStatus status = ManyGraspsStatus::None;
  /// The distinct grasps, best objective first (ties: earlier seed first); at most N.
  std::vector<PlannedGrasp> grasps;
  std::size_t plans = 0;       ///< plans made
  std::size_t not_found = 0;   ///< plans that found no grasp
  std::size_t duplicates = 0;  ///< found grasps dropped as the same as an earlier one
  bool time_limit_reached = false;
  double time_s = 0.0;  ///< wall clock of the whole request
  int threads = 0;      ///< threads used
};

/// The seed of plan k for the request's seed (k = 0: the seed itself).
std::vector<std::uint64_t> graspSeeds(std::uint64_t seed, std::size_t count);

/// Whether two grasps' contacts are within `tolerance` of each other, fingertip by fingertip (m).
bool sameContacts(const grasping::PlanResult& a, const grasping::PlanResult& b, double tolerance);

/// Plans up to options.grasps distinct grasps of `object` with the session's heuristic. R* sessions plan
/// each grasp as plan() does but without the coverage record (which would make a grasp depend on the order
/// plans finish in). Throws InvalidArgument for bad options (and what plan() throws).
ManyGrasps planManyGrasps(const PlanningSession& session, const grasping::ObjectModel& object,
                          const grasping::Hfts& hfts, const grasping::PlannerOptions& planner,
                          std::uint64_t seed, const ManyGraspsOptions& options = {});

}  // namespace tipgrasp::learning
