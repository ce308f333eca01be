#include "tipgrasp/learning/many_grasps.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"

namespace tipgrasp::learning {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void checkOptions(const ManyGraspsOptions& o) {
  if (o.grasps < 1 || o.grasps > 100000 || !(o.contact_tolerance > 0) ||
      !std::isfinite(o.contact_tolerance) || o.threads < 0 || !(o.time_limit >= 0) ||
      !std::isfinite(o.time_limit) || (o.max_plans != 0 && o.max_plans < o.grasps))
    throw InvalidArgument(describeMismatch(
        "ManyGraspsOptions",
        "1..100000 grasps, max_plans 0 or ≥ grasps, contact tolerance > 0 m, threads ≥ 0, time limit ≥ 0 s",
        std::to_string(o.grasps) + " grasps, max_plans " + std::to_string(o.max_plans) + ", tolerance " +
            std::to_string(o.contact_tolerance) + " m, " + std::to_string(o.threads) +
            " threads, time limit " + std::to_string(o.time_limit) + " s"));
}

}  // namespace

std::string toString(ManyGraspsStatus s) {
  switch (s) {
    case ManyGraspsStatus::Complete:
      return "complete";
    case ManyGraspsStatus::Partial:
      return "partial";
    case ManyGraspsStatus::None:
      return "none";
  }
  return "unknown";
}

std::vector<std::uint64_t> graspSeeds(std::uint64_t seed, std::size_t count) {
  std::vector<std::uint64_t> seeds;
  seeds.reserve(count);
  Rng draw(seed);
  for (std::size_t k = 0; k < count; ++k) seeds.push_back(k == 0 ? seed : draw.nextSeed());
  return seeds;
}

bool sameContacts(const grasping::PlanResult& a, const grasping::PlanResult& b, double tolerance) {
  if (a.contacts.size() != b.contacts.size()) return false;
  for (std::size_t i = 0; i < a.contacts.size(); ++i)
    if ((a.contacts[i].p - b.contacts[i].p).norm() > tolerance) return false;
  return true;
}

ManyGrasps planManyGrasps(const PlanningSession& session, const grasping::ObjectModel& object,
                          const grasping::Hfts& hfts, const grasping::PlannerOptions& planner,
                          std::uint64_t seed, const ManyGraspsOptions& o) {
  checkOptions(o);
  grasping::checkPlannerOptions(planner);
  const auto start = Clock::now();
  const std::size_t max_plans = o.max_plans == 0 ? 4 * o.grasps : o.max_plans;
  const auto seeds = graspSeeds(seed, max_plans);
  const int threads = o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  ManyGrasps out;
  out.threads = threads;
  std::vector<PlannedGrasp> kept;  // in seed order
  // Rounds: the plans of the grasps still missing, in parallel; then kept in seed order unless the same as
  // an earlier one. A round's plans depend only on their seeds, so what is kept does not depend on threads.
  while (kept.size() < o.grasps && out.plans < max_plans && !out.time_limit_reached) {
    const std::size_t first = out.plans;
    const std::size_t count = std::min(o.grasps - kept.size(), max_plans - first);
    std::vector<std::optional<SessionPlan>> round(count);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, count, [&](std::size_t k) {
        if (o.time_limit > 0 && secondsSince(start) >= o.time_limit) return;
        Rng rng(seeds[first + k]);
        round[k] = session.plan(object, hfts, planner, rng, nullptr, /*use_coverage=*/false);
      });
    });
    for (std::size_t k = 0; k < count; ++k) {
      if (!round[k]) {  // not started: the time limit
        out.time_limit_reached = true;
        continue;
      }
      ++out.plans;
      auto& plan = *round[k];
      if (!plan.result.found()) {
        ++out.not_found;
        continue;
      }
      const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const PlannedGrasp& g) {
        return sameContacts(g.plan.result, plan.result, o.contact_tolerance);
      });
      if (duplicate) {
        ++out.duplicates;
        continue;
      }
      const double objective = plan.result.search_q1 + planner.search.alpha * plan.result.reachability;
      kept.push_back({std::move(plan), seeds[first + k], objective});
    }
    if (o.time_limit > 0 && secondsSince(start) >= o.time_limit) out.time_limit_reached = true;
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const PlannedGrasp& a, const PlannedGrasp& b) { return a.objective > b.objective; });
  out.grasps = std::move(kept);
  out.status = out.grasps.size() >= o.grasps ? ManyGraspsStatus::Complete
               : out.grasps.empty()          ? ManyGraspsStatus::None
                                             : ManyGraspsStatus::Partial;
  out.time_s = secondsSince(start);
  return out;
}

}  // namespace tipgrasp::learning
