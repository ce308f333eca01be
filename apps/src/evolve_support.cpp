#include "detail/evolve_support.hpp"

#include <cmath>

#include "detail/evolve_format.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"

namespace tipgrasp::apps::detail {

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::uint64_t mixSeed(std::uint64_t seed, const std::string& tag, int a, int b) {
  std::uint64_t h = fnv1a(&seed, sizeof(seed));
  h = fnv1a(tag.data(), tag.size(), h);
  h = fnv1a(&a, sizeof(a), h);
  return fnv1a(&b, sizeof(b), h);
}

std::optional<learning::Experience> gatherOne(const learning::PlanningSession& session,
                                              const std::shared_ptr<const kinematics::Cell>& cell,
                                              const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                              const grasping::PlannerOptions& planner, int generation,
                                              Rng& rng, std::string* why) {
  if (!cell) {
    const auto p = session.plan(object, hfts, planner, rng);
    if (!p.result.found()) {
      if (why) *why = std::string("planner: ") + grasping::toString(p.result.status);
      return std::nullopt;
    }
    return experienceOf(object, p.result, generation);
  }
  PickOptions pick;
  pick.planner = planner;
  pick.max_trials = 1;
  const std::uint64_t placement = rng.nextSeed();
  const auto [X_WO, r] = pickInCell(session, cell, object, hfts, std::nullopt, placement, pick, rng);
  if (r.status != PickStatus::Succeeded) {
    if (why) *why = std::string(toString(r.status)) + ": " + r.reason;
    return std::nullopt;
  }
  auto e = experienceOf(object, r.plan.result, generation);
  e.outcome = robot_io::toString(r.execution.outcome);
  return e;
}

std::shared_ptr<const kinematics::Cell> executorCell(const EvolveOptions& o) {
  if (o.executor.empty()) {
    if (!o.cell.empty())
      throw InvalidArgument(describeMismatch("evolve --cell", "--executor sim with it", "no --executor"));
    return nullptr;
  }
  if (o.executor != "sim")
    throw InvalidArgument(
        describeMismatch("EvolveOptions.executor", "\"\" or \"sim\"", "'" + o.executor + "'"));
  return std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(o.cell.empty() ? defaultCellFile() : o.cell));
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return {std::nan(""), std::nan("")};
  for (double x : v) s.mean += x / static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

namespace {

std::array<double, std::size(kPerPlan)> perPlan(const grasping::PlanStatistics& s) {
  long failed = 0;
  for (const int n : s.validation_failures) failed += n;
  const auto d = [](auto x) { return static_cast<double>(x); };
  return {d(s.restarts),
          d(failed),
          1e3 * s.q1_time_s,
          1e3 * s.heuristic_time_s,
          1e3 * s.screen_time_s,
          1e3 * s.post_optimization_time_s,
          1e3 * s.validation_time_s,
          d(s.heuristic_evaluations),
          d(s.q1_evaluations),
          d(s.q1_pruned),
          d(s.screened),
          d(s.refinements),
          d(s.code_matches),
          1e3 * grasping::modeledCost(s)};
}

}  // namespace

learning::EvaluationRecord evaluate(const learning::PlanningSession& session, ObjectCache& objects,
                                    const std::string& name, int generation, const std::string& heuristic,
                                    int grasps, const grasping::PlannerOptions& planner, std::uint64_t seed,
                                    grasping::RestartMemory* restart_memory) {
  const auto& [object, hfts] = objects.get(name);
  Rng rng(mixSeed(seed, "eval/" + heuristic + "/" + name, generation));
  std::vector<double> eps, eps_fit, eps_final, q1, time;
  int found = 0, fell_back = 0;
  std::map<std::string, int> fallback_reasons;
  for (const auto reason : learning::kFallbackReasons) fallback_reasons[learning::toString(reason)] = 0;
  // Where the plans' time went, summed over R*'s attempt and its fallback (kPerPlan order).
  std::array<double, std::size(kPerPlan)> per_plan{};
  const auto add = [&](const grasping::PlanStatistics& s) {
    const auto v = perPlan(s);
    for (std::size_t k = 0; k < per_plan.size(); ++k) per_plan[k] += v[k] / std::max(1, grasps);
  };
  for (int i = 0; i < grasps; ++i) {
    const auto p = session.plan(object, hfts, planner, rng, restart_memory);
    add(p.result.stats);
    if (p.fellBack() && p.rstar_attempt) add(p.rstar_attempt->stats);  // R*'s attempt before its fallback
    time.push_back(p.result.time_s);
    fell_back += p.fellBack();
    if (p.fellBack()) ++fallback_reasons[learning::toString(p.fallback)];
    if (!p.result.found()) continue;
    ++found;
    eps.push_back(100 * p.result.epsilon_heuristic);
    eps_fit.push_back(100 * p.result.epsilon_fit);
    eps_final.push_back(100 * p.result.epsilon);
    q1.push_back(p.result.q1);
  }
  learning::EvaluationRecord e;
  e.generation = generation;
  e.object = name;
  e.heuristic = heuristic;
  e.grasps = grasps;
  e.success_rate = static_cast<double>(found) / std::max(1, grasps);
  const auto se = stats(eps), sq = stats(q1), st = stats(time), sf = stats(eps_fit), sl = stats(eps_final);
  e.mean_epsilon_cm = se.mean;
  e.std_epsilon_cm = se.std;
  e.mean_q1 = sq.mean;
  e.std_q1 = sq.std;
  e.mean_time_s = st.mean;
  e.std_time_s = st.std;
  e.extra =
      Json{{"epsilon_fit_cm", {{"mean", sf.mean}, {"std", sf.std}}},
           {"epsilon_final_cm", {{"mean", sl.mean}, {"std", sl.std}}},
           {"fell_back_to_r", fell_back},
           {"fallback_reasons", fallback_reasons},
           {"alpha", planner.search.alpha},
           {"restart_memory_probability", restart_memory ? planner.search.restart_memory_probability : 0.0},
           {"time_limit_s", planner.termination.time_limit}};
  for (std::size_t k = 0; k < per_plan.size(); ++k) e.extra["per_plan"][kPerPlan[k]] = per_plan[k];
  return e;
}

bool hasEvaluation(const std::vector<learning::EvaluationRecord>& all, int g, const std::string& object,
                   const std::string& heuristic) {
  for (const auto& e : all)
    if (e.generation == g && e.object == object && e.heuristic == heuristic) return true;
  return false;
}

}  // namespace tipgrasp::apps::detail
