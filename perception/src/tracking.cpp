#include "tipgrasp/perception/tracking.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace tipgrasp::perception {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The plane n_A·p_A + d_A = 0 of frame A expressed in frame B.
TablePlane planeIn(const Pose& X_BA, const TablePlane& plane_A) {
  TablePlane b;
  b.normal = X_BA.linear() * plane_A.normal;
  b.d = plane_A.d - b.normal.dot(X_BA.translation());
  return b;
}

// The pixel rectangle [u0, u1) × [v0, v1) that the box [lo, hi] (object frame) under X_CO projects into, or
// nothing when a corner lies behind the camera.
struct PixelWindow {
  int u0, u1, v0, v1;
};
std::optional<PixelWindow> projectBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Pose& X_CO,
                                      const CameraIntrinsics& K) {
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                                 (c & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d p = X_CO * corner;
    if (p.z() < 0.05) return std::nullopt;
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  PixelWindow w;
  w.u0 = std::clamp(static_cast<int>(std::floor(umin)), 0, K.width);
  w.u1 = std::clamp(static_cast<int>(std::ceil(umax)) + 1, 0, K.width);
  w.v0 = std::clamp(static_cast<int>(std::floor(vmin)), 0, K.height);
  w.v1 = std::clamp(static_cast<int>(std::ceil(vmax)) + 1, 0, K.height);
  return w;
}

// Another tracked object at its predicted pose: a point inside its bounding box (grown by 3 mm) that lies
// nearer its surface than the tracked model's belongs to it (an object passing in front of another).
struct Neighbour {
  const grasping::ObjectModel* model;
  Pose X_OC;
};
double surfaceDistance(const grasping::ObjectModel& model, const Eigen::Vector3d& p_O) {
  return (p_O - model.surfacePoints().col(model.nearestSurfaceSample(p_O))).norm();
}
bool belongsToNeighbour(const Eigen::Vector3d& p_C, const grasping::ObjectModel& model,
                        const Eigen::Vector3d& q_O, const std::vector<Neighbour>& neighbours) {
  for (const auto& nb : neighbours) {
    const Eigen::Vector3d q = nb.X_OC * p_C;
    if ((q.array() < nb.model->boundingBoxMin().array() - 0.003).any() ||
        (q.array() > nb.model->boundingBoxMax().array() + 0.003).any())
      continue;
    if (surfaceDistance(*nb.model, q) < surfaceDistance(model, q_O)) return true;
  }
  return false;
}

// The frame's points inside the model's bounding box grown by crop_margin under X_CO, clear of the table and
// not the neighbours', one per voxel_size voxel, at most max_points (an even stride over the voxels).
Eigen::Matrix3Xd cropNear(const Frame& frame, const grasping::ObjectModel& model, const Pose& X_CO,
                          const std::optional<TablePlane>& table_C, const std::vector<Neighbour>& neighbours,
                          const TrackingOptions& o) {
  const Eigen::Vector3d lo = model.boundingBoxMin().array() - o.crop_margin;
  const Eigen::Vector3d hi = model.boundingBoxMax().array() + o.crop_margin;
  const Pose X_OC = X_CO.inverse();
  const double side = table_C && table_C->d < 0 ? -1.0 : 1.0;  // the camera's side of the table is positive
  std::unordered_map<std::uint64_t, Eigen::Vector3d> voxels;
  std::vector<std::uint64_t> order;
  auto consider = [&](Eigen::Index i) {
    const Eigen::Vector3d p = frame.points_C.col(i).cast<double>();
    if (!p.allFinite()) return;
    const Eigen::Vector3d q = X_OC * p;
    if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) return;
    if (table_C && side * table_C->distance(p) < o.table_clearance) return;
    if (!neighbours.empty() && belongsToNeighbour(p, model, q, neighbours)) return;
    const Eigen::Vector3i key = (q / o.voxel_size).array().floor().cast<int>();
    const std::uint64_t h = (static_cast<std::uint64_t>(key.x() & 0x1fffff) << 42) |
                            (static_cast<std::uint64_t>(key.y() & 0x1fffff) << 21) |
                            static_cast<std::uint64_t>(key.z() & 0x1fffff);
    if (voxels.emplace(h, p).second) order.push_back(h);
  };
  std::optional<PixelWindow> window;
  if (frame.organized() && frame.intrinsics && frame.intrinsics->width == frame.width &&
      frame.intrinsics->height == frame.height)
    window = projectBox(lo, hi, X_CO, *frame.intrinsics);
  if (window) {
    for (int v = window->v0; v < window->v1; ++v)
      for (int u = window->u0; u < window->u1; ++u) consider(static_cast<Eigen::Index>(v) * frame.width + u);
  } else {
    for (Eigen::Index i = 0; i < frame.points_C.cols(); ++i) consider(i);
  }
  const std::size_t keep =
      std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(o.max_points, 1)));
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(keep));
  for (std::size_t k = 0; k < keep; ++k)
    out.col(static_cast<Eigen::Index>(k)) = voxels[order[k * order.size() / keep]];
  return out;
}

