#pragma once
/// A plan's cost modeled from what it did rather than measured: its counts of the planner's steps
/// (PlanStatistics) weighted by each step's mean time. The same plan has the same modeled cost on any
/// machine and under any load, so the choices made from it are reproducible: which of R*'s training
/// candidates is kept (tipgrasp evolve) and when R* is skipped for an object (learning::RStarCoverage).
/// A measured time would make those choices, and every plan after them, depend on the machine's load.

#include "tipgrasp/grasping/planner.hpp"

namespace tipgrasp::grasping {

/// Mean seconds per step (each ≥ 0). Defaults: the SDH on this project's 2-core reference machine, fitted to
/// the per-plan means of the R vs R* table; see plan_cost.cpp for the fit and how well it tracks measured
/// time. Only the costs' ratios matter to the choices made from them.
struct PlanCostModel {
  /// A search (restart): its bookkeeping apart from the steps below.
  double per_search_s = 0.0;
  double per_heuristic_evaluation_s = 0.0;
  /// A Q1 computed in the search (the hull or the three-contact polygon), and one skipped by its bound.
  double per_q1_evaluation_s = 0.0;
  double per_q1_pruned_s = 0.0;
  /// A pad-normal screen (SearchOptions::screen_pad_normals).
  double per_screen_s = 0.0;
  /// A hand post-optimized and validated, and the code match some of them go through first.
  double per_refinement_s = 0.0;
  double per_code_match_s = 0.0;
  PlanCostModel();
};

/// Σ count × cost per step of `stats` (seconds, ≥ 0). Throws InvalidArgument for a negative or non-finite
/// cost in `model`.
double modeledCost(const PlanStatistics& stats, const PlanCostModel& model = PlanCostModel());

}  // namespace tipgrasp::grasping
