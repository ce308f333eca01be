// The planner's search options: fingertip assignments, the Γ floor and abandoned restarts, the pad-normal
// screen, the restart memory.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>

#include "planner_fixture.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

double reachabilityOf(const std::vector<Contact>& contacts, const ObjectModel& object) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : contacts) centroid += c.p / static_cast<double>(contacts.size());
  return fx()
      .heuristic
      ->evaluate(computeGraspCode(contacts, fx().heuristic->codeOptions()),
                 (centroid - object.centerOfMass()).norm())
      .score;
}

TEST(Planner, FoundGraspsGiveTheirContactsToTheFingertipsInTheBestScoredAssignment) {
  // Oracle: the heuristic itself on all 3! orders of the found grasp's contacts (Q1 is the same in each, so
  // Γ ranks them by reachability). Without candidate_assignments the searched order is kept, and under
  // Q + αR it is not always the best: the same check must then find a better order for some grasps.
  for (const auto objective :
       {PlannerObjective::QualityAndReachability, PlannerObjective::ReachabilityOnly}) {
    int better_order_without = 0, found_with = 0;
    for (const bool assign : {true, false}) {
      for (const char* name : {"box", "key"}) {
        const auto object = fx().catalog.loadObject(name);
        const Hfts hfts = Hfts::build(object);
        PlannerOptions o = testOptions();
        o.search.objective = objective;
        o.search.candidate_assignments = assign;
        Rng rng(5);
        for (int i = 0; i < 10; ++i) {
          const auto r = fx().planner.plan(object, hfts, o, rng);
          if (!r.found()) continue;
          found_with += assign;
          const double planned = reachabilityOf(r.contacts, object);
          EXPECT_NEAR(r.reachability, planned, 1e-9 * (1 + std::abs(planned)));
          std::vector<int> order{0, 1, 2};
          double best_other = -std::numeric_limits<double>::infinity();
          while (std::next_permutation(order.begin(), order.end())) {
            std::vector<Contact> permuted;
            for (const int k : order) permuted.push_back(r.contacts[static_cast<std::size_t>(k)]);
            best_other = std::max(best_other, reachabilityOf(permuted, object));
          }
          if (assign) {
            EXPECT_GE(planned, best_other) << name << " plan " << i << " " << toString(objective);
          } else {
            better_order_without += best_other > planned;
          }
        }
      }
    }
    EXPECT_GE(found_with, 16) << toString(objective);
    std::printf("%s: %d of the grasps planned without assignments had a better order\n", toString(objective),
                better_order_without);
    // Under Q + αR the searched order often is not the best. (Under R alone it was the best in all of these
    // plans: climbing on reachability alone already lands on the best order of its contacts.)
    if (objective == PlannerObjective::QualityAndReachability) {
      EXPECT_GE(better_order_without, 2);
    }
  }
}

}  // namespace

