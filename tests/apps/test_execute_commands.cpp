// `tipgrasp execute` from the command line: a reachable box goes into the bin (its JSON says so and the
// scene files show it: the object's vertices on the table at the start and inside the bin's walls, from the
// cell file's numbers, at the end); --record stores a grasp only when it succeeded in physics, with its
// outcome; an object out of the arm's reach is reported, not executed, and stores nothing.
// Plans get a 30 s budget where they must succeed: a plan returns when it finds its grasp, and under the
// sanitizers one with the motion in the loop takes seconds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_runner.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/learning/memory.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/recording.hpp"

namespace {

using namespace tipgrasp;
using tipgrasp::test::cli;

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag)
      : path(std::filesystem::temp_directory_path() /
             ("tipgrasp_exec_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

// The grey (object) vertices of a cell scene PLY, world frame.
std::vector<Eigen::Vector3d> objectVertices(const std::filesystem::path& ply) {
  std::ifstream in(ply);
  std::string line;
  std::size_t vertices = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  std::vector<Eigen::Vector3d> grey;
  for (std::size_t i = 0; i < vertices; ++i) {
    double x, y, z;
    int r, g, b;
    in >> x >> y >> z >> r >> g >> b;
    if (r == 170 && g == 170 && b == 170) grey.emplace_back(x, y, z);
  }
  return grey;
}

TEST(ExecuteCommand, AReachableBoxEndsInTheBinAndItsFramesShowIt) {
  const TempDir dir("box");
  const auto frames = dir.path / "frames";
  const auto r = cli("execute --object box --pose 0.05,-0.05,0.4 --seed 3 --time-limit 30 --frames " +
                     frames.string() + " --json " + (dir.path / "r.json").string());
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const Json j = Json::parse(std::ifstream(dir.path / "r.json"));
  EXPECT_EQ(j["status"], "succeeded");
  EXPECT_GE(j["trials"].get<int>(), 1);
  EXPECT_EQ(j["retried"].size(), j["trials"].get<std::size_t>() - 1);  // why each earlier plan was not used
  EXPECT_EQ(j["physics"]["outcome"], "succeeded");
  EXPECT_TRUE(j["physics"]["in_bin"].get<bool>());
  EXPECT_EQ(j["q_arm"].size(), 6u);
  EXPECT_GT(j["motion"]["duration_s"].get<double>(), 1.0);
  EXPECT_EQ(j["motion"]["key_configurations"].size(), 7u);  // one per segment
  const auto files = j["frames"];
  ASSERT_GE(files.size(), 9u);  // start, seven segment ends, end
  const auto start = objectVertices(files.front().get<std::string>());
  const auto end = objectVertices(files.back().get<std::string>());
  ASSERT_FALSE(start.empty());
  ASSERT_EQ(start.size(), end.size());
  double z_min = 1e9;
  for (const auto& v : start) z_min = std::min(z_min, v.z());
  EXPECT_NEAR(z_min, 0.0, 0.002);  // resting on the table top
  // Inside the bin's walls at the end, from the cell file's numbers (centre (0.62, 0.3), 0.3 m square, 1 cm
  // walls, 1 cm floor).
  const Json cell = Json::parse(std::ifstream(apps::defaultCellFile()));
  const auto& bin = cell["bin"];
  const double cx = bin["X_W"]["xyz"][0], cy = bin["X_W"]["xyz"][1],
               half = 0.5 * bin["size"][0].get<double>(), wall = bin["wall"];
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : end) centroid += v / static_cast<double>(end.size());
  EXPECT_LT(std::abs(centroid.x() - cx), half - wall);
  EXPECT_LT(std::abs(centroid.y() - cy), half - wall);
  EXPECT_GT(centroid.z(), wall);
}

// The bundled cell with a table 1.6 m deep: its far end, 1.55 m from the arm's base, is beyond the KR5's
// reach (0.85 m, and the hand's 0.2 m); objects are placed there (y in [-1.1, -1.0]).
std::filesystem::path longTableCell(const std::filesystem::path& dir) {
  Json cell = Json::parse(std::ifstream(apps::defaultCellFile()));
  cell["arm"]["urdf"] = (apps::dataDirectory() / "arms/kr5/kr5.urdf").string();
  cell["hand"]["urdf"] = (apps::dataDirectory() / "hands/sdh/sdh.urdf").string();
  cell["table"]["X_W"]["xyz"] = Json::array({0.0, -0.4, -0.02});
  cell["table"]["size"] = Json::array({0.9, 1.6, 0.04});
  cell["placement"]["y"] = Json::array({-1.1, -1.0});
  const auto cell_file = dir / "long_table.json";
  std::ofstream(cell_file) << cell.dump();
  return cell_file;
}

TEST(ExecuteCommand, RecordStoresOnlyGraspsThatSucceededWithTheirOutcome) {
  const TempDir dir("record");
  const auto db = (dir.path / "memory.db").string();
  const auto ok =
      cli("execute --object box --pose 0.05,-0.05,0.4 --seed 3 --time-limit 30 --record --memory " + db);
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto cell_file = longTableCell(dir.path);
  const auto far = cli("execute --object box --cell " + cell_file.string() +
                       " --pose 0,-1.0,0 --time-limit 0.3 --max-trials 1 --record --memory " + db);
  EXPECT_EQ(far.code, 1) << far.err;
  const Json j = Json::parse(far.out);
  EXPECT_EQ(j["status"], "no_grasp");
  EXPECT_NE(j["reason"].get<std::string>().find("beyond its reach"), std::string::npos) << j["reason"];
  EXPECT_TRUE(j["physics"].is_null());
  EXPECT_TRUE(j["recorded_experience"].is_null());
  const auto memory = learning::Memory::open(db, apps::loadHand("sdh"));
  const auto experiences = memory->allExperiences();
  ASSERT_EQ(experiences.size(), 1u);
  EXPECT_EQ(experiences[0].object, "box");
  EXPECT_EQ(experiences[0].outcome, "succeeded");
  EXPECT_EQ(experiences[0].contacts.size(), 3u);
}

// plan --executor sim runs the plan as execute does and records it only when the pick succeeded: the
// reachable box is stored with its outcome, the box out of reach is not; without --executor, --cell is
// refused.
TEST(ExecuteCommand, PlanWithTheSimExecutorRecordsOnlySucceededPicks) {
  const TempDir dir("plan_sim");
  const auto db = (dir.path / "memory.db").string();
  const auto ok = cli(
      "plan --object box --executor sim --pose 0.05,-0.05,0.4 --seed 3 --time-limit 30 --record --memory " +
      db + " --json " + (dir.path / "ok.json").string());
  ASSERT_EQ(ok.code, 0) << ok.err;
  const Json j = Json::parse(std::ifstream(dir.path / "ok.json"));
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["execution"]["status"], "succeeded");
  EXPECT_EQ(j["execution"]["trials"], 1);
  EXPECT_FALSE(j["execution"].contains("plan"));
  EXPECT_EQ(j["q"], Json::parse(ok.out)["q"]);
  EXPECT_TRUE(j["stats"].contains("motion_failures"));
  EXPECT_TRUE(j["recorded_experience"].is_number_integer());
  const auto far = cli("plan --object box --executor sim --cell " + longTableCell(dir.path).string() +
                       " --time-limit 0.3 --record --memory " + db);
  EXPECT_EQ(far.code, 1) << far.err;
  EXPECT_TRUE(Json::parse(far.out)["recorded_experience"].is_null());
  const auto memory = learning::Memory::open(db, apps::loadHand("sdh"));
  const auto experiences = memory->allExperiences();
  ASSERT_EQ(experiences.size(), 1u);
  EXPECT_EQ(experiences[0].outcome, "succeeded");
  const auto no_executor = cli("plan --object box --cell " + apps::defaultCellFile().string());
  EXPECT_EQ(no_executor.code, 2);
  EXPECT_NE(no_executor.err.find("--executor sim"), std::string::npos) << no_executor.err;
}

