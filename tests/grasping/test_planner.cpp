// The planner end to end on box, ball and rivella with the kd-tree heuristic (small, for test speed), and the
// validator on hands placed by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/kdtree_heuristic.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;

struct Fixture {
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  kinematics::SelfCollisionChecker checker{hand};
  std::shared_ptr<const learning::KdTreeHeuristic> heuristic =
      learning::KdTreeHeuristic::build(hand, checker, learning::KdTreeHeuristicOptions{20000, 1, 10.0});
  GraspPlanner planner{hand, checker, *heuristic};
  ObjectCatalog catalog = ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json");
};

const Fixture& fx() {
  static const Fixture f;
  return f;
}

// A seeded random hand: q uniform within the joint limits, X_OH a uniform rotation and a position uniform in
// the cube of half-side `half` (m) around `center` (object frame).
std::pair<Eigen::VectorXd, Pose> randomHand(Rng& rng, const Eigen::Vector3d& center, double half) {
  Eigen::VectorXd q(fx().hand.numActuated());
  for (Eigen::Index j = 0; j < q.size(); ++j)
    q[j] = rng.uniform(fx().hand.lowerLimits()[j], fx().hand.upperLimits()[j]);
  Pose X_OH = Pose::Identity();
  X_OH.linear() = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal())
                      .normalized()
                      .toRotationMatrix();
  for (int k = 0; k < 3; ++k) X_OH.translation()[k] = center[k] + rng.uniform(-half, half);
  return {q, X_OH};
}

PlannerOptions testOptions() {
  PlannerOptions o;
  o.time_limit = 30.0;  // generous: sanitizer builds are slow; the restart limit ends hopeless searches
  o.max_restarts = 200;
  return o;
}

class PlannerOnObject : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerOnObject, FoundGraspsPassTheValidatorIndependentlyAndHaveSmallError) {
  const auto object = fx().catalog.loadObject(GetParam());
  const Hfts hfts = Hfts::build(object);
  const PlannerOptions o = testOptions();
  Rng rng(7);
  int found = 0;
  for (int i = 0; i < 4; ++i) {
    const auto r = fx().planner.plan(object, hfts, o, rng);
    if (!r.found()) continue;
    ++found;
    EXPECT_LE(r.epsilon, o.validation.max_position_error);
    EXPECT_GT(r.q1, 0.0);
    // Re-validate from scratch, every check, with the options the planner used.
    ValidationOptions v = o.validation;
    v.quality.torque_scale = 1.0 / object.maxRadius();
    const auto check = fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v, true);
    EXPECT_TRUE(check.valid()) << toString(check.failure);
    EXPECT_NEAR(check.epsilon, r.epsilon, 1e-12);
    // A Q1 floor just above the grasp's Q1 rejects it as too weak, just below it keeps it.
    v.min_q1 = check.quality.q1 * (1 + 1e-9);
    EXPECT_EQ(fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v).failure,
              ValidationFailure::LowQuality);
    v.min_q1 = check.quality.q1 * (1 - 1e-9);
    EXPECT_TRUE(fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v).valid());
    // Farther floors, which the validator may decide from Q1's upper bounds without a hull: the verdict is
    // the exact Q1's (from the all-checks validation above, which always builds the hull).
    for (const double scale : {0.3, 0.9, 1.1, 1.5, 3.0, 10.0}) {
      v.min_q1 = check.quality.q1 * scale;
      const auto fast = fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v);
      EXPECT_EQ(fast.failure, scale < 1 ? ValidationFailure::None : ValidationFailure::LowQuality) << scale;
      if (scale < 1) {
        EXPECT_DOUBLE_EQ(fast.quality.q1, check.quality.q1);
      }
    }
    // Contacts are surface samples, in fingertip order; the hand's fingertips sit on them.
    for (std::size_t k = 0; k < r.contacts.size(); ++k) {
      EXPECT_LE((r.fingertips_achieved[k].p - r.contacts[k].p).norm(), r.epsilon + 1e-12);
      EXPECT_NEAR(r.contacts[k].n.norm(), 1.0, 1e-12);
    }
    kinematics::HandData d(fx().hand);
    kinematics::forwardKinematics(fx().hand, r.q, d);
    EXPECT_FALSE(fx().checker.inCollision(d));
    EXPECT_NO_THROW(fx().hand.checkConfiguration(r.q));
  }
  EXPECT_GE(found, 3) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(PaperObjects, PlannerOnObject, ::testing::Values("box", "ball", "rivella"));

