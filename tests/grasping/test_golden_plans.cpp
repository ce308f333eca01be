// Golden plans: a fixed set of seeded plans (objects × heuristics × seeds) recorded once, to full precision,
// before the planner was restructured (tests/data/golden_plans.json). The planner must reproduce each one
// exactly (floating-point values to 1e-12, see firstDifference): the status, the contacts, q, X_OH, Q1 and
// the search's step counts (restarts, Q1 evaluations, heuristic evaluations, screens, refinements, validation
// failures). A change that alters the search's course anywhere shows up as a differing count or value.
//
// Only the restart limit ends these plans (time limits are 10^6 s), so wall-clock time cannot change them.
// To re-record after an intended behaviour change: TIPGRASP_RECORD_GOLDEN=path/to/golden_plans.json
// build/release/tests/test_grasping --gtest_filter='GoldenPlans.*' (then review the diff).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <string>

#include "planner_fixture.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/kinematics/configuration_sampling.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"
#include "tipgrasp/learning/rstar_planner.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::grasping;
using namespace tipgrasp::grasping::test;

// R trained on 4000 collision-free configurations, and R* on the first 1500 of them with r growing with the
// fingertips' spread (as grasps of objects of one size); both seeded.
struct LearnedHeuristics {
  std::shared_ptr<const learning::ForestHeuristic> r, rstar;
  LearnedHeuristics() {
    Rng rng(31);
    const Eigen::MatrixXd Q =
        kinematics::sampleFreeConfigurations(fx().hand, fx().checker, 4000, rng).samples;
    Rng train_r(32), train_rstar(33);
    r = learning::ForestHeuristic::trainR(fx().hand, Q, {}, train_r);
    const Eigen::MatrixXd codes = learning::graspCodesOf(fx().hand, Q.leftCols(1500), 10.0);
    Eigen::VectorXd dist(1500);
    for (Eigen::Index i = 0; i < dist.size(); ++i) dist[i] = 0.01 + 0.005 * codes(0, i);
    rstar = learning::ForestHeuristic::trainRStar(fx().hand, Q.leftCols(1500), dist, {}, train_rstar);
  }
};
const LearnedHeuristics& learned() {
  static const LearnedHeuristics h;
  return h;
}

PlannerOptions goldenOptions() {
  PlannerOptions o;
  o.termination.time_limit = 1e6;
  o.termination.max_restarts = 60;
  return o;
}

Json contactsJson(const std::vector<Contact>& contacts) {
  Json a = Json::array();
  for (const auto& c : contacts) a.push_back({{"p", toJson(c.p)}, {"n", toJson(c.n)}});
  return a;
}

Json statsJson(const PlanStatistics& s) {
  return Json{{"restarts", s.restarts},
              {"q1_evaluations", s.q1_evaluations},
              {"q1_pruned", s.q1_pruned},
              {"q1_bound_rays", s.q1_bound_rays},
              {"heuristic_evaluations", s.heuristic_evaluations},
              {"refinements", s.refinements},
              {"code_matches", s.code_matches},
              {"screened", s.screened},
              {"screen_rejections", s.screen_rejections},
              {"restarts_below_min_gamma", s.restarts_below_min_gamma},
              {"restarts_abandoned", s.restarts_abandoned},
              {"validation_failures", s.validation_failures}};
}

Json planJson(const PlanResult& r) {
  Json j{{"status", toString(r.status)}, {"stats", statsJson(r.stats)}};
  if (!r.found()) return j;
  Json X = Json::array();
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) X.push_back(r.X_OH.matrix()(i, k));
  j["contacts"] = contactsJson(r.contacts);
  j["q"] = toJson(r.q);
  j["X_OH"] = X;
  j["q1"] = r.q1;
  j["search_q1"] = r.search_q1;
  j["reachability"] = r.reachability;
  j["epsilon"] = r.epsilon;
  j["epsilon_fit"] = r.epsilon_fit;
  j["epsilon_heuristic"] = r.epsilon_heuristic;
  return j;
}