// evolve --executor sim gathers only grasps that succeeded in physics: in the bundled cell each stored
// experience has outcome "succeeded" and the quota is met; with every placement out of the arm's reach no
// pick succeeds and nothing is stored.
TEST(ExecuteCommand, EvolveWithTheSimExecutorStoresOnlyPicksThatSucceeded) {
  const TempDir dir("evolve_sim");
  const std::string common =
      " --generations 1 --ni 1000 --objects box --eval-objects box --eval-grasps 1 --no-baseline --out " +
      (dir.path / "out").string();
  const auto near_db = dir.path / "near.db", far_db = dir.path / "far.db";
  const auto near =
      cli("evolve --memory " + near_db.string() + common + " --experiences 2 --time-limit 30 --executor sim");
  ASSERT_EQ(near.code, 0) << near.err;
  EXPECT_NE(near.out.find("box: 2 picks succeeded"), std::string::npos) << near.out;
  const auto hand = apps::loadHand("sdh");
  const auto stored = learning::Memory::open(near_db, hand)->allExperiences();
  ASSERT_EQ(stored.size(), 2u);
  for (const auto& e : stored) EXPECT_EQ(e.outcome, "succeeded");
  const auto far =
      cli("evolve --memory " + far_db.string() + common +
          " --experiences 1 --time-limit 0.1 --executor sim --cell " + longTableCell(dir.path).string());
  ASSERT_EQ(far.code, 0) << far.err;
  EXPECT_NE(far.out.find("box: 0 picks succeeded"), std::string::npos) << far.out;
  EXPECT_TRUE(learning::Memory::open(far_db, hand)->allExperiences().empty());
  const auto cell_alone = cli("evolve --memory " + (dir.path / "x.db").string() + common + " --cell " +
                              longTableCell(dir.path).string());
  EXPECT_EQ(cell_alone.code, 2);
  EXPECT_NE(cell_alone.err.find("--executor sim"), std::string::npos) << cell_alone.err;
}

