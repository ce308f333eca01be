// `tipgrasp perceive` and `tipgrasp run` end to end on the bundled recordings, checked against the
// recording's ground truth (read here from recording.json, not through the CLI's own evaluation) and the
// frame conventions (X_CH = X_CO X_OH; camera-frame contacts = X_CO applied to object-frame ones).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cli_runner.hpp"
#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/learning/planning_session.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/simulated_scenes.hpp"

namespace {

using namespace tipgrasp;
using tipgrasp::test::cli;
namespace fs = std::filesystem;

std::string scene(const std::string& name) {
  return (apps::dataDirectory() / "scenes" / name).string();
}

TEST(PerceptionCommands, PerceiveFindsTheBundledSceneObjectsWhereTheyAre) {
  const auto r = cli("perceive " + scene("tabletop_b") + " --frame 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_TRUE(j["table"]["normal"].is_array());
  for (const char* stage : {"crop", "downsample", "plane", "cluster", "normals", "recognition", "total"})
    EXPECT_TRUE(j["time_s"].contains(stage)) << stage;
  // Ground truth from the recording itself: X_CO_true = X_WC^-1 X_WO.
  std::ifstream in(fs::path(scene("tabletop_b")) / "recording.json");
  const Json rec = Json::parse(in);
  const Pose X_CW = poseFromJson(rec["frames"][1]["X_WC"], "X_WC").inverse();
  const auto library = apps::loadObjectLibrary({});
  int matched = 0;
  for (const auto& g : rec["ground_truth"]["objects"]) {
    const std::string id = g["id"];
    const Pose X_CO_true = X_CW * poseFromJson(g["X_WO"], "X_WO");
    bool found = false;
    for (const auto& o : j["objects"]) {
      if (o["id"] != id) continue;
      const auto& pts = library.model(id).surfacePoints();
      const double adds = perception::addS(pts.leftCols(std::min<Eigen::Index>(3000, pts.cols())), X_CO_true,
                                           poseFromJson(o["X_CO"], "X_CO"));
      EXPECT_LT(adds, 0.01) << id;
      EXPECT_GT(o["fitness"].get<double>(), 0.9);
      EXPECT_GT(o["points"].get<int>(), 100);
      found = true;
    }
    matched += found;
    EXPECT_TRUE(found) << id;
  }
  EXPECT_EQ(matched, 4);
  EXPECT_EQ(j["ground_truth"]["poses_within_1cm_add_s"], 4);
}

// The bundled cell's workspace is the space over its table (0.9 × 0.8 m centred at the origin, top z = 0):
// from 3 cm below the top to 0.5 m above it. Perceiving with it keeps the scene's four objects, crops what
// lies beyond the table; a cell file that is not there is refused.
TEST(PerceptionCommands, PerceiveWithACellKeepsWhatStandsOverItsTable) {
  const auto cell = kinematics::loadCell(apps::defaultCellFile());
  const auto box = apps::cellWorkspace(cell);
  auto inside = [&](const Eigen::Vector3d& p_W) {
    return ((box.X_WBox.inverse() * p_W).array().abs() <= 0.5 * box.size.array()).all();
  };
  EXPECT_TRUE(inside({0.44, 0.39, 0.01}));
  EXPECT_TRUE(inside({-0.44, -0.39, 0.49}));
  EXPECT_TRUE(inside({0.0, 0.0, -0.029}));
  EXPECT_FALSE(inside({0.46, 0.0, 0.01}));
  EXPECT_FALSE(inside({0.0, 0.41, 0.01}));
  EXPECT_FALSE(inside({0.0, 0.0, -0.031}));
  EXPECT_FALSE(inside({0.0, 0.0, 0.51}));
  EXPECT_TRUE(box.X_WC.isApprox(cell.X_WC));

  const auto r =
      cli("perceive " + scene("tabletop_b") + " --frame 1 --cell " + apps::defaultCellFile().string());
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_GT(j["points"]["outside_workspace"].get<int>(), 1000);
  EXPECT_EQ(j["ground_truth"]["objects_found"], 4);
  EXPECT_EQ(j["ground_truth"]["poses_within_1cm_add_s"], 4);
  EXPECT_NE(cli("perceive " + scene("tabletop_b") + " --cell /nonexistent/cell.json").code, 0);
}

// A five-frame recording of a cereal box sliding (0.1 m/s) and turning (0.5 rad/s) past a still box, in
// `dir` (emptied first); its recording.json.
Json simulateMovingRecording(const fs::path& dir) {
  fs::remove_all(dir);
  const auto sim =
      cli("simulate-scene --objects cheezit,box --seed 4 --azimuths -1.57 --frames-per-view 5 "
          "--move cheezit=0.1,0,0.5 --out " +
          dir.string());
  EXPECT_EQ(sim.code, 0) << sim.err;
  std::ifstream in(dir / "recording.json");
  return Json::parse(in);
}

TEST(PerceptionCommands, PerceiveTracksAnObjectMovingThroughARecording) {
  const auto dir = fs::temp_directory_path() / ("tipgrasp_cli_track_" + std::to_string(::getpid()));
  // Against the recording's own per-frame poses: X_CO_true = X_WC^-1 X_WO(frame).
  const Json rec = simulateMovingRecording(dir);
  const auto r = cli("perceive " + dir.string() + " --objects cheezit,box --track");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["tracking"]["frames"], 5);
  EXPECT_EQ(j["tracking"]["detected"], 1);
  EXPECT_EQ(j["tracking"]["tracked"], 4);
  const auto library = apps::loadObjectLibrary({"cheezit", "box"});
  for (std::size_t f = 0; f < 5; ++f) {
    const auto& frame = j["frames"][f];
    EXPECT_EQ(frame["mode"], f == 0 ? "detected" : "tracked");
    const Pose X_CW = poseFromJson(rec["frames"][f]["X_WC"], "X_WC").inverse();
    ASSERT_EQ(frame["objects"].size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string id = rec["ground_truth"]["objects"][k]["id"];
      const Pose X_CO_true = X_CW * poseFromJson(rec["frames"][f]["X_WO"][k], "X_WO");
      for (const auto& o : frame["objects"]) {
        if (o["id"] != id) continue;
        const Pose X_CO = poseFromJson(o["X_CO"], "X_CO");
        EXPECT_LT(perception::addS(library.model(id).surfacePoints().leftCols(2000), X_CO_true, X_CO), 0.01)
            << id << " frame " << f;
      }
    }
  }
  fs::remove_all(dir);
}

// `run --track` on a recording whose cereal box slides and turns: grasps are planned on the detection frame
// and move with their objects on the tracked ones. Invariant: X_CH(f) = X_CO(f)·X_OH with X_OH of the
// detection's plan. Ground truth: the hand in the true object frame stays where it was planned (within 1.5
// cm and 5°: the tracker's poses are within 1 cm ADD-S). A track over every frame refuses --frame, and a
// pick (--executor) runs on one frame.
TEST(PerceptionCommands, RunTrackMovesEachGraspWithItsObject) {
  const auto dir = fs::temp_directory_path() / ("tipgrasp_cli_run_track_" + std::to_string(::getpid()));
  const Json rec = simulateMovingRecording(dir);
  const auto r = cli("run " + dir.string() + " --objects cheezit,box --track --seed 3 --time-limit 20");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["tracking"]["frames"], 5);
  EXPECT_EQ(j["tracking"]["detected"], 1);
  EXPECT_FALSE(j["tracking"]["plan_ms"].is_null());
  auto trueX_CO = [&](std::size_t f, const std::string& id) {
    for (std::size_t k = 0; k < rec["ground_truth"]["objects"].size(); ++k)
      if (rec["ground_truth"]["objects"][k]["id"] == id)
        return Pose(poseFromJson(rec["frames"][f]["X_WC"], "X_WC").inverse() *
                    poseFromJson(rec["frames"][f]["X_WO"][k], "X_WO"));
    ADD_FAILURE() << id;
    return Pose::Identity();
  };
  const auto& first = j["frames"][0];
  ASSERT_EQ(first["mode"], "detected");
  std::map<std::string, Pose> X_OH, X_TH;  // planned hand in the model frame and in the true object frame
  for (const auto& g : first["grasps"]) {
    if (g["status"] != "found") continue;
    X_OH[g["id"]] = poseFromJson(g["plan"]["X_OH"], "X_OH");
    X_TH[g["id"]] = trueX_CO(0, g["id"]).inverse() * poseFromJson(g["X_CH"], "X_CH");
  }
  ASSERT_EQ(X_OH.size(), 2u) << first["grasps"].dump();
  int followed = 0;
  for (std::size_t f = 1; f < 5; ++f) {
    const auto& frame = j["frames"][f];
    if (frame["mode"] != "tracked") continue;
    for (const auto& g : frame["grasps"]) {
      ASSERT_EQ(g["planned_at_frame"], 0);
      const Pose X_CO = poseFromJson(g["X_CO"], "X_CO"), X_CH = poseFromJson(g["X_CH"], "X_CH");
      EXPECT_TRUE(X_CH.isApprox(X_CO * X_OH.at(g["id"]), 1e-9));
      const Pose X_TH_now = trueX_CO(f, g["id"]).inverse() * X_CH;
      const Pose& X_TH_planned = X_TH.at(g["id"]);
      EXPECT_LT((X_TH_now.translation() - X_TH_planned.translation()).norm(), 0.015) << g["id"] << " " << f;
      EXPECT_LT(Eigen::AngleAxisd(X_TH_now.linear().transpose() * X_TH_planned.linear()).angle(), 0.087)
          << g["id"] << " " << f;
      ++followed;
    }
  }
  EXPECT_GE(followed, 6);  // of 8: two objects on four frames
  EXPECT_EQ(cli("run " + dir.string() + " --track --frame 1").code, 2);
  EXPECT_EQ(cli("run " + dir.string() + " --track --executor sim").code, 2);
  fs::remove_all(dir);
}

