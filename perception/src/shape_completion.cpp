#include "tipgrasp/perception/shape_completion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

// The free space the sensor saw: per pixel, the depth of its return (NaN where none).
class FreeSpace {
 public:
  FreeSpace(const Frame& frame, const CameraIntrinsics& k) : frame_(frame), k_(k) {}

  // Whether the sensor contradicts a surface point at p: it saw more than `tolerance` m beyond p along p's
  // pixel ray (that space is free), p is outside its view (an unseen side is inferred only where the sensor
  // could not have seen it), or p's pixel and every pixel within 3 of it have no return (a hole that wide is
  // space beyond the sensor's range). A pixel without a return next to ones with a return says nothing: the
  // Kinect drops the pixels at depth edges, where an object's far silhouette is.
  bool contradicts(const Eigen::Vector3d& p, double tolerance) const {
    if (!(p.z() > 0.0)) return true;
    const int u = static_cast<int>(std::lround(k_.fx * p.x() / p.z() + k_.cx));
    const int v = static_cast<int>(std::lround(k_.fy * p.y() / p.z() + k_.cy));
    if (u < 0 || v < 0 || u >= frame_.width || v >= frame_.height) return true;
    const float z = depth(u, v);
    if (std::isfinite(z)) return z > p.z() + tolerance;
    constexpr int kHole = 3;
    for (int dv = -kHole; dv <= kHole; ++dv)
      for (int du = -kHole; du <= kHole; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu >= 0 && vv >= 0 && uu < frame_.width && vv < frame_.height && std::isfinite(depth(uu, vv)))
          return false;
      }
    return true;
  }

 private:
  float depth(int u, int v) const {
    return frame_.points_C(2, static_cast<Eigen::Index>(v) * frame_.width + u);
  }
  const Frame& frame_;
  CameraIntrinsics k_;
};

std::optional<CameraIntrinsics> intrinsicsOf(const Frame& frame) {
  if (!frame.organized()) return std::nullopt;
  if (frame.intrinsics && frame.intrinsics->width == frame.width && frame.intrinsics->height == frame.height)
    return frame.intrinsics;
  const CameraIntrinsics kinect = CameraIntrinsics::kinectV1();
  if (frame.width == kinect.width && frame.height == kinect.height) return kinect;
  return std::nullopt;
}

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();
  double offset = 0.0;  // n·p = offset
  double contradicted = 1.0;
  double depth = 0.0;  // how far the inferred side reaches past the nearest observed point along n, m
};

Eigen::Vector3d mirrored(const Eigen::Vector3d& p, const Plane& plane) {
  return p - 2.0 * (plane.n.dot(p) - plane.offset) * plane.n;
}

// The share of the scored points whose mirror image the sensor contradicts.
double contradictedShare(const Eigen::Matrix3Xd& scored, const Plane& plane, const FreeSpace& free_space,
                         double tolerance) {
  int bad = 0;
  for (Eigen::Index i = 0; i < scored.cols(); ++i) {
    const Eigen::Vector3d q = mirrored(scored.col(i), plane);
    bad += free_space.contradicts(q, tolerance);
  }
  return static_cast<double>(bad) / static_cast<double>(scored.cols());
}

// The best plane of one orientation n (in the support plane, its horizontal part pointing away from the
// camera): offsets from the middle of the points' extent along n outwards, no deeper than the cluster is
// wide across n (an unseen side the free space does not bound stays plausible).
Plane bestOffset(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& scored, const Eigen::Vector3d& n,
                 const Eigen::Vector3d& up, const FreeSpace& free_space, const ShapeCompletionOptions& o,
                 int& tried) {
  const Eigen::Vector3d across = up.cross(n).normalized();
  const Eigen::VectorXd s = n.transpose() * points, w = across.transpose() * points;
  const double s_min = s.minCoeff(), s_max = s.maxCoeff();
  const double width = w.maxCoeff() - w.minCoeff();
  const double o_first = 0.5 * (s_min + s_max);
  const double o_last = std::max(o_first, s_min + std::max(width, s_max - s_min));
  std::vector<Plane> planes;
  for (double off = o_first; off <= o_last + 1e-12; off += o.offset_step) {
    Plane p;
    p.n = n;
    p.offset = off;
    p.contradicted = contradictedShare(scored, p, free_space, o.free_space_tolerance);
    p.depth = 2.0 * (off - s_min);
    planes.push_back(p);
    ++tried;
  }
  double least = 1.0;
  for (const auto& p : planes) least = std::min(least, p.contradicted);
  Plane best = planes.front();
  best.depth = -1.0;
  for (const auto& p : planes)
    if (p.contradicted <= least + o.violation_slack && p.depth > best.depth) best = p;
  best.contradicted = least;  // the orientation's score: its least contradicted share
  return best;
}

}  // namespace