namespace {

// Γ of the grasps found in 10 plans with `o` (under R alone Γ is the heuristic's score of the planned
// contacts), ascending.
std::vector<double> sortedGammaOfPlans(const ObjectModel& object, const Hfts& hfts, const PlannerOptions& o,
                                       Rng& rng) {
  std::vector<double> gamma;
  for (int i = 0; i < 10; ++i)
    if (const auto r = fx().planner.plan(object, hfts, o, rng); r.found()) gamma.push_back(r.reachability);
  std::sort(gamma.begin(), gamma.end());
  return gamma;
}

TEST(Planner, LeafCandidatesBelowTheGammaFloorAreNeverTurnedIntoHands) {
  // Oracle: the found grasps' own Γ (under R alone Γ is the heuristic's score of the planned contacts, which
  // the assignment test above checks against the heuristic). The floor is the median Γ of grasps planned
  // without it, so some of those lie below it and the check can fail.
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.search.objective = PlannerObjective::ReachabilityOnly;
  Rng rng(11);
  const auto free_gamma = sortedGammaOfPlans(object, hfts, o, rng);
  ASSERT_GE(free_gamma.size(), 8u);
  const double floor = free_gamma[free_gamma.size() / 2];
  ASSERT_LT(free_gamma.front(), floor);
  o.search.min_candidate_gamma = floor;
  int found = 0;
  for (int i = 0; i < 10; ++i) {
    const auto r = fx().planner.plan(object, hfts, o, rng);
    if (!r.found()) continue;
    ++found;
    EXPECT_GE(r.reachability, floor) << "plan " << i;
  }
  EXPECT_GE(found, 8);

  // Nothing reaches an infinite floor: the plan ends after max_restarts_below_min_gamma restarts, having
  // turned no candidate into a hand.
  o.search.min_candidate_gamma = std::numeric_limits<double>::infinity();
  o.termination.max_restarts_below_min_gamma = 3;
  const auto none = fx().planner.plan(object, hfts, o, rng);
  EXPECT_EQ(none.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(none.stats.restarts, 3);
  EXPECT_EQ(none.stats.restarts_below_min_gamma, 3);
  EXPECT_EQ(none.stats.post_optimization_time_s, 0.0);
  for (const int n : none.stats.validation_failures) EXPECT_EQ(n, 0);

  o.search.min_candidate_gamma = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
  o.search.min_candidate_gamma = 0.0;
  o.termination.max_restarts_below_min_gamma = -1;
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
}

TEST(Planner, RestartsHopelessAboveTheLeavesAreAbandonedAndNoOthers) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  ASSERT_GE(hfts.numLevels(), 3);
  PlannerOptions o = testOptions();
  o.search.objective = PlannerObjective::ReachabilityOnly;

  // A floor no tuple is below: abandonment never triggers, so every plan is the one planned without it
  // (same seed, same draws).
  o.search.min_candidate_gamma = std::numeric_limits<double>::lowest();
  for (int i = 0; i < 3; ++i) {
    Rng a(40 + i), b(40 + i);
    auto without = o;
    const auto r0 = fx().planner.plan(object, hfts, without, a);
    o.search.abandon_below_min_gamma_margin = 0.0;
    const auto r1 = fx().planner.plan(object, hfts, o, b);
    o.search.abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
    ASSERT_TRUE(r0.found() && r1.found()) << i;
    EXPECT_EQ(r1.stats.restarts_abandoned, 0) << i;
    EXPECT_EQ(r1.stats.restarts, r0.stats.restarts) << i;
    EXPECT_TRUE(r1.q.isApprox(r0.q)) << i;
    EXPECT_TRUE(r1.X_OH.isApprox(r0.X_OH)) << i;
  }

  // An infinite floor: every restart is abandoned right after level 1, before any leaf is evaluated. Oracle:
  // the count of heuristic queries a restart can make on levels 0 and 1 (the starting tuple and at most
  // iterations_per_level proposals per level, then the f! − 1 other assignments of level 1's incumbent);
  // descending to the leaves (no margin) takes more.
  o.search.min_candidate_gamma = std::numeric_limits<double>::infinity();
  o.termination.max_restarts_below_min_gamma = 3;
  o.search.abandon_below_min_gamma_margin = 0.0;
  Rng rng(7);
  const auto cut = fx().planner.plan(object, hfts, o, rng);
  EXPECT_EQ(cut.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(cut.stats.restarts, 3);
  EXPECT_EQ(cut.stats.restarts_below_min_gamma, 3);
  EXPECT_EQ(cut.stats.restarts_abandoned, 3);
  const long per_restart =
      2 * (o.search.iterations_per_level + 1) + 5;  // 3 fingertips: 3! − 1 other assignments
  EXPECT_LE(cut.stats.heuristic_evaluations, 3 * per_restart);
  o.search.abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
  Rng rng2(7);
  const auto full = fx().planner.plan(object, hfts, o, rng2);
  EXPECT_EQ(full.stats.restarts, 3);
  EXPECT_EQ(full.stats.restarts_abandoned, 0);
  EXPECT_GT(full.stats.heuristic_evaluations, 3 * per_restart);

  // A floor some grasps are below (the median Γ of grasps planned without one): some restarts are
  // abandoned, and every grasp found still reaches the floor. The kd-tree scores the node means above the
  // leaves far below the leaves (its Γ = −code distance is ~−0.04 at the leaves here): with margins of
  // 0.04 or less every restart is abandoned (measured), hence 0.08 (R*'s log-density is on one scale at all
  // levels, and R* uses 0).
  o.search.min_candidate_gamma = std::numeric_limits<double>::lowest();
  o.termination.max_restarts_below_min_gamma = 0;
  Rng rng3(11);
  const auto free_gamma = sortedGammaOfPlans(object, hfts, o, rng3);
  ASSERT_GE(free_gamma.size(), 8u);
  o.search.min_candidate_gamma = free_gamma[free_gamma.size() / 2];
  o.search.abandon_below_min_gamma_margin = 0.08;
  int found = 0, abandoned = 0;
  for (int i = 0; i < 10; ++i) {
    const auto r = fx().planner.plan(object, hfts, o, rng3);
    abandoned += r.stats.restarts_abandoned;
    EXPECT_LE(r.stats.restarts_abandoned, r.stats.restarts_below_min_gamma) << i;
    if (!r.found()) continue;
    ++found;
    EXPECT_GE(r.reachability, o.search.min_candidate_gamma) << i;
  }
  EXPECT_GE(found, 8);
  EXPECT_GT(abandoned, 0);

  o.search.abandon_below_min_gamma_margin = -1.0;
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
  o.search.abandon_below_min_gamma_margin = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
}

// The worst angle (rad) between a pad normal of Θ = the heuristic's configuration for `contacts` (in this
// order) and its contact's inward normal, with the hand at the closed-form pose on the contacts.
double worstPadAngleOfHeuristicHand(const std::vector<Contact>& contacts, const ObjectModel& object) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : contacts) centroid += c.p / static_cast<double>(contacts.size());
  const auto est = fx().heuristic->evaluate(computeGraspCode(contacts, fx().heuristic->codeOptions()),
                                            (centroid - object.centerOfMass()).norm());
  kinematics::HandData data(fx().hand);
  const auto tips_H = kinematics::fingertipContacts(fx().hand, est.q, data);
  const Pose X_OH = fitHandPose(tips_H, contacts, LeastSquaresOptions{}.normal_weight);
  double worst = 0.0;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector3d pad = X_OH.linear() * tips_H[i].n;
    worst = std::max(worst, std::acos(std::clamp(-pad.dot(contacts[i].n), -1.0, 1.0)));
  }
  return worst;
}

