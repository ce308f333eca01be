#include "tipgrasp/grasping/plan_cost.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {

// Fitted by non-negative least squares on relative error to the per-plan means of the R vs R* table on the
// reference machine; the fit, its data and how well it tracks measured time: bench/results/INDEX.md
// ("modeledCost weights").
PlanCostModel::PlanCostModel()
    : per_search_s(0.0),
      per_heuristic_evaluation_s(1.6e-6),
      per_q1_evaluation_s(6.2e-6),
      per_q1_pruned_s(5.1e-6),
      per_screen_s(1.7e-6),
      per_refinement_s(80e-6),
      per_code_match_s(400e-6) {}

double modeledCost(const PlanStatistics& s, const PlanCostModel& m) {
  const auto d = [](auto n) { return static_cast<double>(n); };
  const std::pair<double, double> terms[] = {// (cost per step, count)
                                             {m.per_search_s, d(s.restarts)},
                                             {m.per_heuristic_evaluation_s, d(s.heuristic_evaluations)},
                                             {m.per_q1_evaluation_s, d(s.q1_evaluations)},
                                             {m.per_q1_pruned_s, d(s.q1_pruned)},
                                             {m.per_screen_s, d(s.screened)},
                                             {m.per_refinement_s, d(s.refinements)},
                                             {m.per_code_match_s, d(s.code_matches)}};
  double cost = 0.0;
  for (const auto& [c, n] : terms) {
    if (!(c >= 0.0) || !std::isfinite(c))
      throw InvalidArgument(describeMismatch("PlanCostModel", "finite costs >= 0 s per step",
                                             "a cost of " + std::to_string(c)));
    cost += c * n;
  }
  return cost;
}

}  // namespace tipgrasp::grasping
