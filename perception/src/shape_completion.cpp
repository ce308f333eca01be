#include "tipgrasp/perception/shape_completion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>

#include "detail/box_fit.hpp"
#include "detail/free_space.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

using detail::FreeSpace;
using detail::intrinsicsOf;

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
// wide across n (an unseen side the free space does not bound stays plausible). Of the planes within the
// slack of the least contradicted share, the deepest; but for a thin object (its seen top, `top`, spans
// along n less than thin_top_ratio of the cluster's width across n: a plate, a book or a lid standing) the
// shallowest, as deep as its top.
Plane bestOffset(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& top, const Eigen::Matrix3Xd& scored,
                 const Eigen::Vector3d& n, const Eigen::Vector3d& up, const FreeSpace& free_space,
                 const ShapeCompletionOptions& o, int& tried) {
  const Eigen::Vector3d across = up.cross(n).normalized();
  const Eigen::VectorXd s = n.transpose() * points, w = across.transpose() * points;
  const double s_min = s.minCoeff(), s_max = s.maxCoeff();
  const double width = w.maxCoeff() - w.minCoeff();
  bool thin = false;
  if (top.cols() >= 30) {
    const Eigen::VectorXd t = n.transpose() * top;
    thin = t.maxCoeff() - t.minCoeff() < o.thin_top_ratio * width;
  }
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
  best.depth = thin ? std::numeric_limits<double>::infinity() : -1.0;
  for (const auto& p : planes)
    if (p.contradicted <= least + o.violation_slack && (thin ? p.depth < best.depth : p.depth > best.depth))
      best = p;
  best.contradicted = least;  // the orientation's score: its least contradicted share
  return best;
}

// A body of revolution about an axis along `up`: the axis (a point on it), the RMS of the points' distance
// to it about their 1 cm height band's mean, and the arc the points span around it (radians).
struct Revolution {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double rms = std::numeric_limits<double>::infinity(), arc = 0.0;
};

// Fits the axis by Gauss-Newton on r_i = |q_i − c| − r̄(band_i) over the points projected on the support
// plane (q_i), from the algebraic (Kåsa) circle fit; band radii re-estimated each step.
Revolution fitRevolution(const Eigen::Matrix3Xd& P, const TablePlane& table) {
  Revolution out;
  const Eigen::Vector3d up = table.normal.normalized(), e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  const Eigen::Index n = P.cols();
  if (n < 20) return out;
  Eigen::Matrix2Xd q(2, n);
  std::vector<int> band(static_cast<std::size_t>(n));
  int bands = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    q.col(i) = Eigen::Vector2d(e1.dot(P.col(i)), e2.dot(P.col(i)));
    band[static_cast<std::size_t>(i)] = std::max(0, static_cast<int>(table.distance(P.col(i)) / 0.01));
    bands = std::max(bands, band[static_cast<std::size_t>(i)] + 1);
  }
  // Kåsa: x² + y² + D x + E y + F = 0 in least squares.
  Eigen::MatrixX3d A(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.row(i) << q(0, i), q(1, i), 1.0;
    b(i) = -q.col(i).squaredNorm();
  }
  const Eigen::Vector3d def = A.colPivHouseholderQr().solve(b);
  Eigen::Vector2d c(-0.5 * def(0), -0.5 * def(1));
  std::vector<double> radius(static_cast<std::size_t>(bands)), count(static_cast<std::size_t>(bands));
  auto bandRadii = [&] {
    std::fill(radius.begin(), radius.end(), 0.0);
    std::fill(count.begin(), count.end(), 0.0);
    for (Eigen::Index i = 0; i < n; ++i) {
      radius[static_cast<std::size_t>(band[static_cast<std::size_t>(i)])] += (q.col(i) - c).norm();
      count[static_cast<std::size_t>(band[static_cast<std::size_t>(i)])] += 1;
    }
    for (int k = 0; k < bands; ++k)
      if (count[static_cast<std::size_t>(k)] > 0)
        radius[static_cast<std::size_t>(k)] /= count[static_cast<std::size_t>(k)];
  };
  for (int it = 0; it < 15 && c.allFinite(); ++it) {
    bandRadii();
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
    Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d d = q.col(i) - c;
      const double len = d.norm();
      if (len < 1e-9) continue;
      const Eigen::Vector2d J = -d / len;
      JtJ += J * J.transpose();
      Jtr += J * (len - radius[static_cast<std::size_t>(band[static_cast<std::size_t>(i)])]);
    }
    const Eigen::Vector2d step = -JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) break;
    c += step;
    if (step.norm() < 1e-6) break;
  }
  if (!c.allFinite()) return out;
  bandRadii();
  double sq = 0;
  std::vector<double> angles;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d d = q.col(i) - c;
    const double e = d.norm() - radius[static_cast<std::size_t>(band[static_cast<std::size_t>(i)])];
    sq += e * e;
    angles.push_back(std::atan2(d.y(), d.x()));
  }
  // The arc: a full turn less the widest gap between the points' angles.
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * std::numbers::pi - angles.back();
  for (std::size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
  out.arc = 2 * std::numbers::pi - gap;
  out.rms = std::sqrt(sq / static_cast<double>(n));
  // The axis point: c on the support plane.
  out.point = c.x() * e1 + c.y() * e2 - table.d * up;
  return out;
}