TEST(Planner, PadNormalScreenTurnsOnlyHandsFacingTheirContactsIntoGrasps) {
  // Oracle: FK of the heuristic's Θ for each found grasp's contacts, the closed-form pose and the pad
  // angles, written out here. Without the screen, some found grasps came from a Θ facing a pad further
  // away than the tolerance (the post-optimization rotated it in), so the check can fail.
  for (const auto objective :
       {PlannerObjective::ReachabilityOnly, PlannerObjective::QualityAndReachability}) {
    for (const char* name : {"box", "key"}) {
      const auto object = fx().catalog.loadObject(name);
      const Hfts hfts = Hfts::build(object);
      PlannerOptions o = testOptions();
      o.search.objective = objective;
      const double tolerance = o.validation.max_normal_angle;
      int found = 0, rejected = 0, wide_without = 0;
      for (const bool screen : {true, false}) {
        o.search.screen_pad_normals = screen;
        Rng rng(3);
        for (int i = 0; i < 10; ++i) {
          const auto r = fx().planner.plan(object, hfts, o, rng);
          EXPECT_LE(r.stats.screen_rejections, r.stats.screened);
          if (!screen) {
            EXPECT_EQ(r.stats.screened, 0);
          }
          rejected += r.stats.screen_rejections;
          if (!r.found()) continue;
          const double worst = worstPadAngleOfHeuristicHand(r.contacts, object);
          if (screen) {
            ++found;
            EXPECT_LE(worst, tolerance + 1e-9) << name << " plan " << i << " " << toString(objective);
          } else {
            wide_without += worst > tolerance;
          }
        }
      }
      EXPECT_GE(found, 8) << name << " " << toString(objective);
      EXPECT_GT(rejected, 0) << name << " " << toString(objective);
      std::printf("%s, %s: %d of 10 grasps planned without the screen came from a Θ beyond it\n", name,
                  toString(objective), wide_without);
      EXPECT_GE(wide_without, 1) << name << " " << toString(objective);
    }
  }
  // With no tolerance no hand passes: the plan turns no candidate into a hand.
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.search.screen_pad_normals = true;
  o.validation.max_normal_angle = 0.0;
  o.termination.max_restarts = 5;
  Rng rng(4);
  const auto none = fx().planner.plan(object, hfts, o, rng);
  EXPECT_FALSE(none.found());
  EXPECT_EQ(none.stats.post_optimization_time_s, 0.0);
  for (const int n : none.stats.validation_failures) EXPECT_EQ(n, 0);
  EXPECT_GT(none.stats.screen_rejections, 0);
}

TEST(RestartMemory, KeepsTheNewestTuplesPerObjectAndObjective) {
  EXPECT_THROW(RestartMemory(0), InvalidArgument);
  RestartMemory m(2);
  Rng rng(1);
  EXPECT_FALSE(m.draw(7, PlannerObjective::ReachabilityOnly, rng).has_value());
  m.recordSuccess(7, PlannerObjective::ReachabilityOnly, {1, 2, 3});
  m.recordSuccess(7, PlannerObjective::ReachabilityOnly, {4, 5, 6});
  m.recordSuccess(7, PlannerObjective::ReachabilityOnly, {7, 8, 9});  // replaces the oldest
  EXPECT_EQ(m.size(7, PlannerObjective::ReachabilityOnly), 2u);
  EXPECT_EQ(m.size(7, PlannerObjective::QualityAndReachability), 0u);
  EXPECT_EQ(m.size(8, PlannerObjective::ReachabilityOnly), 0u);
  int seen_new = 0, seen_kept = 0;
  for (int i = 0; i < 50; ++i) {
    const auto t = m.draw(7, PlannerObjective::ReachabilityOnly, rng);
    ASSERT_TRUE(t.has_value());
    EXPECT_NE(*t, (std::vector<int>{1, 2, 3}));
    seen_new += *t == std::vector<int>{7, 8, 9};
    seen_kept += *t == std::vector<int>{4, 5, 6};
  }
  EXPECT_GT(seen_new, 0);
  EXPECT_GT(seen_kept, 0);
}

