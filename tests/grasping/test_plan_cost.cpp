// grasping::modeledCost: a plan's counts of its steps weighted by their costs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

// Each cost weighs its own count: a model that prices one step at 1 s and the others at 0 gives that step's
// count, for each step of a real plan; the default model is their weighted sum.
TEST(PlanCost, EachStepsCountIsWeighedByItsCost) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  Rng rng(3);
  PlanStatistics s;
  for (int i = 0; i < 3; ++i) {  // a plan that searched more than once and validated more than one hand
    s = fx().planner.plan(object, hfts, testOptions(), rng).stats;
    if (s.restarts > 1 && s.refinements > 1) break;
  }
  ASSERT_GT(s.heuristic_evaluations, 0);
  ASSERT_GT(s.q1_evaluations, 0);
  ASSERT_GT(s.refinements, 0);
  double PlanCostModel::*const steps[] = {
      &PlanCostModel::per_search_s,        &PlanCostModel::per_heuristic_evaluation_s,
      &PlanCostModel::per_q1_evaluation_s, &PlanCostModel::per_q1_pruned_s,
      &PlanCostModel::per_screen_s,        &PlanCostModel::per_refinement_s,
      &PlanCostModel::per_code_match_s};
  const double counts[] = {
      static_cast<double>(s.restarts),       static_cast<double>(s.heuristic_evaluations),
      static_cast<double>(s.q1_evaluations), static_cast<double>(s.q1_pruned),
      static_cast<double>(s.screened),       static_cast<double>(s.refinements),
      static_cast<double>(s.code_matches)};
  const PlanCostModel defaults;
  double weighted = 0;
  for (std::size_t k = 0; k < std::size(steps); ++k) {
    PlanCostModel one;
    for (const auto step : steps) one.*step = 0.0;
    one.*steps[k] = 1.0;
    EXPECT_EQ(modeledCost(s, one), counts[k]) << k;
    EXPECT_GE(defaults.*steps[k], 0.0) << k;
    weighted += defaults.*steps[k] * counts[k];
  }
  EXPECT_GT(weighted, 0.0);
  EXPECT_NEAR(modeledCost(s), weighted, 1e-12 * weighted);
  // Bad costs are refused.
  for (const double bad : {-1e-6, std::numeric_limits<double>::infinity(), std::nan("")}) {
    PlanCostModel m;
    m.per_screen_s = bad;
    EXPECT_THROW(modeledCost(s, m), InvalidArgument) << bad;
  }
}

// The same seeded plan has the same modeled cost, whatever its measured time.
TEST(PlanCost, TheSameSeededPlanHasTheSameModeledCost) {
  const auto object = fx().catalog.loadObject("rivella");
  const Hfts hfts = Hfts::build(object);
  Rng a(9), b(9);
  for (int i = 0; i < 3; ++i) {
    const auto x = fx().planner.plan(object, hfts, testOptions(), a);
    const auto y = fx().planner.plan(object, hfts, testOptions(), b);
    ASSERT_EQ(x.found(), y.found());
    EXPECT_EQ(modeledCost(x.stats), modeledCost(y.stats)) << i;
    EXPECT_GT(modeledCost(x.stats), 0.0);
  }
}

}  // namespace
