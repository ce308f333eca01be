// Tracking library objects from frame to frame: point-to-plane ICP against a known pose (the model's own
// points), and the tracker on simulated recordings scored by ADD-S against the per-frame ground truth: an
// object that slides and turns, a camera that moves, an object that jumps (the track is lost and detection
// takes over).
#include <gtest/gtest.h>

#include "perception_test_support.hpp"
#include "tipgrasp/perception/frame_source.hpp"
#include "tipgrasp/perception/recording.hpp"
#include "tipgrasp/perception/tracking.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

const ObjectLibrary& library() {
  static const auto lib = ObjectLibrary::build(test::catalog(), {"rivella", "box", "cheezit", "crayola"});
  return lib;
}

double addSOf(const std::string& id, const Pose& X_CO_true, const Pose& X_CO) {
  const auto& pts = library().model(id).surfacePoints();
  return addS(pts.leftCols(std::min<Eigen::Index>(1500, pts.cols())), X_CO_true, X_CO);
}

PerceptionOptions detectionOptions() {
  PerceptionOptions o;
  o.build_scene_map = false;
  return o;
}

TEST(RegisterToModel, RecoversAPerturbedPoseFromTheModelsOwnCameraFacingPoints) {
  const auto& model = library().model("cheezit");
  Pose X_CO = Pose::Identity();
  X_CO.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  X_CO.translation() = Eigen::Vector3d(0.05, -0.02, 0.8);
  // The samples whose normals face the camera (at the origin), as a depth sensor would see them.
  std::vector<Eigen::Vector3d> seen;
  for (Eigen::Index i = 0; i < model.surfacePoints().cols(); i += 3) {
    const Eigen::Vector3d p = X_CO * model.surfacePoints().col(i);
    if ((X_CO.linear() * model.surfaceNormals().col(i)).dot(-p) > 0.2 * p.norm()) seen.push_back(p);
  }
  ASSERT_GT(seen.size(), 200u);
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(seen.size()));
  for (std::size_t k = 0; k < seen.size(); ++k) points.col(static_cast<Eigen::Index>(k)) = seen[k];
  Pose start = X_CO;
  start.translation() += Eigen::Vector3d(0.008, -0.006, 0.005);
  start.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d(1, -1, 0.5).normalized()) * X_CO.linear();
  const TrackedObject t = registerToModel(model, points, start);
  // ADD (not ADD-S): every model point back where it was, to well under the 3 mm sample spacing.
  const Eigen::Matrix3Xd truth = X_CO * model.surfacePoints(), got = t.X_CO * model.surfacePoints();
  EXPECT_LT((truth - got).colwise().norm().maxCoeff(), 1.5e-3);
  EXPECT_GT(t.fitness, 0.99);
  EXPECT_EQ(t.points, static_cast<int>(seen.size()));
  // From the start pose the same points are several millimetres off.
  const Eigen::Matrix3Xd before = start * model.surfacePoints();
  EXPECT_GT((truth - before).colwise().norm().maxCoeff(), 8e-3);
}

// A recording of `names` from the azimuths, `frames` frames each, with `motion`; its velocity turned in the
// table plane to point away from the other objects (so that nothing passes through anything).
Recording movingRecording(const std::string& name, const std::vector<std::string>& names, std::uint64_t seed,
                          ObjectMotion motion, int frames, std::vector<double> azimuths = {-1.57}) {
  const auto dir = test::tempDir(name);
  Rng rng(seed);
  const auto scene = makeTabletopScene(test::catalog(), names, {}, rng);
  Eigen::Vector3d others = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < scene.objects.size(); ++k)
    if (k != motion.object) others += scene.objects[k].X_WO.translation() / (scene.objects.size() - 1.0);
  Eigen::Vector3d away = scene.objects[motion.object].X_WO.translation() - others;
  away.z() = 0;
  motion.velocity_W = motion.velocity_W.norm() * away.normalized();
  SimulatedRecordingOptions o;
  o.azimuths = std::move(azimuths);
  o.frames_per_view = frames;
  o.motions = {motion};
  return writeSimulatedRecording(dir, scene, o, rng);
}