// The rotation by `angle` about the axis through `point` along `up`, applied to p.
Eigen::Vector3d turned(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, const Eigen::Vector3d& point) {
  return point + R * (p - point);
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
  requireOption(o.thin_top_ratio >= 0.0 && o.thin_top_ratio <= 1.0, "ShapeCompletionOptions.thin_top_ratio",
                "in [0, 1]", o.thin_top_ratio);
  requireOption(o.scored_points >= 10, "ShapeCompletionOptions.scored_points", ">= 10", o.scored_points);
  requireOption(o.revolution_rms >= 0.0 && std::isfinite(o.revolution_rms),
                "ShapeCompletionOptions.revolution_rms", "m >= 0", o.revolution_rms);
  requireOption(o.revolution_contradicted >= 0.0 && o.revolution_contradicted <= 1.0,
                "ShapeCompletionOptions.revolution_contradicted", "in [0, 1]", o.revolution_contradicted);
  requireOption(o.revolution_arc >= 0.0 && o.revolution_arc <= 2 * std::numbers::pi,
                "ShapeCompletionOptions.revolution_arc", "in [0, 2π] radians", o.revolution_arc);
  requireOption(o.box_rms >= 0.0 && std::isfinite(o.box_rms), "ShapeCompletionOptions.box_rms", "m >= 0",
                o.box_rms);
  requireOption(o.box_top_coverage >= 0.0 && o.box_top_coverage <= 1.0,
                "ShapeCompletionOptions.box_top_coverage", "in [0, 1]", o.box_top_coverage);
  requireOption(o.box_contradicted >= 0.0 && o.box_contradicted <= 1.0,
                "ShapeCompletionOptions.box_contradicted", "in [0, 1]", o.box_contradicted);
  requireOption(o.box_sample_spacing > 0.0 && std::isfinite(o.box_sample_spacing),
                "ShapeCompletionOptions.box_sample_spacing", "m > 0", o.box_sample_spacing);
  requireOption(o.box_clearance > 0.0 && std::isfinite(o.box_clearance),
                "ShapeCompletionOptions.box_clearance", "m > 0", o.box_clearance);
}

const char* toString(CompletionMethod method) {
  switch (method) {
    case CompletionMethod::Mirrored:
      return "mirrored";
    case CompletionMethod::Revolved:
      return "revolved";
    case CompletionMethod::Box:
      return "box";
    case CompletionMethod::Observed:
      return "observed";
  }
  return "unknown";
}

