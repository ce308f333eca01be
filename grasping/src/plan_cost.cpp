#include "tipgrasp/grasping/plan_cost.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::grasping {

// Fitted (bench/results/2026-12-17-rstar-time-floor/fit_cost.py: non-negative least squares, relative error)
// to the per-plan means of 108 rows of the R vs R* table (6 objects × R, R*, R* adapted × 6 training seeds of
// R*, 100 plans each, the balanced run's memory) on the reference machine. Modeled / measured plan time:
// median 1.01, 5–95% 0.76–1.13 per row; R*/R per object modeled against measured: correlation 0.986, 5–95% of
// their quotient 0.84–1.15 (the measured ratios alone vary by ±10% between runs). The searches' own
// bookkeeping came out as 0 (it scales with their evaluations, which carry it). Code matches are too rare in
// those plans to fit (R's and R*'s hands are mostly within skip_code_match_below); their cost is the table's
// post-optimization time regressed on refinements and code matches.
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