TEST(Planner, SameSeedSameGrasp) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.time_limit =
      1e6;  // only the restart limit may end a search, so wall-clock time cannot change the outcome
  Rng a(11), b(11);
  const auto ra = fx().planner.plan(object, hfts, o, a), rb = fx().planner.plan(object, hfts, o, b);
  ASSERT_EQ(ra.status, rb.status);
  ASSERT_TRUE(ra.found());
  EXPECT_EQ(ra.q, rb.q);
  EXPECT_EQ(ra.X_OH.matrix(), rb.X_OH.matrix());
  for (std::size_t k = 0; k < ra.contacts.size(); ++k) EXPECT_EQ(ra.contacts[k].p, rb.contacts[k].p);
}

TEST(Planner, ObjectFarTooLargeForTheHandGivesNoValidGrasp) {
  // A 1.2 m cube: no fingertip grasp of the SDH spans it. An expected outcome: a status, not an exception.
  const auto big = ObjectModel::fromMesh("crate", makeBox(Eigen::Vector3d(1.2, 1.2, 1.2)));
  PlannerOptions o = testOptions();
  o.max_restarts = 10;
  Rng rng(1);
  const auto r = fx().planner.plan(big, Hfts::build(big), o, rng);
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(r.stats.restarts, 10);
}

TEST(Planner, TimeLimitIsAStatus) {
  const auto big = ObjectModel::fromMesh("crate", makeBox(Eigen::Vector3d(1.2, 1.2, 1.2)));
  PlannerOptions o;
  o.time_limit = 0.05;
  Rng rng(1);
  const auto r = fx().planner.plan(big, Hfts::build(big), o, rng);
  EXPECT_EQ(r.status, PlanStatus::TimeLimitReached);
}

TEST(Planner, BadOptionsAreRefused) {
  const auto object = fx().catalog.loadObject("ball");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o;
  o.iterations_per_level = 0;
  Rng rng(1);
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
}

TEST(Validator, HandInsideTheObjectPenetrates) {
  // The open hand with its palm at the centre of a 10 cm box: links are inside the box.
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  const auto depth =
      fx().planner.validator().linkPenetrations(box, fx().hand.openConfiguration(), Pose::Identity());
  EXPECT_GT(depth[fx().hand.linkIndex("sdh_palm_link")], 0.01);
  Pose far = Pose::Identity();
  far.translation() << 1.0, 0, 0;
  for (double d : fx().planner.validator().linkPenetrations(box, fx().hand.openConfiguration(), far))
    EXPECT_EQ(d, 0.0);
}

