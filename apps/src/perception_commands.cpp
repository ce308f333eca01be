#include "tipgrasp/apps/perception_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/frame_source.hpp"

namespace tipgrasp::apps {

std::vector<std::string> defaultLibraryObjects() {
  return {"rivella", "box", "jug", "ball", "glue", "crayola", "cheezit", "toblerone"};
}

perception::ObjectLibrary loadObjectLibrary(const std::vector<std::string>& names,
                                            const perception::RecognitionOptions& options,
                                            const std::vector<std::string>& user_models) {
  const auto catalog = grasping::ObjectCatalog::load(catalogPath());
  std::vector<perception::UserModel> models;
  for (const auto& m : user_models) models.push_back(perception::parseUserModel(m));
  return perception::ObjectLibrary::build(catalog, names.empty() ? defaultLibraryObjects() : names, options,
                                          models);
}

Json simulateScene(const SimulateSceneOptions& o) {
  const auto catalog = grasping::ObjectCatalog::load(catalogPath());
  Rng rng(o.seed);
  const auto scene = perception::makeTabletopScene(catalog, o.objects, o.placement, rng);
  const auto rec = perception::writeSimulatedRecording(o.out_dir, scene, o.recording, rng);
  Json objects = Json::array();
  for (const auto& g : rec.objects)
    objects.push_back(Json{{"id", g.id}, {"label", g.label}, {"X_WO", toJson(g.X_WO)}});
  return Json{{"recording", o.out_dir.string()},
              {"frames", rec.frames.size()},
              {"seed", o.seed},
              {"moving_objects", o.recording.motions.size()},
              {"intrinsics", rec.intrinsics.toJson()},
              {"noise",
               {{"enabled", o.recording.noise.enabled},
                {"axial_sigma_m", "0.0012 + 0.0019 (z - 0.4)^2"},
                {"lateral_sigma_px", o.recording.noise.lateral_sigma_px},
                {"disparity_step_px", o.recording.noise.disparity_step_px},
                {"range_m", {o.recording.noise.min_range, o.recording.noise.max_range}}}},
              {"objects", objects}};
}

namespace {
// The model points ADD-S is scored on: every 10th of the library model's surface samples.
Eigen::Matrix3Xd scoringPoints(const perception::ObjectLibrary& library, const std::string& id) {
  const auto& model = library.model(id).surfacePoints();
  Eigen::Matrix3Xd sub(3, (model.cols() + 9) / 10);
  for (Eigen::Index i = 0; i < sub.cols(); ++i) sub.col(i) = model.col(10 * i);
  return sub;
}
}  // namespace

perception::WorkspaceBox cellWorkspace(const kinematics::Cell& cell, double height) {
  requireOption(height > 0.0 && std::isfinite(height), "cellWorkspace height", "m > 0", height);
  constexpr double kBelowTop = 0.03;  // m: the table top's points with the sensor's noise
  perception::WorkspaceBox box;
  const Pose& X_WT = cell.table.X_WBox;
  const double top = 0.5 * cell.table.size.z();  // the top face in the table box's frame
  box.X_WBox = X_WT * Eigen::Translation3d(0.0, 0.0, top + 0.5 * (height - kBelowTop));
  box.size = Eigen::Vector3d(cell.table.size.x(), cell.table.size.y(), height + kBelowTop);
  box.X_WC = cell.X_WC;
  return box;
}

Json evaluateFrame(const perception::Recording& rec, std::size_t frame,
                   const perception::PerceptionResult& result, const perception::ObjectLibrary& library) {
  Json objects = Json::array();
  const bool have_labels = frame < rec.frames.size() && !rec.frames[frame].labels.empty();
  const auto& clusters = result.segmentation.clusters;
  std::vector<std::set<int>> cluster_pixels;
  for (const auto& c : clusters) cluster_pixels.emplace_back(c.pixels.begin(), c.pixels.end());
  perception::LabelImage labels;
  if (have_labels) labels = rec.readLabels(frame);
  int correct = 0, found = 0;
  std::vector<char> used(clusters.size(), 0);
  const Pose X_CW = rec.frames[frame].X_WC.inverse();
  for (std::size_t gi = 0; gi < rec.objects.size(); ++gi) {
    const auto& g = rec.objects[gi];
    Json row{{"id", g.id}, {"label", g.label}};
    // The cluster that overlaps the object's pixels most.
    double best_iou = 0;
    int best = -1;
    if (have_labels) {
      std::set<int> truth;
      for (std::size_t i = 0; i < labels.data.size(); ++i)
        if (labels.data[i] == g.label) truth.insert(static_cast<int>(i));
      row["pixels"] = truth.size();
      for (std::size_t k = 0; k < clusters.size(); ++k) {
        std::size_t inter = 0;
        for (int p : cluster_pixels[k]) inter += truth.count(p);
        const std::size_t uni = truth.size() + cluster_pixels[k].size() - inter;
        const double iou = uni ? static_cast<double>(inter) / uni : 0.0;
        if (iou > best_iou && !used[k]) {
          best_iou = iou;
          best = static_cast<int>(k);
        }
      }
    }
    row["iou"] = best_iou;
    if (best >= 0 && best_iou > 0.5) {
      used[static_cast<std::size_t>(best)] = 1;
      ++found;
      const auto& rec_o = result.objects[static_cast<std::size_t>(best)].recognition;
      row["cluster"] = best;
      row["recognized_as"] = rec_o.id;
      if (rec_o.id == g.id) {
        const double adds =
            perception::addS(scoringPoints(library, g.id), X_CW * rec.objectPose(frame, gi), rec_o.X_CO);
        row["add_s_cm"] = 100 * adds;
        if (adds < 0.01) ++correct;
      } else {
        row["add_s_cm"] = nullptr;
      }
    } else {
      row["recognized_as"] = nullptr;
      row["add_s_cm"] = nullptr;
    }
    objects.push_back(row);
  }
  return Json{{"objects_present", rec.objects.size()},
              {"objects_found", found},
              {"clusters", clusters.size()},
              {"poses_within_1cm_add_s", correct},
              {"objects", objects}};
}

Json evaluateTrackedFrame(const perception::Recording& rec, std::size_t frame,
                          const perception::TrackingResult& result,
                          const perception::ObjectLibrary& library) {
  Json objects = Json::array();
  int correct = 0;
  const Pose X_CW = rec.frames[frame].X_WC.inverse();
  for (std::size_t k = 0; k < rec.objects.size(); ++k) {
    const auto& g = rec.objects[k];
    Json row{{"id", g.id}, {"tracked", false}, {"add_s_cm", nullptr}};
    double best = std::numeric_limits<double>::infinity();
    for (const auto& o : result.objects) {
      if (o.id != g.id) continue;
      best = std::min(
          best, perception::addS(scoringPoints(library, g.id), X_CW * rec.objectPose(frame, k), o.X_CO));
    }
    if (std::isfinite(best)) {
      row["tracked"] = true;
      row["add_s_cm"] = 100 * best;
      correct += best < 0.01;
    }
    objects.push_back(row);
  }
  return Json{{"objects", objects}, {"poses_within_1cm_add_s", correct}};
}

namespace {

using Clock = std::chrono::steady_clock;

std::unique_ptr<perception::FrameSource> open(const std::string& source, const PerceiveOptions& o) {
  return perception::openFrameSource(source, o.topic, o.cloud_unit_scale);
}

Json medianAndMax(std::vector<double> ms) {
  if (ms.empty()) return nullptr;
  std::sort(ms.begin(), ms.end());
  return Json{{"median", ms[ms.size() / 2]}, {"max", ms.back()}};
}

// One frame read from a source and put through the tracker, with the tracker's report ("frame_index",
// "timestamp", "read_s": seconds to read it).
struct TrackedFrame {
  TrackedFrame(perception::Frame f, perception::ObjectTracker& tracker)
      : frame(std::move(f)), result(tracker.update(frame)), report(perception::toJson(result)) {}
  perception::Frame frame;
  perception::TrackingResult result;
  Json report;
};
std::optional<TrackedFrame> nextTrackedFrame(perception::FrameSource& src, perception::ObjectTracker& tracker,
                                             std::size_t index) {
  const auto t0 = Clock::now();
  auto frame = src.next();
  if (!frame) return std::nullopt;
  const double read_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::optional<TrackedFrame> out;
  out.emplace(std::move(*frame), tracker);
  out->report["frame_index"] = index;
  out->report["timestamp"] = out->frame.timestamp;
  out->report["read_s"] = read_s;
  return out;
}

// perceiveSource with the tracker: per frame the tracker's report; a summary of the modes and times.
Json trackSource(perception::FrameSource& src, const perception::Recording* rec,
                 const perception::ObjectLibrary& library, const PerceiveOptions& o) {
  perception::PerceptionOptions detection = o.pipeline;
  detection.build_scene_map = false;  // tracking reports poses; `run` builds the map it plans with
  perception::ObjectTracker tracker(library, detection, o.tracking);
  Json frames = Json::array();
  std::vector<double> tracked_ms, detected_ms;
  for (std::size_t i = 0;; ++i) {
    auto tracked = nextTrackedFrame(src, tracker, i);
    if (!tracked) break;
    const auto& result = tracked->result;
    Json& report = tracked->report;
    if (rec && !rec->objects.empty()) report["ground_truth"] = evaluateTrackedFrame(*rec, i, result, library);
    const double total_ms = 1000 * result.stage_seconds.back().second;
    (result.mode == perception::TrackingResult::Mode::Tracked ? tracked_ms : detected_ms).push_back(total_ms);
    frames.push_back(report);
  }
  return Json{{"source", src.describe()},
              {"frames", frames},
              {"tracking",
               {{"frames", frames.size()},
                {"detected", detected_ms.size()},
                {"tracked", tracked_ms.size()},
                {"tracked_ms", medianAndMax(tracked_ms)},
                {"detected_ms", medianAndMax(detected_ms)}}}};
}

}  // namespace

Json perceiveSource(const std::string& source, const perception::ObjectLibrary& library,
                    const PerceiveOptions& o) {
  auto src = open(source, o);
  // A recording's ground truth, from the recording the source already loaded.
  const auto* recording_source = dynamic_cast<const perception::RecordingSource*>(src.get());
  const perception::Recording* rec = recording_source ? &recording_source->recording() : nullptr;
  if (o.track && (o.frame || !o.map_file.empty()))
    throw InvalidArgument(describeMismatch("perceive --track",
                                           "every frame of the source, no --frame or --map",
                                           o.frame ? "--frame " + std::to_string(*o.frame) : "--map"));
  if (o.track) return trackSource(*src, rec, library, o);
  Json frames = Json::array();
  std::size_t index = 0;
  bool map_written = false;
  while (auto frame = src->next()) {
    const std::size_t i = index++;
    if (o.frame && *o.frame != i) continue;
    const auto result = perception::perceive(*frame, &library, o.pipeline);
    Json report = perception::toJson(result);
    report["frame_index"] = i;
    report["timestamp"] = frame->timestamp;
    if (rec && !rec->objects.empty()) report["ground_truth"] = evaluateFrame(*rec, i, result, library);
    if (!o.map_file.empty() && !map_written && result.scene_map) {
      result.scene_map->save(o.map_file);
      report["scene_map_file"] = o.map_file.string();
      map_written = true;
    }
    frames.push_back(report);
  }
  if (o.frame && frames.empty())
    throw InvalidArgument(describeMismatch("perceive --frame", "a frame index below " + std::to_string(index),
                                           std::to_string(*o.frame)));
  if (frames.size() == 1) {
    Json out = frames[0];
    out["source"] = src->describe();
    return out;
  }
  return Json{{"source", src->describe()}, {"frames", frames}};
}

SourceFrame readSourceFrame(const std::string& source, const PerceiveOptions& o, const std::string& command) {
  SourceFrame out;
  out.source = open(source, o);
  std::optional<perception::Frame> frame;
  for (; (frame = out.source->next()); ++out.index)
    if (!o.frame || *o.frame == out.index) break;
  if (!frame)
    throw InvalidArgument(
        describeMismatch(command + " " + source,
                         "a frame" + (o.frame ? " with index " + std::to_string(*o.frame) : std::string()),
                         "a source with " + std::to_string(out.index) + " frames"));
  out.frame = std::move(*frame);
  const auto* recording = dynamic_cast<const perception::RecordingSource*>(out.source.get());
  out.recording = recording ? &recording->recording() : nullptr;
  return out;
}

namespace {

// A cluster as seen, as a completion that inferred nothing.
perception::CompletedShape observedOnly(const perception::Cluster& cluster) {
  perception::CompletedShape c;
  c.points_C = cluster.points_C;
  c.normals_C = cluster.normals_C;
  c.num_observed = cluster.points_C.cols();
  return c;
}

// The frame an unknown object's cloud is planned in, like a catalog model standing on the table: its
// origin on the table under the points' centroid, z up along the table's normal, x horizontal away from the
// camera.
Pose tableFrameUnder(const Eigen::Matrix3Xd& points_C, const perception::TablePlane& table) {
  const Eigen::Vector3d up = table.normal.normalized(), centroid = points_C.rowwise().mean();
  Eigen::Vector3d away = centroid - centroid.dot(up) * up;
  if (away.norm() < 1e-9) away = up.unitOrthogonal();  // looking straight down
  away.normalize();
  Pose X_CO = Pose::Identity();
  X_CO.linear().col(0) = away;
  X_CO.linear().col(1) = up.cross(away);
  X_CO.linear().col(2) = up;
  X_CO.translation() = centroid - table.distance(centroid) * up;
  return X_CO;
}

}  // namespace

PlanningTarget::PlanningTarget(const perception::PerceptionResult& perceived, std::size_t k,
                               const perception::Frame& frame, const perception::ObjectLibrary& library,
                               const learning::PlanningSession& session, const RunOptions& o) {
  const auto& rec = perceived.objects.at(k).recognition;
  if (rec.id != "unknown") {
    library_model_ = &library.model(rec.id);
    X_CO_ = rec.X_CO;
    hfts_ = session.hfts(*library_model_);
    return;
  }
  const auto& cluster = perceived.segmentation.clusters.at(perceived.objects[k].cluster);
  const auto& table = perceived.segmentation.table;
  completed_ = o.complete_shapes && table
                   ? perception::completeByMirroring(cluster, *table, frame, o.completion)
                   : observedOnly(cluster);
  if (table) X_CO_ = tableFrameUnder(completed_->points_C, *table);
  const Pose X_OC = X_CO_.inverse();
  grasping::ObjectModelOptions cloud_options;
  cloud_options.observed.resize(static_cast<std::size_t>(completed_->points_C.cols()));
  for (Eigen::Index i = 0; i < completed_->points_C.cols(); ++i)
    cloud_options.observed[static_cast<std::size_t>(i)] = completed_->observed(i);
  cloud_ = grasping::ObjectModel::fromCloud("cluster" + std::to_string(k), X_OC * completed_->points_C,
                                            X_OC.linear() * completed_->normals_C, cloud_options);
  hfts_ = grasping::Hfts::build(*cloud_);
}

Json PlanningTarget::contactsObserved(const std::vector<Contact>& contacts) const {
  if (!completed_) return nullptr;
  Json out = Json::array();
  for (const auto& c : contacts) {
    Eigen::Index nearest = 0;
    (completed_->points_C.colwise() - X_CO_ * c.p).colwise().squaredNorm().minCoeff(&nearest);
    out.push_back(completed_->observed(nearest));
  }
  return out;
}

PlannedObject planPerceivedObject(const perception::PerceptionResult& result, std::size_t k,
                                  const perception::Frame& frame, const learning::PlanningSession& session,
                                  const perception::ObjectLibrary& library, const RunOptions& o, Rng& rng) {
  const auto& rec = result.objects.at(k).recognition;
  PlannedObject out;
  Json& g = out.report;
  g = Json{{"object", k}, {"id", rec.id}};
  try {
    const PlanningTarget target(result, k, frame, library, session, o);
    const grasping::ObjectModel* object = &target.model();
    const Pose X_CO = target.X_CO();
    if (target.unknown()) {
      g["frame"] =
          "object: the unknown object's table frame (origin on the table under its completed "
          "cloud's centroid, z up, x away from the camera), metres";
      g["completion"] = perception::toJson(*target.completed());
    } else {
      g["frame"] = "object: model file coordinates, metres";
    }
    grasping::PlannerOptions popts = o.planner;
    if (o.scene_collisions && result.scene_map)
      popts.scene.obstacles =
          std::make_shared<grasping::SceneObstacles>(result.scene_map->obstaclesFor(k, X_CO));
    const learning::SessionPlan plan = session.plan(*object, target.hfts(), popts, rng);
    Json r = planReport(session, *object, plan, popts, o.seed);
    g["status"] = r["status"];
    g["X_CO"] = toJson(X_CO);
    if (plan.result.found()) {
      out.X_OH = plan.result.X_OH;
      g["X_CH"] = toJson(Pose(X_CO * plan.result.X_OH));
      Json contacts_C = Json::array();
      for (const auto& c : plan.result.contacts) contacts_C.push_back(toJson(transform(X_CO, c)));
      g["contacts_C"] = contacts_C;
      if (target.unknown()) g["contacts_observed"] = target.contactsObserved(plan.result.contacts);
    }
    g["plan"] = r;
  } catch (const Error& e) {
    g["status"] = "unplannable";
    g["reason"] = e.what();
  }
  return out;
}

namespace {

// A tracked frame's grasps: each tracked object's grasp from the last detection, moved with its pose. The
// tracker keeps the detection's library objects in their order, so the i-th tracked object is the i-th
// library object of the detection.
Json followGrasps(const perception::TrackingResult& tracked, const std::vector<PlannedObject>& planned,
                  std::size_t planned_at) {
  Json grasps = Json::array();
  for (std::size_t i = 0; i < tracked.objects.size() && i < planned.size(); ++i) {
    const auto& t = tracked.objects[i];
    Json g{{"object", i},
           {"id", t.id},
           {"status", planned[i].report["status"]},
           {"X_CO", toJson(t.X_CO)},
           {"planned_at_frame", planned_at}};
    if (planned[i].X_OH) g["X_CH"] = toJson(Pose(t.X_CO * *planned[i].X_OH));
    grasps.push_back(g);
  }
  return grasps;
}

}  // namespace

Json runTrackedSource(const std::string& source, const learning::PlanningSession& session,
                      const perception::ObjectLibrary& library, const RunOptions& o) {
  if (o.perceive.frame)
    throw InvalidArgument(describeMismatch("run --track", "every frame of the source, no --frame",
                                           "--frame " + std::to_string(*o.perceive.frame)));
  auto src = open(source, o.perceive);
  const auto* recording_source = dynamic_cast<const perception::RecordingSource*>(src.get());
  const perception::Recording* rec = recording_source ? &recording_source->recording() : nullptr;
  perception::PerceptionOptions detection = o.perceive.pipeline;
  detection.build_scene_map = true;  // the plans on detection frames check the scene
  perception::ObjectTracker tracker(library, detection, o.perceive.tracking);
  Rng rng(o.seed);
  std::vector<PlannedObject> planned;  // the last detection's library objects, in the tracker's order
  std::size_t planned_at = 0;
  Json frames = Json::array();
  std::vector<double> tracked_ms, detected_ms, plan_ms;
  for (std::size_t i = 0;; ++i) {
    auto tracked = nextTrackedFrame(*src, tracker, i);
    if (!tracked) break;
    const auto& result = tracked->result;
    const auto* frame = &tracked->frame;
    Json& report = tracked->report;
    if (result.mode == perception::TrackingResult::Mode::Detected) {
      const auto p0 = Clock::now();
      Json grasps = Json::array();
      planned.clear();
      planned_at = i;
      for (std::size_t k = 0; k < result.detection->objects.size(); ++k) {
        auto g = planPerceivedObject(*result.detection, k, *frame, session, library, o, rng);
        grasps.push_back(g.report);
        if (result.detection->objects[k].recognition.id != "unknown") planned.push_back(std::move(g));
      }
      report["grasps"] = grasps;
      report["plan_s"] = std::chrono::duration<double>(Clock::now() - p0).count();
      plan_ms.push_back(1000 * report["plan_s"].get<double>());
      detected_ms.push_back(1000 * result.stage_seconds.back().second);
    } else {
      report["grasps"] = followGrasps(result, planned, planned_at);
      tracked_ms.push_back(1000 * result.stage_seconds.back().second);
    }
    if (rec && !rec->objects.empty()) report["ground_truth"] = evaluateTrackedFrame(*rec, i, result, library);
    frames.push_back(report);
  }
  return Json{{"source", src->describe()},
              {"frames", frames},
              {"scene_collisions", o.scene_collisions},
              {"tracking",
               {{"frames", frames.size()},
                {"detected", detected_ms.size()},
                {"tracked", tracked_ms.size()},
                {"tracked_ms", medianAndMax(tracked_ms)},
                {"detected_ms", medianAndMax(detected_ms)},
                {"plan_ms", medianAndMax(plan_ms)}}}};
}

Json runSource(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, const RunOptions& o) {
  if (o.perceive.track) return runTrackedSource(source, session, library, o);
  const auto sf = readSourceFrame(source, o.perceive, "run");
  perception::PerceptionOptions popt = o.perceive.pipeline;
  popt.build_scene_map = true;
  const auto result = perception::perceive(sf.frame, &library, popt);
  Json report = perception::toJson(result);
  report["source"] = sf.source->describe();
  report["frame_index"] = sf.index;
  Json grasps = Json::array();
  Rng rng(o.seed);
  for (std::size_t k = 0; k < result.objects.size(); ++k)
    grasps.push_back(planPerceivedObject(result, k, sf.frame, session, library, o, rng).report);
  report["grasps"] = grasps;
  report["scene_collisions"] = o.scene_collisions;
  return report;
}

}  // namespace tipgrasp::apps