// The golden cases, each a JSON object named by its case.
Json kdtreeCases() {
  Json out;
  for (const auto& [object_name, seed] :
       std::vector<std::pair<std::string, int>>{{"box", 1}, {"rivella", 2}, {"pen", 3}, {"jug", 4}}) {
    const auto object = fx().catalog.loadObject(object_name);
    const Hfts hfts = Hfts::build(object);
    Rng rng(static_cast<std::uint64_t>(seed));
    out["kdtree/" + object_name + "/" + std::to_string(seed)] =
        planJson(fx().planner.plan(object, hfts, goldenOptions(), rng));
  }
  // The Q-free objective with the pad-normal screen, a Γ floor and abandoned restarts (R*'s search options).
  {
    const auto object = fx().catalog.loadObject("box");
    const Hfts hfts = Hfts::build(object);
    PlannerOptions o = goldenOptions();
    o.search.objective = PlannerObjective::ReachabilityOnly;
    o.search.screen_pad_normals = true;
    o.search.min_candidate_gamma = -0.25;
    o.search.abandon_below_min_gamma_margin = 0.05;
    o.termination.max_restarts_below_min_gamma = 20;
    o.search.leaf_candidates = 2;
    Rng rng(5);
    out["kdtree_reachability_only/box/5"] = planJson(fx().planner.plan(object, hfts, o, rng));
  }
  // Three plans sharing a restart memory, with the Q1 bound pool on and code matching always.
  {
    const auto object = fx().catalog.loadObject("key");
    const Hfts hfts = Hfts::build(object);
    PlannerOptions o = goldenOptions();
    o.q1_bounds.pool = 64;
    o.post_optimization.skip_code_match_below = 0.0;
    RestartMemory memory;
    Rng rng(6);
    Json plans = Json::array();
    for (int i = 0; i < 3; ++i) plans.push_back(planJson(fx().planner.plan(object, hfts, o, rng, &memory)));
    out["kdtree_restart_memory/key/6"] = plans;
  }
  // A table 1 cm below the box's lowest point (the validation's scene, and the table contact clearance).
  {
    const auto object = fx().catalog.loadObject("box");
    const Hfts hfts = Hfts::build(object);
    const double lowest = object.surfacePoints().row(2).minCoeff();
    PlannerOptions o = goldenOptions();
    o.scene.obstacles = std::make_shared<SceneObstacles>(
        Eigen::Matrix3Xd(3, 0), 0.01, SolidHalfSpace{Eigen::Vector3d::UnitZ(), -(lowest - 0.01)});
    Rng rng(7);
    out["kdtree_table/box/7"] = planJson(fx().planner.plan(object, hfts, o, rng));
  }
  // A restart limit that ends the plan without a grasp.
  {
    const auto object = fx().catalog.loadObject("jug");
    PlannerOptions o = goldenOptions();
    o.termination.max_restarts = 1;
    Rng rng(8);
    out["kdtree_restart_limit/jug/8"] = planJson(fx().planner.plan(object, Hfts::build(object), o, rng));
  }
  return out;
}

Json learnedCases() {
  Json out;
  const GraspPlanner r_planner(fx().hand, fx().checker, *learned().r);
  for (const auto& [object_name, seed] :
       std::vector<std::pair<std::string, int>>{{"rivella", 9}, {"box", 10}}) {
    const auto object = fx().catalog.loadObject(object_name);
    PlannerOptions o = goldenOptions();
    o.search.alpha = 0.5;
    Rng rng(static_cast<std::uint64_t>(seed));
    out["forest_r/" + object_name + "/" + std::to_string(seed)] =
        planJson(r_planner.plan(object, Hfts::build(object), o, rng));
  }
  const learning::RStarPlanner rstar(fx().hand, fx().checker, learned().rstar, learned().r);
  for (const auto& [object_name, seed] :
       std::vector<std::pair<std::string, int>>{{"box", 11}, {"rivella", 12}, {"ball", 13}}) {
    const auto object = fx().catalog.loadObject(object_name);
    auto o = learning::rstarPlannerOptions(goldenOptions(), learned().rstar->coverageThreshold());
    o.fallback.search.alpha = 0.5;
    Rng rng(static_cast<std::uint64_t>(seed));
    const auto p = rstar.plan(object, Hfts::build(object), o, rng);
    Json j = planJson(p.result);
    EXPECT_TRUE(p.rstar_attempt.has_value());  // no coverage record: R* always searches first
    if (!p.rstar_attempt) continue;
    j["fell_back"] = p.fellBack();
    j["fallback_reason"] = p.fellBack() ? learning::toString(p.fallback) : "";  // as recorded: "" for none
    j["rstar_score"] = p.rstar_attempt->score;
    j["rstar_stats"] = statsJson(p.rstar_attempt->stats);
    out["rstar/" + object_name + "/" + std::to_string(seed)] = j;
  }
  return out;
}