// validate() stops at the first link over its allowance (pad links last): the verdict must be the one of
// every link's depth (linkPenetrations, and validate with all_checks), and what it reports a depth of a link
// over the allowance. Seeded hands around a box, each with its own fingertips as the contacts (ε = 0, normals
// aligned), so that the penetration check decides.
TEST(Validator, StoppingAtTheFirstPenetratingLinkKeepsTheVerdict) {
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.06, 0.04)));
  const auto& v = fx().planner.validator();
  const ValidationOptions o;
  Rng rng(17);
  int penetrating = 0, clear = 0, stopped_early = 0, by_bound = 0;
  for (int n = 0; n < 600; ++n) {
    const auto [q, X_OH] = randomHand(rng, Eigen::Vector3d::Zero(), 0.12);
    kinematics::HandData data(fx().hand);
    std::vector<Contact> contacts;
    for (const auto& t : kinematics::fingertipContacts(fx().hand, q, data))
      contacts.push_back(Contact{X_OH * t.p, -(X_OH.linear() * t.n)});
    const auto fast = v.validate(box, q, X_OH, contacts, o);
    if (fast.failure == ValidationFailure::SelfCollision) continue;
    const auto all = v.validate(box, q, X_OH, contacts, o, true);
    const auto depth = v.linkPenetrations(box, q, X_OH);
    bool over = false;
    for (std::size_t l = 0; l < depth.size(); ++l) {
      const bool tip = std::find(v.fingertipLinks().begin(), v.fingertipLinks().end(), static_cast<int>(l)) !=
                       v.fingertipLinks().end();
      over = over || depth[l] > (tip ? o.fingertip_link_penetration : o.other_link_penetration);
    }
    EXPECT_EQ(fast.failure == ValidationFailure::ObjectPenetration, over) << n;
    EXPECT_EQ(all.failure, fast.failure) << n;
    EXPECT_EQ(all.max_penetration, *std::max_element(depth.begin(), depth.end())) << n;
    if (over) {
      ++penetrating;
      // FCL's depth of the link it stopped at, or the samples' lower bound on it.
      EXPECT_LE(fast.max_penetration, depth[fx().hand.linkIndex(fast.deepest_link)] + 1e-9) << n;
      EXPECT_GT(fast.max_penetration, o.other_link_penetration) << n;
      EXPECT_LE(fast.max_penetration, all.max_penetration + 1e-9) << n;
      stopped_early += fast.max_penetration < all.max_penetration;
      by_bound += fast.max_penetration < depth[fx().hand.linkIndex(fast.deepest_link)];
    } else {
      ++clear;
      EXPECT_EQ(fast.max_penetration, all.max_penetration) << n;
    }
  }
  std::printf("penetrating %d (stopped before the deepest link %d, by the samples' bound %d), clear %d\n",
              penetrating, stopped_early, by_bound, clear);
  EXPECT_GT(penetrating, 20);
  EXPECT_GT(stopped_early, 0);           // the early stop happened
  EXPECT_GT(by_bound, penetrating / 2);  // mostly without FCL's contacts
  EXPECT_GT(clear, 20);
}

// The surface samples' bound (linkSampleDepths) against FCL's penetration depth (linkPenetrations), an
// independent computation: never deeper (a sample inside a link at depth d means a translation shorter than
// d cannot separate them), and close to it for a link deep in the object. Seeded hands around a box and
// rivella (a scanned mesh), with the links' primitive shapes.
TEST(Validator, SampleDepthBoundNeverExceedsFclDepth) {
  const auto& v = fx().planner.validator();
  const std::vector<ObjectModel> objects{
      ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.06, 0.04))),
      fx().catalog.loadObject("rivella")};
  Rng rng(23);
  for (const auto& object : objects) {
    int links_inside = 0, bounded = 0, tight = 0;
    for (int n = 0; n < 300; ++n) {
      const auto [q, X_OH] = randomHand(rng, object.centerOfMass(), 0.1);
      const auto bound = v.linkSampleDepths(object, q, X_OH);
      const auto depth = v.linkPenetrations(object, q, X_OH);
      ASSERT_EQ(bound.size(), depth.size());
      for (std::size_t l = 0; l < depth.size(); ++l) {
        EXPECT_GE(bound[l], 0.0);
        EXPECT_LE(bound[l], depth[l] + 1e-9) << object.name() << " hand " << n << " link " << l;
        if (depth[l] > 0.005) {
          ++links_inside;
          bounded += bound[l] > 0.0;
          tight += bound[l] > 0.5 * depth[l];
        }
      }
    }
    std::printf("%s: links over 5 mm deep %d, with a bound > 0 %d, within half of FCL's depth %d\n",
                object.name().c_str(), links_inside, bounded, tight);
    EXPECT_GT(links_inside, 50) << object.name();
    EXPECT_GT(bounded, links_inside * 3 / 4) << object.name();
  }
  // No mesh (a cloud's points): no bound.
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  const auto cloud = ObjectModel::fromCloud("cloud", box.surfacePoints(), box.surfaceNormals());
  for (const double b : v.linkSampleDepths(cloud, fx().hand.openConfiguration(), Pose::Identity()))
    EXPECT_EQ(b, 0.0);
}