// run RECORDING --executor sim: each recognized object is picked in turn, planned on its perceived pose and
// simulated at the recording's ground-truth pose (the first pick's X_WO_world is recording.json's, later
// ones where the earlier picks left them, and pose_error_m is the distance of the two centres of mass); an
// object that succeeded ended in the bin; with
// --cell but no --executor the command refuses.
TEST(ExecuteCommand, RunOnARecordingPicksEachObjectOnTheGroundTruthWorld) {
  const auto scene = apps::dataDirectory() / "scenes/tabletop_a";
  // A generous plan budget: under the sanitizers a plan with the motion in the loop takes seconds (the plan
  // returns when it finds its grasp, so the release run is as fast as with the default 1 s).
  const auto r = cli("run " + scene.string() + " --executor sim --max-trials 1 --time-limit 30");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["world"], "ground_truth");
  const Json recording = Json::parse(std::ifstream(scene / "recording.json"));
  const auto& truth = recording["ground_truth"]["objects"];
  ASSERT_EQ(j["picks"].size(), truth.size());
  int succeeded = 0;
  for (const auto& p : j["picks"]) {
    ASSERT_TRUE(p.contains("X_WO_world")) << p.dump();
    const auto X_world = poseFromJson(p["X_WO_world"], "X_WO_world");
    // The first pick's object is where the recording has it; later ones where the simulation left them
    // (an earlier pick may have nudged them: within the 5 cm the match allows).
    double nearest = 1e9, nearest_centre = 1e9;
    for (const auto& t : truth)
      if (t["id"] == p["id"]) {
        const auto X_truth = poseFromJson(t["X_WO"], "X_WO");
        nearest = std::min(nearest, (X_world.matrix() - X_truth.matrix()).cwiseAbs().maxCoeff());
        nearest_centre = std::min(nearest_centre, (X_world.translation() - X_truth.translation()).norm());
      }
    if (&p == &j["picks"][0])
      EXPECT_LT(nearest, 1e-12) << p["id"];
    else
      EXPECT_LT(nearest_centre, 0.05) << p["id"];
    const auto model = apps::loadObjectArgument(p["id"].get<std::string>(), std::nullopt);
    const auto X = poseFromJson(p["X_WO"], "X_WO");
    EXPECT_NEAR(p["pose_error_m"].get<double>(),
                (X * model.centerOfMass() - X_world * model.centerOfMass()).norm(), 1e-9);
    EXPECT_EQ(p["trials"], 1);
    if (p["status"] == "succeeded") {
      ++succeeded;
      EXPECT_TRUE(p["physics"]["in_bin"].get<bool>());
    }
  }
  EXPECT_EQ(j["picked"], succeeded);
  EXPECT_GE(succeeded, 1);
  EXPECT_EQ(r.code, succeeded == static_cast<int>(truth.size()) ? 0 : 1);
  // --executor sim crops to the cell's table; so does --cell without an executor (it then only plans).
  EXPECT_GT(j["points"]["outside_workspace"].get<int>(), 1000);
  const auto no_executor =
      cli("run " + scene.string() + " --frame 0 --time-limit 0.5 --cell " + apps::defaultCellFile().string());
  ASSERT_EQ(no_executor.code, 0) << no_executor.err;
  const Json planned = Json::parse(no_executor.out);
  EXPECT_EQ(planned["points"]["outside_workspace"], j["points"]["outside_workspace"]);
  EXPECT_EQ(planned["grasps"].size(), truth.size());
}

}  // namespace