void checkShapeCompletionOptions(const ShapeCompletionOptions& o) {
  requireOption(o.orientations >= 1, "ShapeCompletionOptions.orientations", ">= 1", o.orientations);
  requireOption(o.offset_step > 0.0 && std::isfinite(o.offset_step), "ShapeCompletionOptions.offset_step",
                "m > 0", o.offset_step);
  requireOption(o.free_space_tolerance > 0.0 && std::isfinite(o.free_space_tolerance),
                "ShapeCompletionOptions.free_space_tolerance", "m > 0", o.free_space_tolerance);
  requireOption(o.violation_slack >= 0.0 && o.violation_slack <= 1.0,
                "ShapeCompletionOptions.violation_slack", "in [0, 1]", o.violation_slack);
  requireOption(o.scored_points >= 10, "ShapeCompletionOptions.scored_points", ">= 10", o.scored_points);
}

const char* toString(CompletionMethod method) {
  switch (method) {
    case CompletionMethod::Mirrored:
      return "mirrored";
    case CompletionMethod::Observed:
      return "observed";
  }
  return "unknown";
}

CompletedShape completeByMirroring(const Cluster& cluster, const TablePlane& table, const Frame& frame,
                                   const ShapeCompletionOptions& options) {
  checkShapeCompletionOptions(options);
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n_points = cluster.points_C.cols();
  if (n_points == 0 || cluster.normals_C.cols() != n_points)
    throw InvalidArgument(describeMismatch(
        "completeByMirroring cluster", "points with one normal each",
        std::to_string(n_points) + " points, " + std::to_string(cluster.normals_C.cols()) + " normals"));
  CompletedShape out;
  out.points_C = cluster.points_C;
  out.normals_C = cluster.normals_C;
  out.num_observed = n_points;
  const auto intrinsics = intrinsicsOf(frame);
  auto finish = [&] {
    out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  if (!intrinsics) return finish();

  // The support plane's basis: up, and the horizontal viewing direction to the cluster's centroid.
  const Eigen::Vector3d up = table.normal.normalized();
  const Eigen::Vector3d centroid = cluster.points_C.rowwise().mean();
  Eigen::Vector3d view = centroid - centroid.dot(up) * up;
  if (view.norm() < 1e-9) view = up.unitOrthogonal();  // looking straight down: any horizontal direction
  view.normalize();
  const Eigen::Vector3d side = up.cross(view);
  const Eigen::Index stride = (n_points + options.scored_points - 1) / options.scored_points;
  Eigen::Matrix3Xd scored(3, (n_points + stride - 1) / stride);
  for (Eigen::Index i = 0, k = 0; i < n_points; i += stride, ++k) scored.col(k) = cluster.points_C.col(i);

  const FreeSpace free_space(frame, *intrinsics);
  std::vector<Plane> per_orientation;
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < options.orientations; ++k) {
    // θ in [−π/2, π/2): the normal's horizontal part never points back to the camera.
    const double theta = -0.5 * std::numbers::pi + std::numbers::pi * (k + 0.5) / options.orientations;
    const Eigen::Vector3d n = std::cos(theta) * view + std::sin(theta) * side;
    per_orientation.push_back(
        bestOffset(cluster.points_C, scored, n, up, free_space, options, out.planes_tried));
    least = std::min(least, per_orientation.back().contradicted);
  }
  // Of the orientations within the slack of the least contradicted share, the one facing the camera most
  // squarely: the unseen back is what is missing, and a few stray points at the silhouette (mixed pixels)
  // should not turn the plane sideways.
  Plane best = per_orientation.front();
  double facing = -1.0;
  for (const auto& p : per_orientation)
    if (p.contradicted <= least + options.violation_slack && std::abs(p.n.dot(view)) > facing) {
      best = p;
      facing = std::abs(p.n.dot(view));
    }
  out.method = CompletionMethod::Mirrored;
  out.plane_normal_C = best.n;
  out.plane_d = -best.offset;
  out.contradicted_share = best.contradicted;
  const Eigen::Matrix3d reflect = Eigen::Matrix3d::Identity() - 2.0 * best.n * best.n.transpose();
  out.points_C.conservativeResize(3, 2 * n_points);
  out.normals_C.conservativeResize(3, 2 * n_points);
  for (Eigen::Index i = 0; i < n_points; ++i) {
    out.points_C.col(n_points + i) = mirrored(cluster.points_C.col(i), best);
    out.normals_C.col(n_points + i) = reflect * cluster.normals_C.col(i);
  }
  return finish();
}

Json toJson(const CompletedShape& s) {
  return Json{
      {"method", toString(s.method)},
      {"observed_points", s.num_observed},
      {"inferred_points", s.numInferred()},
      {"plane",
       {{"normal", {s.plane_normal_C.x(), s.plane_normal_C.y(), s.plane_normal_C.z()}}, {"d", s.plane_d}}},
      {"contradicted_share", s.contradicted_share},
      {"planes_tried", s.planes_tried},
      {"time_s", s.time_s}};
}

}  // namespace tipgrasp::perception