// Share of points_C within fitness_distance of a model sample under X_CO, and the RMS of those distances.
void scoreFit(const grasping::ObjectModel& model, const Eigen::Matrix3Xd& points_C, const TrackingOptions& o,
              TrackedObject& t) {
  const Pose X_OC = t.X_CO.inverse();
  const auto& P = model.surfacePoints();
  int inliers = 0;
  double sq = 0;
  for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
    const Eigen::Vector3d p = X_OC * points_C.col(i);
    const double d = (p - P.col(model.nearestSurfaceSample(p))).norm();
    if (d <= o.fitness_distance) ++inliers, sq += d * d;
  }
  t.points = static_cast<int>(points_C.cols());
  t.fitness = points_C.cols() ? static_cast<double>(inliers) / static_cast<double>(points_C.cols()) : 0.0;
  t.rmse = inliers ? std::sqrt(sq / inliers) : 0.0;
}

}  // namespace

TrackedObject registerToModel(const grasping::ObjectModel& model, const Eigen::Matrix3Xd& points_C,
                              const Pose& X_CO, const TrackingOptions& o) {
  TrackedObject t;
  t.id = model.name();
  t.X_CO = X_CO;
  const auto& P = model.surfacePoints();
  const auto& N = model.surfaceNormals();
  Pose X_OC = X_CO.inverse();
  for (int it = 0; it < o.icp_iterations; ++it) {
    // Linearized point-to-plane residuals n·(D p − m) for a small motion D = (ω, t) of the points in the
    // object frame: ∂/∂ω = p × n, ∂/∂t = n.
    const double bound = std::max(1.5 * o.fitness_distance, o.max_correspondence * std::pow(0.7, it));
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (Eigen::Index i = 0; i < points_C.cols(); ++i) {
      const Eigen::Vector3d p = X_OC * points_C.col(i);
      const Eigen::Index k = model.nearestSurfaceSample(p);
      const Eigen::Vector3d diff = p - P.col(k);
      if (diff.squaredNorm() > bound * bound) continue;
      const Eigen::Vector3d n = N.col(k);
      Eigen::Matrix<double, 6, 1> J;
      J << p.cross(n), n;
      A.noalias() += J * J.transpose();
      b -= J * n.dot(diff);
      ++used;
    }
    if (used < 6) break;
    // Slight damping keeps motions the points leave free (a cylinder's turn about its axis) at zero.
    A.diagonal().array() += 1e-9 * used;
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    const Eigen::Vector3d w = x.head<3>(), v = x.tail<3>();
    Pose D = Pose::Identity();
    if (w.norm() > 0) D.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    D.translation() = v;
    X_OC = D * X_OC;
    t.iterations = it + 1;
    if (w.norm() < 5e-4 && v.norm() < 1e-4) break;
  }
  t.X_CO = X_OC.inverse();
  scoreFit(model, points_C, o, t);
  return t;
}

ObjectTracker::ObjectTracker(const ObjectLibrary& library, PerceptionOptions perception,
                             TrackingOptions tracking)
    : library_(&library), perception_(std::move(perception)), tracking_(tracking) {}

void ObjectTracker::reset() {
  tracks_.clear();
  detected_ = false;
  table_R_.reset();
}

