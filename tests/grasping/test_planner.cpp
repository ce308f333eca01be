// The planner end to end on box, ball and rivella with the kd-tree heuristic (small, for test speed).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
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
    const auto check = fx().planner.validator().validate(object, r.q, r.X_OH, r.contacts, v, nullptr, true);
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

// The exact penetration depth of two solid boxes (half extents ha at X_OA, hb axis-aligned at the object
// frame's origin) (convexPenetrationIntoBox: 15 axes); ≤ 0 if they are apart.
double boxBoxDepth(const Eigen::Vector3d& ha, const Pose& X_OA, const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d R = X_OA.linear();
  std::vector<Eigen::Vector3d> corners;
  for (int c = 0; c < 8; ++c)
    corners.push_back(
        X_OA * Eigen::Vector3d(c & 1 ? ha.x() : -ha.x(), c & 2 ? ha.y() : -ha.y(), c & 4 ? ha.z() : -ha.z()));
  const std::vector<Eigen::Vector3d> axes_A{R.col(0), R.col(1), R.col(2)};
  return convexPenetrationIntoBox(hb, corners, axes_A, axes_A);
}

// The box is a solid 5 x 7 x 10 cm box: every link box of every grasp found on it must lie within its
// allowance of it by the exact solid depth above, an oracle independent of FCL and of the validator's eroded
// shapes. (FCL's triangle contacts overstate some of these: counted.)
TEST(Planner, GraspsOnTheBoxPenetrateItByNoMoreThanTheAllowancesByTheExactBoxDepth) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  const PlannerOptions o = testOptions();
  const auto& v = fx().planner.validator();
  Rng rng(13);
  int found = 0, touching = 0, fcl_over = 0;
  for (int i = 0; i < 16; ++i) {
    const auto r = fx().planner.plan(object, hfts, o, rng);
    if (!r.found()) continue;
    ++found;
    kinematics::HandData fk(fx().hand);
    kinematics::forwardKinematics(fx().hand, r.q, fk);
    const auto fcl_depth = v.linkPenetrations(object, r.q, r.X_OH);
    for (std::size_t l = 0; l < fx().hand.links().size(); ++l) {
      const bool tip = std::find(v.fingertipLinks().begin(), v.fingertipLinks().end(), static_cast<int>(l)) !=
                       v.fingertipLinks().end();
      const double allowance =
          tip ? o.validation.fingertip_link_penetration : o.validation.other_link_penetration;
      double deepest = 0.0;
      for (const auto& shape : fx().hand.links()[l].collision)
        if (shape.type == kinematics::CollisionShape::Type::Box)
          deepest = std::max(deepest, boxBoxDepth(0.5 * shape.size, r.X_OH * fk.X_HL[l] * shape.X_LS,
                                                  Eigen::Vector3d(0.025, 0.035, 0.05)));
      EXPECT_LE(deepest, allowance + 1e-9) << "plan " << i << " " << fx().hand.links()[l].name;
      touching += deepest > 0.0;
      fcl_over += fcl_depth[l] > allowance;
    }
  }
  std::printf("%d grasps, %d touching link boxes, %d links FCL's contacts put over their allowance\n", found,
              touching, fcl_over);
  EXPECT_GE(found, 12);
  EXPECT_GT(touching, 3 * found);  // the pads at least
}

TEST(Planner, SameSeedSameGrasp) {
  const auto object = fx().catalog.loadObject("box");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.termination.time_limit =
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
  o.termination.max_restarts = 10;
  Rng rng(1);
  const auto r = fx().planner.plan(big, Hfts::build(big), o, rng);
  EXPECT_FALSE(r.found());
  EXPECT_EQ(r.status, PlanStatus::RestartLimitReached);
  EXPECT_EQ(r.stats.restarts, 10);
}

TEST(Planner, TimeLimitIsAStatus) {
  const auto big = ObjectModel::fromMesh("crate", makeBox(Eigen::Vector3d(1.2, 1.2, 1.2)));
  PlannerOptions o;
  o.termination.time_limit = 0.05;
  Rng rng(1);
  const auto r = fx().planner.plan(big, Hfts::build(big), o, rng);
  EXPECT_EQ(r.status, PlanStatus::TimeLimitReached);
}