namespace {

namespace fs = std::filesystem;

// run RECORDING --executor sim with a library that does not hold the recording's object: the cluster is
// planned on its cloud completed from the one view, matched to the true object nearest the completed
// cloud's centre, and the pick runs on the true object (recording.json's id and pose). Without ground truth
// (a cloud file: the world is the perceived one) an unknown object has nothing to simulate and says so.
TEST(ExecuteCommand, RunPicksAnObjectNobodyModelledOnItsCompletedCloud) {
  const auto dir = fs::temp_directory_path() / ("tipgrasp_unknown_pick_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto sim = cli("simulate-scene --objects box --seed 6 --azimuths -1.57 --out " + dir.string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto r = cli("run " + dir.string() + " --objects key --executor sim --max-trials 1 --time-limit 30");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["picks"].size(), 1u);
  const auto& p = j["picks"][0];
  EXPECT_EQ(p["id"], "unknown");
  EXPECT_EQ(p["world_id"], "box");
  const Json recording = Json::parse(std::ifstream(dir / "recording.json"));
  const auto X_truth = poseFromJson(recording["ground_truth"]["objects"][0]["X_WO"], "X_WO");
  EXPECT_LT((poseFromJson(p["X_WO_world"], "X_WO_world").matrix() - X_truth.matrix()).cwiseAbs().maxCoeff(),
            1e-9);
  // The completed cloud's centre of mass lies near the box's (its planned frame stands on the table).
  EXPECT_LT(p["pose_error_m"].get<double>(), 0.02);
  const auto X_WO = poseFromJson(p["X_WO"], "X_WO");
  EXPECT_NEAR(X_WO.translation().z(), 0.0, 0.01);
  EXPECT_NEAR(X_WO.linear().col(2).z(), 1.0, 0.01);
  EXPECT_TRUE(p["completion"].is_object());
  EXPECT_EQ(p["contacts_observed"].size(), 3u);
  EXPECT_EQ(p["status"], "succeeded") << p.dump().substr(0, 600);
  EXPECT_TRUE(p["physics"]["in_bin"].get<bool>());

  const auto pcd = dir / "frame.pcd";
  perception::writePcd(pcd, perception::Recording::load(dir).readFrame(0));
  const auto perceived = cli("run " + pcd.string() + " --objects key --executor sim --max-trials 1");
  ASSERT_TRUE(perceived.code == 0 || perceived.code == 1) << perceived.err;
  const Json q = Json::parse(perceived.out);
  EXPECT_EQ(q["world"], "perceived");
  for (const auto& e : q["picks"]) EXPECT_EQ(e["status"], "unknown_object");
  fs::remove_all(dir);
}

}  // namespace
