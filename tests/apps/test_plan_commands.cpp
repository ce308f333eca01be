#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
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

const apps::PlanningSession& session() {
  static const apps::PlanningSession s("sdh", tempDir("plan_cache"),
                                       apps::HeuristicChoice{"kdtree", {}, {20000, 1, 10.0}});
  return s;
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

TEST(PlanCommands, PlanReportHasTheDocumentedFields) {
  const auto ball = apps::loadObjectArgument("ball", std::nullopt);
  grasping::PlannerOptions o;
  o.time_limit = 30;
  o.max_restarts = 100;
  Rng rng(3);
  const auto r = session().planner().plan(ball, session().hfts(ball), o, rng);
  ASSERT_TRUE(r.found());
  const Json j = apps::planReport(session(), ball, apps::SessionPlan{r, false, ""}, o, 3);
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["contacts"].size(), 3u);
  EXPECT_EQ(j["q"].size(), 7u);
  ASSERT_EQ(j["X_OH"].size(), 4u);
  EXPECT_EQ(j["X_OH"][3], Json::array({0.0, 0.0, 0.0, 1.0}));
  EXPECT_EQ(j["fingertips_achieved"].size(), 3u);
  EXPECT_NEAR(j["epsilon_cm"].get<double>(), 100 * r.epsilon, 1e-12);
  EXPECT_GT(j["q1"].get<double>(), 0);
  EXPECT_EQ(j["params"]["seed"], 3);
  EXPECT_EQ(j["params"]["planner"]["search_quality"]["cone_edges"], 4);
  EXPECT_TRUE(j["params"].contains("torque_scale_used"));
  // X_OH row-major: its translation column is the hand origin in the object frame.
  EXPECT_DOUBLE_EQ(j["X_OH"][0][3].get<double>(), r.X_OH.translation().x());
}

TEST(PlanCommands, DemoPrintsTheTableAndWritesScenes) {
  apps::DemoOptions o;
  o.objects = {"ball", "key"};
  o.grasps_per_object = 2;
  o.out_dir = tempDir("demo");
  o.planner.time_limit = 30;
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
  EXPECT_DOUBLE_EQ(apps::experienceQualityFloor(ex), 0.05);
  ex.erase(std::remove_if(ex.begin(), ex.end(), [](const auto& e) { return e.object == "a"; }), ex.end());
  EXPECT_DOUBLE_EQ(apps::experienceQualityFloor(ex), 0.505);
  EXPECT_EQ(apps::experienceQualityFloor({}), 0.0);
}

TEST(PlanCommands, LearnedHeuristicsNeedATrainedMemory) {
  const auto dir = tempDir("empty_memory");
  std::filesystem::create_directories(dir);
  // No such file: refused without creating one.
  EXPECT_THROW(apps::PlanningSession("sdh", dir, apps::HeuristicChoice{"forest", dir / "none.db", {}}),
               FileError);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
  // An empty memory (no generation yet): the message says what to run.
  learning::Memory::open(dir / "empty.db", apps::loadHand("sdh"));
  try {
    apps::PlanningSession("sdh", dir, apps::HeuristicChoice{"forest", dir / "empty.db", {}});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("tipgrasp evolve"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apps::PlanningSession("sdh", dir, apps::HeuristicChoice{"forest", {}, {}}), InvalidArgument);
  EXPECT_THROW(apps::PlanningSession("sdh", dir, apps::HeuristicChoice{"oracle", {}, {}}), InvalidArgument);
  std::filesystem::remove_all(dir);
}
