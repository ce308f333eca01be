#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace {

using namespace tipgrasp;

std::filesystem::path tempDir(const std::string& tag) {
  const auto d =
      std::filesystem::temp_directory_path() / ("tipgrasp_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d;
}

// The session reads its kd-tree and HFTS from the suite's shared cache (content-keyed, written atomically:
// docs/design.md), as the planner fixtures do, instead of building them in every test process.
const learning::PlanningSession& session() {
  static const learning::PlanningSession s(apps::loadHand("sdh"), grasping::defaultCacheDirectory(),
                                           learning::HeuristicChoice{"kdtree", {}, {20000, 1, 10.0}});
  return s;
}

// A plan that is given time to succeed (the tests check what is done with a found grasp).
grasping::PlannerOptions patientOptions() {
  grasping::PlannerOptions o;
  o.termination.time_limit = 30;
  o.termination.max_restarts = 100;
  return o;
}
grasping::PlanResult planGrasp(const grasping::ObjectModel& object, std::uint64_t seed) {
  Rng rng(seed);
  return session().planner().plan(object, session().hfts(object), patientOptions(), rng);
}

TEST(PlanCommands, ObjectArgumentTakesCatalogNamesAndMeshFilesWithUnits) {
  EXPECT_EQ(apps::loadObjectArgument("ball", std::nullopt).name(), "ball");
  const auto glue_file = (apps::dataDirectory() / "objects" / "glue_mm.stl").string();
  EXPECT_THROW(apps::loadObjectArgument(glue_file, std::nullopt), ModelError);  // millimetres read as metres
  EXPECT_NEAR(apps::loadObjectArgument(glue_file, "mm").size().maxCoeff(), 0.145, 0.003);
  EXPECT_THROW(apps::loadObjectArgument("glue", "m"), InvalidArgument);  // contradicts the catalog
  EXPECT_THROW(apps::loadObjectArgument("unicorn", std::nullopt), InvalidArgument);
  EXPECT_THROW(apps::loadObjectArgument("ball", "furlong"), InvalidArgument);
}

// With a cache folder, a scanned mesh's collision tree is recorded there once, by catalog name or by file;
// without one nothing is written.
TEST(PlanCommands, ObjectArgumentRecordsAScanCollisionTreeInTheCacheFolder) {
  const auto dir = tempDir("obbtree");
  auto records = [&] {
    std::size_t n = 0;
    std::error_code ec;
    for (const auto& f : std::filesystem::directory_iterator(dir, ec))
      n += f.path().filename().string().rfind("obbtree-", 0) == 0;
    return n;
  };
  apps::loadObjectArgument("glue", std::nullopt).collisionGeometry();
  EXPECT_EQ(records(), 0u);
  apps::loadObjectArgument("glue", std::nullopt, dir).collisionGeometry();
  EXPECT_EQ(records(), 1u);
  const auto glue_file = (apps::dataDirectory() / "objects" / "glue_mm.stl").string();
  apps::loadObjectArgument(glue_file, "mm", dir).collisionGeometry();  // the same mesh: the same record
  EXPECT_EQ(records(), 1u);
  apps::loadObjectArgument("cheezit", std::nullopt, dir).collisionGeometry();
  EXPECT_EQ(records(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(PlanCommands, PlanReportHasTheDocumentedFields) {
  const auto ball = apps::loadObjectArgument("ball", std::nullopt);
  const auto r = planGrasp(ball, 3);
  ASSERT_TRUE(r.found());
  const Json j = apps::planReport(session(), ball,
                                  learning::SessionPlan{r, learning::FallbackReason::None, std::nullopt},
                                  patientOptions(), 3);
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["contacts"].size(), 3u);
  EXPECT_EQ(j["q"].size(), 7u);
  ASSERT_EQ(j["X_OH"].size(), 4u);
  EXPECT_EQ(j["X_OH"][3], Json::array({0.0, 0.0, 0.0, 1.0}));
  EXPECT_EQ(j["fingertips_achieved"].size(), 3u);
  EXPECT_NEAR(j["epsilon_cm"].get<double>(), 100 * r.epsilon, 1e-12);
  EXPECT_GT(j["q1"].get<double>(), 0);
  EXPECT_EQ(j["params"]["seed"], 3);
  EXPECT_EQ(j["params"]["planner"]["search"]["quality"]["cone_edges"], 4);
  EXPECT_TRUE(j["params"].contains("torque_scale_used"));
  // Its statistics: every validated hand was refined once (the failed ones and the grasp), and the modeled
  // time is grasping::modeledCost of those counts.
  long failed = 0;
  for (const int n : r.stats.validation_failures) failed += n;
  EXPECT_EQ(j["stats"]["refinements"].get<long>(), failed + 1);
  EXPECT_EQ(j["stats"]["heuristic_evaluations"].get<long>(), r.stats.heuristic_evaluations);
  EXPECT_GT(j["stats"]["modeled_time_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["stats"]["modeled_time_s"].get<double>(), grasping::modeledCost(r.stats));
  // X_OH row-major: its translation column is the hand origin in the object frame.
  EXPECT_DOUBLE_EQ(j["X_OH"][0][3].get<double>(), r.X_OH.translation().x());
}

TEST(PlanCommands, DemoPrintsTheTableAndWritesScenes) {
  apps::DemoOptions o;
  o.objects = {"ball", "key"};
  o.grasps_per_object = 2;
  o.out_dir = tempDir("demo");
  o.planner.termination.time_limit = 30;
  std::ostringstream table;
  const Json j = apps::runDemo(session(), o, table);
  EXPECT_NE(table.str().find("Err(cm)"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("ball"), std::string::npos);
  ASSERT_EQ(j["objects"].size(), 2u);
  for (const auto& row : j["objects"]) {
    EXPECT_EQ(row["found"], 2) << row.dump();
    // The scene is a PLY any mesh reader opens: read it back, it holds more than the object.
    const auto scene = kinematics::loadTriangleMesh(row["scene_file"].get<std::string>());
    EXPECT_GT(scene.numTriangles(),
              apps::loadObjectArgument(row["object"], std::nullopt).mesh().numTriangles() + 12);
  }
  EXPECT_TRUE(std::filesystem::exists(o.out_dir / "demo.json"));
  std::filesystem::remove_all(o.out_dir);
}

}  // namespace

TEST(PlanCommands, RStarQualityFloorIsTheSmallestPerObjectFivePercentQuantile) {
  std::vector<learning::Experience> ex;
  for (int i = 1; i <= 100; ++i) {
    learning::Experience a;
    a.object = "a";
    a.q1 = 0.01 * i;  // 5% quantile (index floor(0.05 * 99) = 4): 0.05
    ex.push_back(a);
    learning::Experience b;
    b.object = "b";
    b.q1 = 0.5 + 0.001 * i;  // 0.505
    ex.push_back(b);
  }
  EXPECT_DOUBLE_EQ(learning::experienceQualityFloor(ex), 0.05);
  ex.erase(std::remove_if(ex.begin(), ex.end(), [](const auto& e) { return e.object == "a"; }), ex.end());
  EXPECT_DOUBLE_EQ(learning::experienceQualityFloor(ex), 0.505);
  EXPECT_EQ(learning::experienceQualityFloor({}), 0.0);
}

TEST(PlanCommands, StrongestExperiencesKeepEachObjectsTopShareByQ1InOrder) {
  std::vector<learning::Experience> ex;
  const int order[10] = {3, 9, 0, 6, 1, 8, 2, 7, 5, 4};  // a's Q1 ranks, interleaved with b's
  for (int i = 0; i < 10; ++i) {
    learning::Experience a;
    a.object = "a";
    a.q1 = 0.1 * order[i];
    a.id = i;
    ex.push_back(a);
    if (i < 3) {
      learning::Experience b;
      b.object = "b";
      b.q1 = 0.3 - 0.1 * i;
      b.id = 100 + i;
      ex.push_back(b);
    }
  }
  const auto half = learning::strongestExperiences(ex, 0.5);
  std::vector<std::int64_t> ids;
  for (const auto& e : half) ids.push_back(e.id);
  // a: the five of rank 5..9 (ids 1, 3, 5, 7, 8); b: ceil(1.5) = 2, the two strongest (100, 101); in input
  // order.
  EXPECT_EQ(ids, (std::vector<std::int64_t>{100, 1, 101, 3, 5, 7, 8}));
  EXPECT_EQ(learning::strongestExperiences(ex, 1.0).size(), ex.size());
  EXPECT_EQ(learning::strongestExperiences(ex, 1e-6).size(), 2u);  // at least one per object
  for (const double bad : {0.0, -0.5, 1.5, std::nan("")})
    EXPECT_THROW(learning::strongestExperiences(ex, bad), InvalidArgument) << bad;
}

TEST(PlanCommands, LearnedHeuristicsNeedATrainedMemory) {
  const auto dir = tempDir("empty_memory");
  std::filesystem::create_directories(dir);
  // No such file: refused without creating one.
  EXPECT_THROW(learning::PlanningSession(apps::loadHand("sdh"), dir,
                                         learning::HeuristicChoice{"forest", dir / "none.db", {}}),
               FileError);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
  // An empty memory (no generation yet): the message says what to run.
  learning::Memory::open(dir / "empty.db", apps::loadHand("sdh"));
  try {
    learning::PlanningSession(apps::loadHand("sdh"), dir,
                              learning::HeuristicChoice{"forest", dir / "empty.db", {}});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("tipgrasp evolve"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      learning::PlanningSession(apps::loadHand("sdh"), dir, learning::HeuristicChoice{"forest", {}, {}}),
      InvalidArgument);
  EXPECT_THROW(
      learning::PlanningSession(apps::loadHand("sdh"), dir, learning::HeuristicChoice{"oracle", {}, {}}),
      InvalidArgument);
  std::filesystem::remove_all(dir);
}

// `plan --record`: a found grasp becomes an experience in M_E and M*_E with its contacts; r is the distance
// from the centre of mass to the contacts' centroid (closed form on placed contacts).
TEST(PlanCommands, RecordedGraspsBecomePendingExperiences) {
  const auto ball = apps::loadObjectArgument("ball", std::nullopt);
  grasping::PlanResult placed;
  placed.status = grasping::PlanStatus::Found;
  const Eigen::Vector3d c = ball.centerOfMass();
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(-0.03, 0, 0.03), Eigen::Vector3d(0, 0, 0.03)})
    placed.contacts.push_back(Contact{c + d, d.normalized()});
  placed.q = Eigen::VectorXd::Constant(7, 0.1);
  placed.q1 = 0.25;
  placed.epsilon = 0.001;
  const auto e = apps::experienceOf(ball, placed, 4);
  EXPECT_NEAR(e.centroid_distance, 0.02, 1e-12);
  EXPECT_EQ(e.object, "ball");
  EXPECT_EQ(e.generation, 4);
  EXPECT_DOUBLE_EQ(e.q1, 0.25);
  grasping::PlanResult none;
  none.status = grasping::PlanStatus::TimeLimitReached;
  EXPECT_THROW(apps::experienceOf(ball, none, 0), InvalidArgument);

  const auto dir = tempDir("record");
  std::filesystem::create_directories(dir);
  const auto db = dir / "memory.db";
  EXPECT_THROW(apps::recordExperience({}, session().hand(), ball, placed), InvalidArgument);
  EXPECT_THROW(apps::recordExperience(db, session().hand(), ball, none), InvalidArgument);
  const auto r = planGrasp(ball, 5);
  ASSERT_TRUE(r.found());
  const auto first = apps::recordExperience(db, session().hand(), ball, r);  // creates the memory
  const auto second = apps::recordExperience(db, session().hand(), ball, placed);
  EXPECT_NE(first, second);
  const auto memory = learning::Memory::open(db, session().hand());
  const auto pending = memory->pendingExperiences();
  ASSERT_EQ(pending.size(), 2u);
  EXPECT_EQ(memory->allExperiences().size(), 2u);
  const auto& stored = pending[0].id == first ? pending[0] : pending[1];
  EXPECT_EQ(stored.object, "ball");
  EXPECT_TRUE(stored.q.isApprox(r.q, 1e-12));
  EXPECT_DOUBLE_EQ(stored.q1, r.q1);
  EXPECT_DOUBLE_EQ(stored.epsilon, r.epsilon);
  EXPECT_EQ(stored.generation, 0);
  ASSERT_EQ(stored.contacts.size(), r.contacts.size());  // γ, R*'s input
  for (std::size_t i = 0; i < r.contacts.size(); ++i) {
    EXPECT_EQ(stored.contacts[i].p, r.contacts[i].p);
    EXPECT_EQ(stored.contacts[i].n, r.contacts[i].n);
  }
  std::filesystem::remove_all(dir);
}

// plan --grasps N --record: every distinct grasp stored, ids in the grasps' order, each the grasp it names;
// none planned, nothing recorded and no memory made.
TEST(PlanCommands, ManyRecordedGraspsAreEachStoredInTheirOrder) {
  const auto ball = apps::loadObjectArgument("ball", std::nullopt);
  learning::ManyGraspsOptions many;
  many.grasps = 3;
  many.threads = 1;
  const auto grasps =
      learning::planManyGrasps(session(), ball, session().hfts(ball), patientOptions(), 4, many);
  ASSERT_GE(grasps.grasps.size(), 2u);
  const auto dir = tempDir("record_many");
  std::filesystem::create_directories(dir);
  const auto db = dir / "memory.db";
  EXPECT_THROW(apps::recordGrasps({}, session().hand(), ball, grasps), InvalidArgument);
  EXPECT_TRUE(
      apps::recordGrasps(dir / "untouched.db", session().hand(), ball, learning::ManyGrasps{}).empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "untouched.db"));
  const Json ids = apps::recordGrasps(db, session().hand(), ball, grasps);
  ASSERT_EQ(ids.size(), grasps.grasps.size());
  const auto memory = learning::Memory::open(db, session().hand());
  const auto pending = memory->pendingExperiences();
  ASSERT_EQ(pending.size(), grasps.grasps.size());
  for (std::size_t k = 0; k < grasps.grasps.size(); ++k) {
    const auto& g = grasps.grasps[k].plan.result;
    const auto it = std::find_if(pending.begin(), pending.end(),
                                 [&](const auto& e) { return e.id == ids[k].get<std::int64_t>(); });
    ASSERT_NE(it, pending.end()) << k;
    EXPECT_EQ(it->object, "ball");
    EXPECT_TRUE(it->q.isApprox(g.q, 1e-12)) << k;
    EXPECT_DOUBLE_EQ(it->q1, g.q1) << k;
    ASSERT_EQ(it->contacts.size(), g.contacts.size());
    for (std::size_t i = 0; i < g.contacts.size(); ++i) EXPECT_EQ(it->contacts[i].p, g.contacts[i].p) << k;
  }
  std::filesystem::remove_all(dir);
}