Json goldenFile() {
  std::ifstream in(std::string(TIPGRASP_TEST_DATA_DIR) + "/golden_plans.json");
  if (!in) return Json();
  return Json::parse(in);
}

// Equal JSON, floating-point numbers within 1e-12 relative (integers, strings and structure exact). The
// learned cases' forests train through libm's exp and log, whose glibc builds pick CPU-specific code (FMA
// variants) at run time: on another machine their last bits differ, and with them the last bits of R, q and
// X_OH (seen: 2e-16 in q, 1e-14 in R), while the search's course (every count, every contact) is the same.
// Empty if equal, else the first differing path.
std::string firstDifference(const Json& a, const Json& b, const std::string& path = "") {
  if (a.is_number_float() || b.is_number_float()) {
    if (!a.is_number() || !b.is_number()) return path;
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)}) ? "" : path;
  }
  if (a.is_number() && b.is_number())  // signed and unsigned integers alike
    return a.get<std::int64_t>() == b.get<std::int64_t>() ? "" : path;
  if (a.type() != b.type() || a.size() != b.size()) return path;
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return path + "/" + key;
      if (auto d = firstDifference(value, b[key], path + "/" + key); !d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (auto d = firstDifference(a[i], b[i], path + "/" + std::to_string(i)); !d.empty()) return d;
    return "";
  }
  return a == b ? "" : path;
}

void compareOrRecord(const std::string& group, const Json& computed) {
  if (const char* record = std::getenv("TIPGRASP_RECORD_GOLDEN")) {
    Json all = goldenFile();
    if (all.is_null()) all = Json::object();
    all[group] = computed;
    std::ofstream(record) << all.dump(1) << "\n";
    GTEST_SKIP() << "recorded " << group << " into " << record;
  }
  const Json golden = goldenFile();
  ASSERT_TRUE(golden.contains(group)) << "tests/data/golden_plans.json has no group " << group;
  ASSERT_EQ(golden[group].size(), computed.size());
  for (const auto& [name, plan] : golden[group].items()) {
    ASSERT_TRUE(computed.contains(name)) << name;
    // JSON numbers round-trip doubles exactly (shortest representation); see firstDifference.
    EXPECT_EQ(firstDifference(computed[name], plan), "")
        << name << "\ncomputed: " << computed[name].dump() << "\ngolden:   " << plan.dump();
  }
}

TEST(GoldenPlans, KdTreePlansAreReproducedExactly) {
  compareOrRecord("kdtree", kdtreeCases());
}

TEST(GoldenPlans, LearnedHeuristicPlansAreReproducedExactly) {
  compareOrRecord("learned", learnedCases());
}

// The golden file itself is not trivial: most of its plans found a grasp, with distinct contacts.
TEST(GoldenPlans, TheRecordedPlansFoundDistinctGrasps) {
  const Json golden = goldenFile();
  ASSERT_FALSE(golden.is_null());
  int found = 0, total = 0;
  std::set<std::string> grasps;
  for (const auto& [group, plans] : golden.items())
    for (const auto& [name, plan] : plans.items())
      for (const auto& p : plan.is_array() ? plan : Json::array({plan})) {
        ++total;
        if (p["status"].get<std::string>() == "found") {
          ++found;
          grasps.insert(p["contacts"].dump());
        }
      }
  EXPECT_GE(total, 15);
  EXPECT_GE(found, total - 2);
  EXPECT_EQ(static_cast<int>(grasps.size()), found);
}

}  // namespace