// Runs the tracker over the recording; per frame the worst ADD-S over the ground-truth objects (each matched
// by id; infinity if one is missing).
struct Replay {
  std::vector<TrackingResult> results;
  std::vector<double> worst_adds;
};
Replay replay(const Recording& rec, const TrackingOptions& to = {}) {
  ObjectTracker tracker(library(), detectionOptions(), to);
  Replay out;
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    const Frame f = rec.readFrame(i);
    out.results.push_back(tracker.update(f));
    double worst = 0;
    for (std::size_t k = 0; k < rec.objects.size(); ++k) {
      const Pose X_CO_true = rec.frames[i].X_WC.inverse() * rec.objectPose(i, k);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& o : out.results.back().objects)
        if (o.id == rec.objects[k].id) best = std::min(best, addSOf(o.id, X_CO_true, o.X_CO));
      worst = std::max(worst, best);
    }
    out.worst_adds.push_back(worst);
  }
  return out;
}

TEST(ObjectTracker, FollowsASlidingTurningObjectWithinOneCentimetreAddSOnEveryFrame) {
  ObjectMotion m;
  m.object = 0;
  m.velocity_W = Eigen::Vector3d(0.12, 0.05, 0);  // m/s: 4.3 mm per frame at 30 Hz
  m.yaw_rate = 0.8;                               // rad/s
  const auto rec = movingRecording("track_slide", {"cheezit", "rivella"}, 31, m, 14);
  // The ground truth moves: the cereal box ends 5 cm and 0.35 rad from where it started.
  const Eigen::Vector3d moved = rec.objectPose(13, 0).translation() - rec.objectPose(0, 0).translation();
  EXPECT_NEAR(moved.norm(), 0.13 * 13 / 30.0, 0.005);
  const Replay r = replay(rec);
  ASSERT_EQ(r.results.front().mode, TrackingResult::Mode::Detected);
  EXPECT_EQ(r.results.front().reason, "first frame");
  int tracked = 0;
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    EXPECT_LT(r.worst_adds[i], 0.01) << "frame " << i << " " << r.results[i].reason;
    tracked += r.results[i].mode == TrackingResult::Mode::Tracked;
  }
  EXPECT_EQ(tracked, 13);
  // Holding the first frame's pose would be more than 1 cm off by the end: the test can fail.
  const Pose X_CW = rec.frames[13].X_WC.inverse();
  EXPECT_GT(addSOf("cheezit", X_CW * rec.objectPose(13, 0),
                   r.results.front().objects.front().id == "cheezit" ? r.results.front().objects.front().X_CO
                                                                     : r.results.front().objects.back().X_CO),
            0.02);
}

TEST(ObjectTracker, FollowsTheSceneWhenTheCameraMovesUsingItsPose) {
  // Three views 0.6 rad apart: the recording's X_WC carries the motion, the objects stand still.
  ObjectMotion none;
  const auto rec = movingRecording("track_views", {"box", "crayola"}, 32, none, 2, {-2.2, -1.6, -1.0});
  const Replay r = replay(rec);
  ASSERT_EQ(r.results.size(), 6u);
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    EXPECT_LT(r.worst_adds[i], 0.01) << "frame " << i;
    if (i > 0) {
      EXPECT_EQ(r.results[i].mode, TrackingResult::Mode::Tracked) << r.results[i].reason;
    }
  }
}

TEST(ObjectTracker, LosesAJumpingObjectAndDetectsItAgain) {
  // 0.15 m in a frame (4.5 m/s): far beyond the crop around the predicted pose.
  ObjectMotion m;
  m.object = 1;
  m.velocity_W = Eigen::Vector3d(0, 4.5, 0);
  const auto rec = movingRecording("track_jump", {"rivella", "box"}, 33, m, 2);
  TrackingOptions to;
  to.predict_velocity = false;
  const Replay r = replay(rec, to);
  ASSERT_EQ(r.results.size(), 2u);
  EXPECT_EQ(r.results[1].mode, TrackingResult::Mode::Detected);
  EXPECT_EQ(r.results[1].reason.rfind("track lost: box", 0), 0u) << r.results[1].reason;
  EXPECT_LT(r.worst_adds[0], 0.01);
  EXPECT_LT(r.worst_adds[1], 0.01);
}

}  // namespace