TEST(PerceptionCommands, PerceiveReadsCloudFilesAndReportsBadOnes) {
  const auto dir = fs::temp_directory_path() / ("tipgrasp_pcd_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A PCD of a recording frame: no intrinsics, the same objects.
  const auto rec = perception::Recording::load(scene("tabletop_a"));
  perception::writePcd(dir / "frame.pcd", rec.readFrame(0));
  auto r = cli("perceive " + (dir / "frame.pcd").string() + " --json " + (dir / "out.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  Json j = Json::parse(r.out);
  std::vector<std::string> ids;
  for (const auto& o : j["objects"])
    if (o["id"] != "unknown") ids.push_back(o["id"]);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"ball", "box", "rivella"}));
  EXPECT_TRUE(fs::exists(dir / "out.json"));
  // All NaN: an empty result with a reason, exit 0.
  perception::Frame nan = rec.readFrame(0);
  nan.points_C.setConstant(NAN);
  perception::writePcd(dir / "nan.pcd", nan);
  r = cli("perceive " + (dir / "nan.pcd").string());
  ASSERT_EQ(r.code, 0) << r.err;
  j = Json::parse(r.out);
  EXPECT_EQ(j["status"], "no_valid_points");
  EXPECT_TRUE(j["objects"].empty());
  EXPECT_FALSE(j["reason"].get<std::string>().empty());
  // Corrupt or missing input: exit 2 and a message naming the file, never a crash.
  std::ofstream(dir / "bad.pcd") << "VERSION .7\nFIELDS x y z\nSIZE 4 4\n";
  for (const std::string f : {"bad.pcd", "missing.pcd"}) {
    r = cli("perceive " + (dir / f).string());
    EXPECT_EQ(r.code, 2) << f << ": " << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  }
  r = cli("perceive " + scene("tabletop_a") + " --frame 9");
  EXPECT_EQ(r.code, 2) << r.err;
  // The same cloud in millimetres: refused as it is, with the fix named; read with --unit mm.
  perception::Frame mm = rec.readFrame(0);
  mm.points_C *= 1000.0f;
  perception::writePcd(dir / "mm.pcd", mm);
  r = cli("perceive " + (dir / "mm.pcd").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--unit mm"), std::string::npos) << r.err;
  r = cli("perceive " + (dir / "mm.pcd").string() + " --unit mm --objects box,ball,rivella");
  ASSERT_EQ(r.code, 0) << r.err;
  int known = 0;
  const Json mm_report = Json::parse(r.out);
  for (const auto& o : mm_report["objects"]) known += o["id"] != "unknown";
  EXPECT_EQ(known, 3);
  fs::remove_all(dir);
}

TEST(PerceptionCommands, RunPlansOnPerceivedObjectsInBothFrames) {
  const auto r = cli("run " + scene("tabletop_a") + " --time-limit 3 --seed 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["grasps"].size(), j["objects"].size());
  EXPECT_TRUE(j["scene_collisions"].get<bool>());
  int found = 0;
  for (const auto& g : j["grasps"]) {
    if (g["status"] != "found") continue;
    ++found;
    const Pose X_CO = poseFromJson(g["X_CO"], "X_CO"), X_OH = poseFromJson(g["plan"]["X_OH"], "X_OH");
    EXPECT_TRUE(poseFromJson(g["X_CH"], "X_CH").isApprox(X_CO * X_OH, 1e-9));
    ASSERT_EQ(g["contacts_C"].size(), g["plan"]["contacts"].size());
    for (std::size_t i = 0; i < g["contacts_C"].size(); ++i) {
      const Contact c_O = contactFromJson(g["plan"]["contacts"][i], "c_O"),
                    c_C = contactFromJson(g["contacts_C"][i], "c_C");
      EXPECT_LT((X_CO * c_O.p - c_C.p).norm(), 1e-9);
      EXPECT_LT((X_CO.linear() * c_O.n - c_C.n).norm(), 1e-9);
    }
    // The table map was in the validation: its report says so.
    EXPECT_FALSE(g["plan"]["params"]["planner"]["scene"]["obstacles"].is_null());
  }
  EXPECT_GE(found, 2);  // of rivella, box, ball
}

// The real Kinect frames (tests/data/real): the cardboard box, nobody's model, is completed as a box and
// grasped in both, every contact within 1 cm of the fitted box's surface (its faces, the bottom excepted)
// and the hand above the floor.
TEST(PerceptionCommands, RunGraspsTheRealBoxInBothRealFrames) {
  for (const std::string name : {"frame_20121214T142256.068683.pcd", "frame_20121214T142256.332395.pcd"}) {
    // A budget far above the plans' 0.02–0.5 s, so that a loaded or sanitized build is not refused by time.
    const auto r =
        cli("run " + std::string(TIPGRASP_TEST_DATA_DIR) + "/real/" + name + " --seed 1 --time-limit 20");
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = Json::parse(r.out);
    const Eigen::Vector3d up(j["table"]["normal"][0].get<double>(), j["table"]["normal"][1].get<double>(),
                             j["table"]["normal"][2].get<double>());
    const double d = j["table"]["d"].get<double>();
    int boxes = 0;
    for (const auto& g : j["grasps"]) {
      EXPECT_EQ(g["id"], "unknown") << name;
      if (!g.contains("completion") || g["completion"]["method"] != "box") continue;
      ++boxes;
      ASSERT_EQ(g["status"], "found") << name << ": " << g["plan"]["stats"].dump();
      const auto& box = g["completion"]["box_fit"];
      Eigen::Matrix3d axes;
      for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 3; ++i) axes(i, k) = box["axes"][k][i].get<double>();
      const Eigen::Vector3d bottom(box["bottom_center"][0].get<double>(),
                                   box["bottom_center"][1].get<double>(),
                                   box["bottom_center"][2].get<double>());
      const Eigen::Vector3d half(0.5 * box["size_m"][0].get<double>(), 0.5 * box["size_m"][1].get<double>(),
                                 0.5 * box["size_m"][2].get<double>());
      ASSERT_EQ(g["contacts_C"].size(), 3u);
      for (const auto& c : g["contacts_C"]) {
        const Contact c_C = contactFromJson(c, "contact");
        const Eigen::Vector3d p = axes.transpose() * (c_C.p - bottom) - Eigen::Vector3d(0, 0, half.z());
        const Eigen::Vector3d outside = (p.cwiseAbs() - half).cwiseMax(0.0);
        const double to_surface =
            outside.squaredNorm() > 0
                ? outside.norm()
                : std::min({half.x() - std::abs(p.x()), half.y() - std::abs(p.y()), half.z() - p.z()});
        EXPECT_LT(to_surface, 0.01) << name;
      }
      const Pose X_CH = poseFromJson(g["X_CH"], "X_CH");
      EXPECT_GT(up.dot(X_CH.translation()) + d, 0.0) << name;
    }
    EXPECT_EQ(boxes, 1) << name;
  }
}

// The widest opening of the SDH between its thumb and a finger with the pads facing each other (each pad's
// normal within 60° of the other pad, the two normals opposed), over 20 000 seeded configurations, m.
double sdhSpan() {
  const auto hand = apps::loadHand("sdh");
  kinematics::HandData data(hand);
  Rng rng(11);
  double span = 0.0;
  for (int s = 0; s < 20000; ++s) {
    Eigen::VectorXd q(hand.numActuated());
    for (int i = 0; i < hand.numActuated(); ++i)
      q(i) = hand.lowerLimits()(i) + rng.uniform01() * (hand.upperLimits()(i) - hand.lowerLimits()(i));
    const auto tips = kinematics::fingertipContacts(hand, q, data);
    for (std::size_t f : {0u, 2u}) {
      const Eigen::Vector3d d = tips[f].p - tips[1].p;
      if (d.norm() < 1e-6) continue;
      const Eigen::Vector3d u = d.normalized();
      if (tips[1].n.dot(u) > 0.5 && tips[f].n.dot(-u) > 0.5) span = std::max(span, d.norm());
    }
  }
  return span;
}

// An object larger than the hand's span is grasped at a part that fits: a 36 cm tray (a disk 2 cm thick)
// standing on its rim, nobody's model, is grasped across its thickness near the rim, every contact within 1
// cm of its true surface (the cylinder about its mesh frame's z axis). Fails if the mirror completes it
// deeper than its seen top (the deepest plane puts its back 4.6 cm behind its front, contacts 3.6 cm off).
TEST(PerceptionCommands, RunGraspsAnObjectLargerThanTheHandsSpanAtAPartThatFits) {
  const double span = sdhSpan(), radius = 0.18, half_thickness = 0.01;
  std::printf("SDH span (pads facing): %.3f m, the tray %.2f m\n", span, 2 * radius);
  ASSERT_LT(span, 2 * radius);
  perception::SimulatedScene scene;
  perception::SimulatedObject tray;
  tray.id = "tray";
  tray.mesh = std::make_shared<TriangleMesh>(grasping::makeFrustum(radius, radius, 2 * half_thickness, 96));
  tray.X_WO =
      Pose(Eigen::Translation3d(0, 0, radius) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  scene.objects.push_back(tray);
  const auto dir = fs::temp_directory_path() / ("tipgrasp_tray_" + std::to_string(::getpid()));
  const learning::PlanningSession session(apps::loadHand("sdh"), grasping::defaultCacheDirectory());
  const auto library = apps::loadObjectLibrary({"rivella"});
  apps::RunOptions o;
  // Ended by restarts, not by time: a sanitized build on a loaded machine plans the same grasps. Seed 2 needs
  // 1738 restarts (2.6 s in Release), seed 1 856.
  o.planner.termination.time_limit = 600;
  o.planner.termination.max_restarts = 4000;
  int grasped = 0;
  for (const std::uint64_t seed : {1u, 2u}) {
    fs::remove_all(dir);
    Rng rng(seed);
    perception::SimulatedRecordingOptions ro;
    ro.azimuths = {-1.57 + 0.3 * static_cast<double>(seed)};
    const auto rec = perception::writeSimulatedRecording(dir, scene, ro, rng);
    const Json j = apps::runSource(dir.string(), session, library, o);
    ASSERT_EQ(j["grasps"].size(), 1u) << seed;
    const auto& g = j["grasps"][0];
    EXPECT_EQ(g["id"], "unknown");
    if (g["status"] != "found") continue;
    ++grasped;
    const Pose X_OC = tray.X_WO.inverse() * rec.frames[0].X_WC;
    for (const auto& c : g["contacts_C"]) {
      const Eigen::Vector3d p = X_OC * contactFromJson(c, "contact").p;
      const double radial = std::hypot(p.x(), p.y()) - radius, axial = std::abs(p.z()) - half_thickness;
      const double to_surface = (radial > 0 || axial > 0)
                                    ? std::hypot(std::max(radial, 0.0), std::max(axial, 0.0))
                                    : std::min(-radial, -axial);
      EXPECT_LT(to_surface, 0.01) << seed << " " << p.transpose() << " " << g["completion"].dump();
    }
  }
  EXPECT_EQ(grasped, 2);
  fs::remove_all(dir);
}

TEST(PerceptionCommands, RunKeepsObjectsOutsideTheLibraryAsClouds) {
  const auto r = cli("run " + scene("tabletop_c") + " --time-limit 0.5 --seed 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  int unknown = 0;
  for (const auto& g : j["grasps"]) {
    EXPECT_TRUE(g.contains("status"));
    if (g["id"] != "unknown") continue;
    // The pen is not in the default library: planned on its completed cloud in a frame standing on the
    // table under it: z along the table's normal, the origin on the table plane (n·p + d = 0).
    ++unknown;
    EXPECT_NE(g["frame"].get<std::string>().find("table frame"), std::string::npos);
    const Pose X_CO = poseFromJson(g["X_CO"], "X_CO");
    const Eigen::Vector3d n(j["table"]["normal"][0].get<double>(), j["table"]["normal"][1].get<double>(),
                            j["table"]["normal"][2].get<double>());
    EXPECT_NEAR(X_CO.linear().col(2).dot(n), 1.0, 1e-9);
    EXPECT_NEAR(n.dot(X_CO.translation()) + j["table"]["d"].get<double>(), 0.0, 1e-9);
    EXPECT_LT((X_CO.linear().transpose() * X_CO.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
  EXPECT_EQ(unknown, 1);
}

}  // namespace