TrackingResult ObjectTracker::detect(const Frame& frame, std::string reason, double spent_s) {
  const auto start = Clock::now();
  TrackingResult r;
  r.mode = TrackingResult::Mode::Detected;
  r.reason = std::move(reason);
  r.detection.emplace(perceive(frame, library_, perception_));
  detected_ = true;
  world_frame_ = frame.X_WC.has_value();
  const Pose X_RC = world_frame_ ? *frame.X_WC : Pose::Identity();
  tracks_.clear();
  for (const auto& o : r.detection->objects) {
    if (o.recognition.id == "unknown") continue;
    Track t;
    t.id = o.recognition.id;
    t.model = &library_->model(t.id);
    t.X_RO = X_RC * o.recognition.X_CO;
    tracks_.push_back(t);
    TrackedObject to;
    to.id = t.id;
    to.X_CO = o.recognition.X_CO;
    to.fitness = o.recognition.fitness;
    to.rmse = o.recognition.rmse;
    to.points = static_cast<int>(r.detection->segmentation.clusters[o.cluster].points_C.cols());
    r.objects.push_back(to);
  }
  table_R_.reset();
  if (r.detection->segmentation.table) table_R_ = planeIn(X_RC, *r.detection->segmentation.table);
  frames_since_detection_ = 0;
  r.stage_seconds = r.detection->stage_seconds;
  r.stage_seconds.pop_back();  // the detection's "total"
  if (spent_s > 0) r.stage_seconds.emplace_back("tracking", spent_s);
  r.stage_seconds.emplace_back("total", spent_s + since(start));
  return r;
}

TrackingResult ObjectTracker::update(const Frame& frame) {
  const auto start = Clock::now();
  if (tracks_.empty()) return detect(frame, detected_ ? "no object tracked" : "first frame", 0.0);
  if (world_frame_ != frame.X_WC.has_value()) return detect(frame, "camera pose appeared or vanished", 0.0);
  if (tracking_.redetect_every > 0 &&
      frames_since_detection_ + 1 >= static_cast<std::size_t>(tracking_.redetect_every))
    return detect(frame, "periodic", 0.0);
  const Pose X_RC = world_frame_ ? *frame.X_WC : Pose::Identity();
  const Pose X_CR = X_RC.inverse();
  std::optional<TablePlane> table_C;
  if (table_R_) table_C = planeIn(X_CR, *table_R_);
  TrackingResult r;
  r.mode = TrackingResult::Mode::Tracked;
  double crop_s = 0, icp_s = 0;
  std::vector<Pose> updated, X_CO_pred;
  for (const auto& track : tracks_)
    X_CO_pred.push_back(X_CR * (tracking_.predict_velocity && track.has_previous
                                    ? Pose(track.X_RO * (track.X_RO_previous.inverse() * track.X_RO))
                                    : track.X_RO));
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    const Track& track = tracks_[k];
    std::vector<Neighbour> neighbours;
    for (std::size_t j = 0; j < tracks_.size(); ++j)
      if (j != k) neighbours.push_back({tracks_[j].model, X_CO_pred[j].inverse()});
    auto t0 = Clock::now();
    const Eigen::Matrix3Xd points =
        cropNear(frame, *track.model, X_CO_pred[k], table_C, neighbours, tracking_);
    crop_s += since(t0);
    if (points.cols() < tracking_.min_points)
      return detect(frame,
                    "track lost: " + track.id + " (" + std::to_string(points.cols()) + " points near it)",
                    since(start));
    t0 = Clock::now();
    TrackedObject to = registerToModel(*track.model, points, X_CO_pred[k], tracking_);
    icp_s += since(t0);
    if (to.fitness < tracking_.min_fitness)
      return detect(frame, "track lost: " + track.id + " (fitness " + std::to_string(to.fitness) + ")",
                    since(start));
    to.id = track.id;
    updated.push_back(X_RC * to.X_CO);
    r.objects.push_back(to);
  }
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    tracks_[k].X_RO_previous = tracks_[k].X_RO;
    tracks_[k].X_RO = updated[k];
    tracks_[k].has_previous = true;
  }
  ++frames_since_detection_;
  r.stage_seconds = {{"crop", crop_s}, {"icp", icp_s}, {"total", since(start)}};
  return r;
}

Json toJson(const TrackingResult& r) {
  Json objects = Json::array();
  for (const auto& o : r.objects)
    objects.push_back(Json{{"id", o.id},
                           {"X_CO", tipgrasp::toJson(o.X_CO)},
                           {"fitness", o.fitness},
                           {"rmse_m", o.rmse},
                           {"points", o.points},
                           {"icp_iterations", o.iterations}});
  Json times = Json::object();
  for (const auto& [name, s] : r.stage_seconds) times[name] = s;
  Json out{{"mode", r.mode == TrackingResult::Mode::Detected ? "detected" : "tracked"},
           {"reason", r.reason},
           {"frame", "camera (optical: x right, y down, z forward), metres"},
           {"objects", objects},
           {"time_s", times}};
  if (r.detection) out["detection"] = toJson(*r.detection);
  return out;
}

}  // namespace tipgrasp::perception