TEST(Planner, RestartMemoryStartsRestartsWhereEarlierPlansSucceeded) {
  // Oracles: with probability 0 the memory only records, so the plans equal those without it; with
  // probability 1 restarts start where earlier plans' grasps came from, so fewer are needed (the box with the
  // kd-tree restarts ~8 times per plan without: bench_planner).
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  const int n = 12;
  const auto top = hfts.level(0);
  auto run = [&](RestartMemory* memory, double p, std::vector<PlanResult>& out) {
    o.search.restart_memory_probability = p;
    Rng rng(21);
    int restarts = 0;
    for (int i = 0; i < n; ++i) {
      out.push_back(fx().planner.plan(object, hfts, o, rng, memory));
      restarts += out.back().stats.restarts;
    }
    return restarts;
  };
  std::vector<PlanResult> without, recording, remembering;
  const int restarts_without = run(nullptr, 0.5, without);
  RestartMemory recorder;
  run(&recorder, 0.0, recording);
  int found = 0;
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(without[i].status, recording[i].status) << i;
    EXPECT_EQ(without[i].q, recording[i].q) << i;
    EXPECT_EQ(without[i].stats.restarts, recording[i].stats.restarts) << i;
    found += without[i].found();
  }
  ASSERT_GE(found, n - 1);
  EXPECT_EQ(recorder.size(object.contentHash(), o.search.objective), static_cast<std::size_t>(found));
  Rng draw_rng(3);
  const auto recorded = recorder.draw(object.contentHash(), o.search.objective, draw_rng);
  ASSERT_TRUE(recorded.has_value());
  for (const int node : *recorded) EXPECT_NE(std::find(top.begin(), top.end(), node), top.end());
  RestartMemory memory;
  const int restarts_with = run(&memory, 1.0, remembering);
  std::printf("restarts over %d plans of the box: %d without a memory, %d with one\n", n, restarts_without,
              restarts_with);
  EXPECT_LT(restarts_with, restarts_without);
  o.search.restart_memory_probability = 1.5;
  Rng rng(1);
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng, &memory), InvalidArgument);
}

// skip_code_match_below: a candidate whose heuristic hand already lies within the threshold of its contacts
// goes to the refinement as it is (its fit error is then the heuristic's own, exactly); every other one is
// code-matched first (its fit error differs). Seeded plans on the box with the kd-tree heuristic, whose
// hands are off by millimetres to centimetres; the grasps stay valid under the independent re-validation.
TEST(Planner, CodeMatchIsSkippedExactlyForHandsAlreadyNearTheirContacts) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  ValidationOptions v = testOptions().validation;
  v.quality.torque_scale = 1.0 / object.maxRadius();
  int skipped = 0, matched = 0;
  for (const double threshold : {0.0, 0.004, 1.0}) {
    PlannerOptions o = testOptions();
    o.post_optimization.skip_code_match_below = threshold;
    Rng rng(5);
    for (int i = 0; i < 6; ++i) {
      const auto r = fx().planner.plan(object, hfts, o, rng);
      ASSERT_TRUE(r.found());
      EXPECT_TRUE(
          fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v, nullptr, true).valid());
      // Every validated hand was refined once: the failed ones and the grasp. All are code-matched at
      // threshold 0, none at 1 m.
      long failed = 0;
      for (const int n : r.stats.validation_failures) failed += n;
      EXPECT_EQ(r.stats.refinements, failed + 1) << threshold << " " << i;
      if (threshold == 0.0) {
        EXPECT_EQ(r.stats.code_matches, r.stats.refinements) << i;
      }
      if (threshold == 1.0) {
        EXPECT_EQ(r.stats.code_matches, 0) << i;
      }
      EXPECT_LE(r.stats.code_matches, r.stats.refinements);
      if (r.epsilon_heuristic < threshold) {
        EXPECT_EQ(r.epsilon_fit, r.epsilon_heuristic) << threshold << " " << i;
        ++skipped;
      } else {
        EXPECT_NE(r.epsilon_fit, r.epsilon_heuristic) << threshold << " " << i;
        ++matched;
      }
    }
  }
  EXPECT_GE(skipped, 6);  // all of the threshold-1 m plans
  EXPECT_GE(matched, 6);  // all of the threshold-0 plans
  PlannerOptions bad = testOptions();
  bad.post_optimization.skip_code_match_below = -1e-3;
  Rng rng(1);
  EXPECT_THROW(fx().planner.plan(object, hfts, bad, rng), InvalidArgument);
}

}  // namespace