TEST(Validator, FarContactsFailOnPositionError) {
  const auto box = ObjectModel::fromMesh("box", makeBox(Eigen::Vector3d(0.05, 0.05, 0.05)));
  Pose far = Pose::Identity();
  far.translation() << 0.5, 0, 0;
  const std::vector<Contact> contacts = {
      {{0.025, 0, 0}, {1, 0, 0}}, {{-0.025, 0, 0}, {-1, 0, 0}}, {{0, 0.025, 0}, {0, 1, 0}}};
  const auto v =
      fx().planner.validator().validate(box, fx().hand.openConfiguration(), far, contacts, {}, true);
  EXPECT_EQ(v.failure, ValidationFailure::PositionError);
  EXPECT_GT(v.epsilon, 0.4);
}

}  // namespace

namespace {

TEST(Planner, ConcurrentPlansEqualSequentialOnes) {
  // plan() and computeQ1 (reentrant qhull) are const / thread-safe: two threads planning with their own seeds
  // get exactly what the same seeds give one after the other.
  const auto object = fx().catalog.loadObject("ball");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.time_limit = 1e6;
  auto run = [&](std::uint64_t seed) {
    Rng rng(seed);
    return fx().planner.plan(object, hfts, o, rng);
  };
  const auto s1 = run(21), s2 = run(22);
  PlanResult c1, c2;
  std::thread t1([&] { c1 = run(21); }), t2([&] { c2 = run(22); });
  t1.join();
  t2.join();
  ASSERT_TRUE(s1.found() && s2.found() && c1.found() && c2.found());
  EXPECT_EQ(c1.q, s1.q);
  EXPECT_EQ(c2.q, s2.q);
  EXPECT_EQ(c1.q1, s1.q1);
  EXPECT_EQ(c2.X_OH.matrix(), s2.X_OH.matrix());
}

}  // namespace

namespace {

TEST(Planner, TighterQ1BoundsNeverChangeTheGrasp) {
  // The pool and ray bounds only skip qhull calls whose Q1 could not win: with them off (axis bounds only)
  // the same seed must give the same grasp, with more qhull calls.
  for (const char* name : {"box", "rivella"}) {
    const auto object = fx().catalog.loadObject(name);
    const Hfts hfts = Hfts::build(object);
    PlannerOptions tight = testOptions();
    tight.time_limit = 1e6;  // only the restart limit may end a search
    PlannerOptions loose = tight;
    loose.q1_bound_pool = 0;
    loose.q1_bound_ray = false;
    for (std::uint64_t seed : {3, 4}) {
      Rng a(seed), b(seed);
      const auto rt = fx().planner.plan(object, hfts, tight, a),
                 rl = fx().planner.plan(object, hfts, loose, b);
      ASSERT_EQ(rt.status, rl.status) << name;
      ASSERT_TRUE(rt.found()) << name;
      EXPECT_EQ(rt.q, rl.q) << name;
      EXPECT_EQ(rt.X_OH.matrix(), rl.X_OH.matrix()) << name;
      EXPECT_EQ(rt.stats.restarts, rl.stats.restarts) << name;
      EXPECT_LT(rt.stats.q1_evaluations, rl.stats.q1_evaluations) << name;
      EXPECT_GT(rt.stats.q1_bound_rays, 0) << name;
    }
  }
}

}  // namespace

namespace {

// The heuristic's score of `contacts` in the order given (the centroid distance does not depend on it).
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
        o.objective = objective;
        o.candidate_assignments = assign;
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
  o.objective = PlannerObjective::ReachabilityOnly;
  Rng rng(11);
  const auto free_gamma = sortedGammaOfPlans(object, hfts, o, rng);
  ASSERT_GE(free_gamma.size(), 8u);
  const double floor = free_gamma[free_gamma.size() / 2];
  ASSERT_LT(free_gamma.front(), floor);
  o.min_candidate_gamma = floor;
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
  o.min_candidate_gamma = std::numeric_limits<double>::infinity();
  o.max_restarts_below_min_gamma = 3;
  const auto none = fx().planner.plan(object, hfts, o, rng);
  EXPECT_EQ(none.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(none.stats.restarts, 3);
  EXPECT_EQ(none.stats.restarts_below_min_gamma, 3);
  EXPECT_EQ(none.stats.post_optimization_time_s, 0.0);
  for (const int n : none.stats.validation_failures) EXPECT_EQ(n, 0);

  o.min_candidate_gamma = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
  o.min_candidate_gamma = 0.0;
  o.max_restarts_below_min_gamma = -1;
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
}

TEST(Planner, RestartsHopelessAboveTheLeavesAreAbandonedAndNoOthers) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  ASSERT_GE(hfts.numLevels(), 3);
  PlannerOptions o = testOptions();
  o.objective = PlannerObjective::ReachabilityOnly;