namespace {

// Completes `out` as a body of revolution when one explains the cluster (ShapeCompletionOptions) and the
// sensor contradicts its turned points no more than revolution_contradicted or the mirror's (within
// violation_slack); false otherwise.
bool reviseAsRevolution(const Cluster& cluster, const TablePlane& table, const Eigen::Matrix3Xd& scored,
                        const FreeSpace& free_space, double mirror_contradicted,
                        const ShapeCompletionOptions& o, CompletedShape& out) {
  // The side's points (normals within 60° of horizontal): a top face seen from above is no circle.
  const Eigen::Vector3d vertical = table.normal.normalized();
  Eigen::Matrix3Xd side(3, cluster.points_C.cols());
  Eigen::Index m = 0;
  for (Eigen::Index i = 0; i < cluster.points_C.cols(); ++i)
    if (std::abs(cluster.normals_C.col(i).dot(vertical)) < 0.5) side.col(m++) = cluster.points_C.col(i);
  const Revolution rev = fitRevolution(side.leftCols(m), table);
  out.radial_rms = rev.rms;
  out.arc = rev.arc;
  if (!(rev.rms <= o.revolution_rms) || rev.arc < o.revolution_arc) return false;
  const Eigen::Vector3d up = table.normal.normalized();
  std::array<Eigen::Matrix3d, 2> R;
  for (int k = 0; k < 2; ++k)
    R[static_cast<std::size_t>(k)] =
        Eigen::AngleAxisd(2 * std::numbers::pi * (k + 1) / 3.0, up).toRotationMatrix();
  int bad = 0;
  for (Eigen::Index i = 0; i < scored.cols(); ++i)
    for (const auto& Rk : R)
      bad += free_space.contradicts(turned(scored.col(i), Rk, rev.point), o.free_space_tolerance);
  const double contradicted = static_cast<double>(bad) / static_cast<double>(2 * scored.cols());
  if (contradicted > std::max(mirror_contradicted + o.violation_slack, o.revolution_contradicted))
    return false;
  const Eigen::Index n = cluster.points_C.cols();
  out.method = CompletionMethod::Revolved;
  out.axis_point_C = rev.point;
  out.axis_direction_C = up;
  out.contradicted_share = contradicted;
  out.points_C.conservativeResize(3, 3 * n);
  out.normals_C.conservativeResize(3, 3 * n);
  for (int k = 0; k < 2; ++k)
    for (Eigen::Index i = 0; i < n; ++i) {
      out.points_C.col((k + 1) * n + i) =
          turned(cluster.points_C.col(i), R[static_cast<std::size_t>(k)], rev.point);
      out.normals_C.col((k + 1) * n + i) = R[static_cast<std::size_t>(k)] * cluster.normals_C.col(i);
    }
  return true;
}

// Completes `out` as a box when one explains the cluster (ShapeCompletionOptions: its surface within
// box_rms of the points, its top seen) and the sensor contradicts its unseen faces' samples no more than
// box_contradicted or the mirror's (within violation_slack); false otherwise.
bool reviseAsBox(const Cluster& cluster, const TablePlane& table, const FreeSpace& free_space,
                 double mirror_contradicted, const ShapeCompletionOptions& o, CompletedShape& out) {
  out.box = detail::fitBox(cluster.points_C, cluster.normals_C, table);
  if (!out.box.valid || !(out.box.rms <= o.box_rms) || out.box.top_coverage < o.box_top_coverage)
    return false;
  Eigen::Matrix3Xd points(3, 0), normals(3, 0);
  detail::sampleUnseenBoxSurface(out.box, o.box_sample_spacing, cluster.points_C, o.box_clearance, points,
                                 normals);
  int bad = 0, scored = 0;
  const Eigen::Index stride = std::max<Eigen::Index>(1, points.cols() / o.scored_points);
  for (Eigen::Index i = 0; i < points.cols(); i += stride, ++scored)
    bad += free_space.contradicts(points.col(i), o.free_space_tolerance);
  const double contradicted = scored > 0 ? static_cast<double>(bad) / scored : 0.0;
  if (contradicted > std::max(mirror_contradicted + o.violation_slack, o.box_contradicted)) return false;
  const Eigen::Index n = cluster.points_C.cols();
  out.method = CompletionMethod::Box;
  out.contradicted_share = contradicted;
  out.points_C.conservativeResize(3, n + points.cols());
  out.normals_C.conservativeResize(3, n + points.cols());
  out.points_C.rightCols(points.cols()) = points;
  out.normals_C.rightCols(points.cols()) = normals;
  return true;
}

}  // namespace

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

  // The seen top: points whose normal is within 37° of up.
  Eigen::Matrix3Xd top(3, n_points);
  Eigen::Index n_top = 0;
  for (Eigen::Index i = 0; i < n_points; ++i)
    if (cluster.normals_C.col(i).dot(up) > 0.8) top.col(n_top++) = cluster.points_C.col(i);
  top.conservativeResize(3, n_top);

  const FreeSpace free_space(frame, *intrinsics);
  std::vector<Plane> per_orientation;
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k < options.orientations; ++k) {
    // θ in [−π/2, π/2): the normal's horizontal part never points back to the camera.
    const double theta = -0.5 * std::numbers::pi + std::numbers::pi * (k + 0.5) / options.orientations;
    const Eigen::Vector3d n = std::cos(theta) * view + std::sin(theta) * side;
    per_orientation.push_back(
        bestOffset(cluster.points_C, top, scored, n, up, free_space, options, out.planes_tried));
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
  out.plane_normal_C = best.n;
  out.plane_d = -best.offset;
  if (options.revolution_rms > 0 &&
      reviseAsRevolution(cluster, table, scored, free_space, best.contradicted, options, out))
    return finish();
  if (options.box_rms > 0 && reviseAsBox(cluster, table, free_space, best.contradicted, options, out))
    return finish();
  out.method = CompletionMethod::Mirrored;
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
      {"axis",
       s.method == CompletionMethod::Revolved
           ? Json{{"point", {s.axis_point_C.x(), s.axis_point_C.y(), s.axis_point_C.z()}},
                  {"direction", {s.axis_direction_C.x(), s.axis_direction_C.y(), s.axis_direction_C.z()}}}
           : Json(nullptr)},
      {"revolution_fit", Json{{"radial_rms_m", s.radial_rms}, {"arc_rad", s.arc}}},
      {"box_fit", s.box.valid ? Json{{"axes",
                                      {tipgrasp::toJson(Eigen::Vector3d(s.box.axes_C.col(0))),
                                       tipgrasp::toJson(Eigen::Vector3d(s.box.axes_C.col(1))),
                                       tipgrasp::toJson(Eigen::Vector3d(s.box.axes_C.col(2)))}},
                                     {"bottom_center", tipgrasp::toJson(s.box.bottom_center_C)},
                                     {"size_m", tipgrasp::toJson(s.box.size)},
                                     {"rms_m", s.box.rms},
                                     {"top_coverage", s.box.top_coverage}}
                              : Json(nullptr)},
      {"contradicted_share", s.contradicted_share},
      {"planes_tried", s.planes_tried},
      {"time_s", s.time_s}};
}

}  // namespace tipgrasp::perception