// Each bad option is refused alone, with one message naming its field, the expected range and the value.
TEST(Planner, EachBadOptionIsRefusedWithItsFieldRangeAndValue) {
  const auto object = fx().catalog.loadObject("ball");
  const Hfts hfts = Hfts::build(object);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::function<void(PlannerOptions&)> set;
    std::string field, value;
  };
  const std::vector<Case> cases = {
      {[](auto& o) { o.search.alpha = -1; }, "search.alpha", "-1"},
      {[&](auto& o) { o.search.alpha = nan; }, "search.alpha", "nan"},
      {[](auto& o) { o.search.iterations_per_level = 0; }, "search.iterations_per_level", "0"},
      {[](auto& o) { o.search.move_probability = 1.5; }, "search.move_probability", "1.5"},
      {[](auto& o) { o.search.leaf_candidates = 0; }, "search.leaf_candidates", "0"},
      {[&](auto& o) { o.search.min_candidate_gamma = nan; }, "search.min_candidate_gamma", "nan"},
      {[](auto& o) { o.search.abandon_below_min_gamma_margin = -0.5; },
       "search.abandon_below_min_gamma_margin", "-0.5"},
      {[](auto& o) { o.search.restart_memory_probability = -0.25; }, "search.restart_memory_probability",
       "-0.25"},
      {[](auto& o) { o.termination.time_limit = -1; }, "termination.time_limit", "-1"},
      {[](auto& o) { o.termination.time_limit = 0; }, "termination.time_limit", "0"},
      {[](auto& o) { o.termination.max_restarts = -3; }, "termination.max_restarts", "-3"},
      {[](auto& o) { o.termination.max_restarts_below_min_gamma = -1; },
       "termination.max_restarts_below_min_gamma", "-1"},
      {[](auto& o) { o.q1_bounds.pool = -2; }, "q1_bounds.pool", "-2"},
      {[](auto& o) { o.post_optimization.skip_code_match_below = -0.01; },
       "post_optimization.skip_code_match_below", "-0.01"},
      {[](auto& o) { o.scene.table_contact_clearance = -0.02; }, "scene.table_contact_clearance", "-0.02"},
  };
  for (const auto& c : cases) {
    PlannerOptions o = testOptions();
    c.set(o);
    Rng rng(1);
    try {
      fx().planner.plan(object, hfts, o, rng);
      ADD_FAILURE() << c.field << " = " << c.value << " was accepted";
    } catch (const InvalidArgument& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("PlannerOptions." + c.field + ": expected ", 0), 0u) << m;
      EXPECT_EQ(m.substr(m.size() - c.value.size() - 4), "got " + c.value) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  // The boundaries of each range are accepted.
  PlannerOptions edge = testOptions();
  edge.search.alpha = 0;
  edge.search.move_probability = 1;
  edge.search.restart_memory_probability = 0;
  edge.search.abandon_below_min_gamma_margin = 0;
  edge.post_optimization.skip_code_match_below = 0;
  edge.scene.table_contact_clearance = 0;
  edge.termination.max_restarts = 1;
  EXPECT_NO_THROW(checkPlannerOptions(edge));
}

TEST(Planner, ConcurrentPlansEqualSequentialOnes) {
  // plan() and computeQ1 (reentrant qhull) are const / thread-safe: two threads planning with their own seeds
  // get exactly what the same seeds give one after the other.
  const auto object = fx().catalog.loadObject("ball");
  const Hfts hfts = Hfts::build(object);
  PlannerOptions o = testOptions();
  o.termination.time_limit = 1e6;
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
  // The pool and ray bounds only skip Q1 evaluations that could not win: with them off (axis bounds only)
  // the same seed must give the same grasp, with more Q1 evaluations.
  for (const char* name : {"box", "rivella"}) {
    const auto object = fx().catalog.loadObject(name);
    const Hfts hfts = Hfts::build(object);
    PlannerOptions tight = testOptions();
    tight.termination.time_limit = 1e6;  // only the restart limit may end a search
    tight.q1_bounds.pool = 256;          // off by default; exact all the same
    PlannerOptions loose = tight;
    loose.q1_bounds.pool = 0;
    loose.q1_bounds.ray = false;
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

}  // namespace