  // A floor no tuple is below: abandonment never triggers, so every plan is the one planned without it
  // (same seed, same draws).
  o.min_candidate_gamma = std::numeric_limits<double>::lowest();
  for (int i = 0; i < 3; ++i) {
    Rng a(40 + i), b(40 + i);
    auto without = o;
    const auto r0 = fx().planner.plan(object, hfts, without, a);
    o.abandon_below_min_gamma_margin = 0.0;
    const auto r1 = fx().planner.plan(object, hfts, o, b);
    o.abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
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
  o.min_candidate_gamma = std::numeric_limits<double>::infinity();
  o.max_restarts_below_min_gamma = 3;
  o.abandon_below_min_gamma_margin = 0.0;
  Rng rng(7);
  const auto cut = fx().planner.plan(object, hfts, o, rng);
  EXPECT_EQ(cut.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(cut.stats.restarts, 3);
  EXPECT_EQ(cut.stats.restarts_below_min_gamma, 3);
  EXPECT_EQ(cut.stats.restarts_abandoned, 3);
  const long per_restart = 2 * (o.iterations_per_level + 1) + 5;  // 3 fingertips: 3! − 1 other assignments
  EXPECT_LE(cut.stats.heuristic_evaluations, 3 * per_restart);
  o.abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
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
  o.min_candidate_gamma = std::numeric_limits<double>::lowest();
  o.max_restarts_below_min_gamma = 0;
  Rng rng3(11);
  const auto free_gamma = sortedGammaOfPlans(object, hfts, o, rng3);
  ASSERT_GE(free_gamma.size(), 8u);
  o.min_candidate_gamma = free_gamma[free_gamma.size() / 2];
  o.abandon_below_min_gamma_margin = 0.08;
  int found = 0, abandoned = 0;
  for (int i = 0; i < 10; ++i) {
    const auto r = fx().planner.plan(object, hfts, o, rng3);
    abandoned += r.stats.restarts_abandoned;
    EXPECT_LE(r.stats.restarts_abandoned, r.stats.restarts_below_min_gamma) << i;
    if (!r.found()) continue;
    ++found;
    EXPECT_GE(r.reachability, o.min_candidate_gamma) << i;
  }
  EXPECT_GE(found, 8);
  EXPECT_GT(abandoned, 0);

  o.abandon_below_min_gamma_margin = -1.0;
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng), InvalidArgument);
  o.abandon_below_min_gamma_margin = std::numeric_limits<double>::quiet_NaN();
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
      o.objective = objective;
      const double tolerance = o.validation.max_normal_angle;
      int found = 0, rejected = 0, wide_without = 0;
      for (const bool screen : {true, false}) {
        o.screen_pad_normals = screen;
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
  o.screen_pad_normals = true;
  o.validation.max_normal_angle = 0.0;
  o.max_restarts = 5;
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
    o.restart_memory_probability = p;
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
  EXPECT_EQ(recorder.size(object.contentHash(), o.objective), static_cast<std::size_t>(found));
  Rng draw_rng(3);
  const auto recorded = recorder.draw(object.contentHash(), o.objective, draw_rng);
  ASSERT_TRUE(recorded.has_value());
  for (const int node : *recorded) EXPECT_NE(std::find(top.begin(), top.end(), node), top.end());
  RestartMemory memory;
  const int restarts_with = run(&memory, 1.0, remembering);
  std::printf("restarts over %d plans of the box: %d without a memory, %d with one\n", n, restarts_without,
              restarts_with);
  EXPECT_LT(restarts_with, restarts_without);
  o.restart_memory_probability = 1.5;
  Rng rng(1);
  EXPECT_THROW(fx().planner.plan(object, hfts, o, rng, &memory), InvalidArgument);
}

}  // namespace
