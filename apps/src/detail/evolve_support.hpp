#pragma once
// What the evolution loop (evolve_commands.cpp) and the R vs R* table (rstar_table.cpp) share: seeds,
// the object cache, and the evaluation of a session on an object (private to apps).
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/restart_memory.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/learning/memory.hpp"
#include "tipgrasp/learning/planning_session.hpp"

namespace tipgrasp::apps::detail {

using Clock = std::chrono::steady_clock;
/// Seconds since t.
double since(Clock::time_point t);

/// A seed for one stream of a run: `seed` mixed with a tag and up to two numbers (FNV-1a).
std::uint64_t mixSeed(std::uint64_t seed, const std::string& tag, int a, int b = 0);

// Objects and their HFTS (from the on-disk HFTS cache), loaded once per run and shared by every session.
class ObjectCache {
 public:
  explicit ObjectCache(std::filesystem::path hfts_cache) : hfts_cache_(std::move(hfts_cache)) {}
  const std::pair<grasping::ObjectModel, grasping::Hfts>& get(const std::string& name) {
    auto it = cache_.find(name);
    if (it == cache_.end()) {
      auto obj = loadObjectArgument(name, std::nullopt);
      auto h = grasping::Hfts::loadOrBuild(obj, {}, hfts_cache_);
      it = cache_.emplace(name, std::make_pair(std::move(obj), std::move(h))).first;
    }
    return it->second;
  }

 private:
  std::filesystem::path hfts_cache_;
  std::map<std::string, std::pair<grasping::ObjectModel, grasping::Hfts>> cache_;
};

/// Per plan, in EvaluationRecord::extra["per_plan"] and the R vs R* table: searches (restarts), failed
/// validations, ms in the search's Q1, the heuristic, the pad-normal screen, the post-optimization and the
/// validation, the counts of the steps that grasping::modeledCost weighs, and that modeled cost in ms.
inline constexpr const char* kPerPlan[] = {"searches",       "failed_validations",
                                           "q1_ms",          "heuristic_ms",
                                           "screen_ms",      "post_optimization_ms",
                                           "validation_ms",  "heuristic_evaluations",
                                           "q1_evaluations", "q1_pruned",
                                           "screened",       "refinements",
                                           "code_matches",   "modeled_ms"};

/// `grasps` plans of `session` on object `name`, seeded by (seed, heuristic, name, generation), as one
/// evaluation record (ε, Q1, time, fallbacks, per-plan figures).
learning::EvaluationRecord evaluate(const learning::PlanningSession& session, ObjectCache& objects,
                                    const std::string& name, int generation, const std::string& heuristic,
                                    int grasps, const grasping::PlannerOptions& planner, std::uint64_t seed,
                                    grasping::RestartMemory* restart_memory = nullptr);

/// One plan of `session` on `object` for the experience memory (EvolveOptions::executor): without a cell,
/// the plan's grasp if it found one; with a cell, the object on its table at a placement seeded from `rng`,
/// planned with the arm and the motion and run in MuJoCo, the grasp if that succeeded (outcome
/// "succeeded"), else null with `why` the pick's status and reason.
std::optional<learning::Experience> gatherOne(const learning::PlanningSession& session,
                                              const std::shared_ptr<const kinematics::Cell>& cell,
                                              const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                              const grasping::PlannerOptions& planner, int generation,
                                              Rng& rng, std::string* why = nullptr);

/// The cell of EvolveOptions::executor ("sim": options.cell or the bundled one), null without an executor;
/// throws InvalidArgument for another executor.
std::shared_ptr<const kinematics::Cell> executorCell(const EvolveOptions& options);

bool hasEvaluation(const std::vector<learning::EvaluationRecord>& all, int g, const std::string& object,
                   const std::string& heuristic);

/// After the last generation: R* trained on M*_E, the R vs R* table, and the adaptation (rstar_table.cpp).
/// Null when the memory has fewer than rstar_min_experiences experiences.
Json rstarTable(const EvolveOptions& o, const kinematics::HandModel& hand, const std::string& cache,
                ObjectCache& objects, learning::Memory& memory, std::ostream& progress);

}  // namespace tipgrasp::apps::detail
