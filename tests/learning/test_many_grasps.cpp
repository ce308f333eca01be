// planManyGrasps against its oracle: each grasp is the one a single plan with its seed finds (the planner run
// alone, in order), whatever the number of threads; the kept grasps are distinct and ordered.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/learning/many_grasps.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::learning;

struct CacheDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("tipgrasp_many_" + std::to_string(::getpid()));
  ~CacheDir() { std::filesystem::remove_all(path); }
};

struct Fixture {
  CacheDir cache;
  kinematics::HandModel hand =
      kinematics::HandModel::fromUrdfFile(std::string(TIPGRASP_DATA_DIR) + "/hands/sdh/sdh.urdf");
  PlanningSession session{hand, cache.path, HeuristicChoice{"kdtree", {}, {20000, 1, 10.0}}};
  grasping::ObjectModel box =
      grasping::ObjectCatalog::load(std::string(TIPGRASP_DATA_DIR) + "/objects/catalog.json")
          .loadObject("box");
  grasping::Hfts hfts = session.hfts(box);
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

grasping::PlannerOptions options() {
  grasping::PlannerOptions o;
  o.search.alpha = defaultAlpha("kdtree");
  o.termination.time_limit = 30;  // never the limit: plans end by their restart limit or a grasp
  return o;
}

TEST(ManyGrasps, SeedsStartWithTheRequestsAndAreReproducible) {
  const auto s = graspSeeds(42, 5);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0], 42u);
  EXPECT_EQ(s, graspSeeds(42, 5));
  EXPECT_EQ(graspSeeds(42, 3), std::vector<std::uint64_t>(s.begin(), s.begin() + 3));
  EXPECT_NE(graspSeeds(43, 5)[1], s[1]);
}

TEST(ManyGrasps, EachGraspIsTheSinglePlanOfItsSeedWhateverTheThreads) {
  const auto& f = fixture();
  ManyGraspsOptions o;
  o.grasps = 8;
  o.threads = 1;
  const auto one = planManyGrasps(f.session, f.box, f.hfts, options(), 5, o);
  o.threads = 2;
  const auto two = planManyGrasps(f.session, f.box, f.hfts, options(), 5, o);
  ASSERT_FALSE(one.grasps.empty());
  ASSERT_EQ(one.grasps.size(), two.grasps.size());
  EXPECT_EQ(one.plans, two.plans);
  EXPECT_EQ(one.duplicates, two.duplicates);
  EXPECT_EQ(one.not_found, two.not_found);
  EXPECT_EQ(one.plans, one.grasps.size() + one.duplicates + one.not_found);
  for (std::size_t k = 0; k < one.grasps.size(); ++k) {
    const auto& a = one.grasps[k];
    const auto& b = two.grasps[k];
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.plan.result.q, b.plan.result.q);
    // The oracle: the planner alone with the grasp's seed.
    Rng rng(a.seed);
    const auto single = f.session.plan(f.box, f.hfts, options(), rng);
    ASSERT_TRUE(single.result.found());
    EXPECT_EQ(single.result.q, a.plan.result.q);
    ASSERT_EQ(single.result.contacts.size(), a.plan.result.contacts.size());
    for (std::size_t i = 0; i < a.plan.result.contacts.size(); ++i)
      EXPECT_EQ(single.result.contacts[i].p, a.plan.result.contacts[i].p);
    EXPECT_DOUBLE_EQ(a.objective,
                     a.plan.result.search_q1 + options().search.alpha * a.plan.result.reachability);
  }
}

TEST(ManyGrasps, KeptGraspsAreDistinctAndBestFirst) {
  const auto& f = fixture();
  ManyGraspsOptions o;
  o.grasps = 12;
  o.contact_tolerance = 0.01;
  const auto many = planManyGrasps(f.session, f.box, f.hfts, options(), 9, o);
  ASSERT_GE(many.grasps.size(), 2u);
  EXPECT_EQ(many.status, many.grasps.size() == 12 ? ManyGraspsStatus::Complete : ManyGraspsStatus::Partial);
  for (std::size_t i = 0; i < many.grasps.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(many.grasps[i - 1].objective, many.grasps[i].objective);
    }
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_FALSE(sameContacts(many.grasps[i].plan.result, many.grasps[j].plan.result, o.contact_tolerance));
  }
  // A tolerance larger than the object makes every grasp the same as the first found: one is kept, and the
  // others are counted as duplicates until the plans run out (4 N).
  o.contact_tolerance = 1.0;
  o.grasps = 3;
  const auto same = planManyGrasps(f.session, f.box, f.hfts, options(), 9, o);
  EXPECT_EQ(same.grasps.size(), 1u);
  EXPECT_EQ(same.status, ManyGraspsStatus::Partial);
  EXPECT_EQ(same.plans, 12u);
  EXPECT_EQ(same.duplicates, 12u - 1u - same.not_found);
}

TEST(ManyGrasps, BadOptionsAreRefused) {
  const auto& f = fixture();
  for (const auto& bad : {ManyGraspsOptions{0, 0, 0.005, 0, 0}, ManyGraspsOptions{3, 2, 0.005, 0, 0},
                          ManyGraspsOptions{3, 0, 0.0, 0, 0}, ManyGraspsOptions{3, 0, 0.005, -1, 0},
                          ManyGraspsOptions{3, 0, 0.005, 0, -1}})
    EXPECT_THROW(planManyGrasps(f.session, f.box, f.hfts, options(), 1, bad), InvalidArgument);
}

}  // namespace
