#include "tipgrasp/perception/segmentation.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>

#include "detail/convex_hull_2d.hpp"
#include "detail/point_grid.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void checkOptions(const SegmentationOptions& o) {
  const std::string where = "SegmentationOptions";
  auto positive = [&](double x, const char* name) {
    if (!(x > 0) || !std::isfinite(x))
      throw InvalidArgument(
          describeMismatch(where + "." + name, "a positive finite number", std::to_string(x)));
  };
  positive(o.voxel_size, "voxel_size");
  positive(o.plane_distance, "plane_distance");
  positive(o.cluster_tolerance, "cluster_tolerance");
  positive(o.normal_radius, "normal_radius");
  if (o.plane_iterations <= 0 || o.min_cluster_points <= 0 || o.max_cluster_points < o.min_cluster_points)
    throw InvalidArgument(
        describeMismatch(where, "positive iterations and 0 < min_cluster_points <= max_cluster_points",
                         std::to_string(o.plane_iterations) + ", " + std::to_string(o.min_cluster_points) +
                             ", " + std::to_string(o.max_cluster_points)));
  if (!std::isfinite(o.flying_pixel_jump))
    throw InvalidArgument(describeMismatch(where + ".flying_pixel_jump", "a finite number", "not finite"));
  if (o.workspace && (!(o.workspace->size.array() > 0.0).all() || !o.workspace->size.allFinite() ||
                      !o.workspace->X_WBox.matrix().allFinite() || !o.workspace->X_WC.matrix().allFinite()))
    throw InvalidArgument(describeMismatch(
        where + ".workspace", "a box of positive finite size and finite poses",
        "size " + std::to_string(o.workspace->size.x()) + " x " + std::to_string(o.workspace->size.y()) +
            " x " + std::to_string(o.workspace->size.z())));
  if (!(o.crop_min.array() < o.crop_max.array()).all())
    throw InvalidArgument(
        describeMismatch(where + ".crop", "crop_min < crop_max on every axis", "an empty box"));
}

}  // namespace

const char* toString(SegmentationStatus s) {
  switch (s) {
    case SegmentationStatus::Ok:
      return "ok";
    case SegmentationStatus::NoValidPoints:
      return "no_valid_points";
    case SegmentationStatus::NoTable:
      return "no_table";
  }
  return "unknown";
}

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Whether pixel i of an organized frame is a flying pixel (SegmentationOptions::flying_pixel_jump): among its
// 8 neighbours one is nearer and one farther than it by more than the jump (it hangs between a foreground and
// what lies behind it; an edge pixel of either surface has a jump on one side only).
bool isFlyingPixel(const Frame& frame, Eigen::Index i, const SegmentationOptions& o) {
  const int u = static_cast<int>(i % frame.width), v = static_cast<int>(i / frame.width);
  const float z = frame.points_C(2, i);
  const float jump = static_cast<float>(o.flying_pixel_jump) * z;
  bool nearer = false, farther = false;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      if ((du == 0 && dv == 0) || u + du < 0 || v + dv < 0 || u + du >= frame.width || v + dv >= frame.height)
        continue;
      const float zn = frame.points_C(2, static_cast<Eigen::Index>(v + dv) * frame.width + (u + du));
      if (!std::isfinite(zn)) continue;
      nearer |= zn < z - jump;
      farther |= zn > z + jump;
    }
  return nearer && farther;
}

// 1. The finite points inside the crop box and the workspace box, with their pixel indices, flying pixels
//    dropped; counts valid, outside and flying points into r.
Cloud::Ptr cropValidPoints(const Frame& frame, const SegmentationOptions& o, SegmentationResult& r,
                           std::vector<int>& pixel) {
  Cloud::Ptr cropped(new Cloud);
  cropped->reserve(frame.numPoints());
  const Eigen::Vector3f lo = o.crop_min.cast<float>(), hi = o.crop_max.cast<float>();
  const bool filter_flying = frame.organized() && o.flying_pixel_jump > 0;
  // The workspace box's frame seen from the camera, and its half sides.
  Eigen::Isometry3f X_BoxC = Eigen::Isometry3f::Identity();
  Eigen::Array3f half = Eigen::Array3f::Constant(std::numeric_limits<float>::infinity());
  if (o.workspace) {
    X_BoxC = (o.workspace->X_WBox.inverse() * frame.X_WC.value_or(o.workspace->X_WC)).cast<float>();
    half = 0.5f * o.workspace->size.cast<float>().array();
  }
  for (Eigen::Index i = 0; i < frame.points_C.cols(); ++i) {
    const Eigen::Vector3f p = frame.points_C.col(i);
    if (!p.allFinite()) continue;
    ++r.valid_points;
    if (o.workspace && ((X_BoxC * p).array().abs() > half).any()) {
      ++r.outside_workspace_points;
      continue;
    }
    if (filter_flying && isFlyingPixel(frame, i, o)) {
      ++r.flying_points;
      continue;
    }
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    cropped->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pixel.push_back(static_cast<int>(i));
  }
  return cropped;
}

// 2. A voxel grid of `voxel_size` (m).
Cloud::Ptr downsample(const Cloud::Ptr& cloud, double voxel_size) {
  Cloud::Ptr down(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(voxel_size);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*down);
  return down;
}

// 3. The RANSAC table plane, its normal toward the camera, and its inliers into r; false (with r's status
//    and reason set) when no plane holds min_table_share of the points or the plane is seen edge-on.
bool fitTablePlane(const Cloud& down, const Cloud::Ptr& down_ptr, const SegmentationOptions& o,
                   SegmentationResult& r) {
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices inliers;
  if (down.size() >= 3) {
    pcl::SACSegmentation<pcl::PointXYZ> sac;
    sac.setOptimizeCoefficients(true);
    sac.setModelType(pcl::SACMODEL_PLANE);
    sac.setMethodType(pcl::SAC_RANSAC);
    sac.setDistanceThreshold(o.plane_distance);
    sac.setMaxIterations(o.plane_iterations);
    sac.setInputCloud(down_ptr);
    sac.segment(inliers, coefficients);
  }
  const double share = down.empty() ? 0.0 : static_cast<double>(inliers.indices.size()) / down.size();
  if (coefficients.values.size() != 4 || share < o.min_table_share) {
    r.status = SegmentationStatus::NoTable;
    r.reason = "no plane holds " + std::to_string(static_cast<int>(100 * o.min_table_share)) +
               "% of the points (the largest holds " + std::to_string(static_cast<int>(100 * share)) +
               "%): is there a table in view?";
    return false;
  }
  TablePlane table;
  table.normal = Eigen::Vector3d(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  table.d = coefficients.values[3];
  const double len = table.normal.norm();
  table.normal /= len;
  table.d /= len;
  if (table.d < 0) {  // the camera (origin) on the positive side: n points up, toward the camera
    table.normal = -table.normal;
    table.d = -table.d;
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  r.table_points_C.resize(3, static_cast<Eigen::Index>(inliers.indices.size()));
  for (std::size_t i = 0; i < inliers.indices.size(); ++i) {
    const Eigen::Vector3d p = down[inliers.indices[i]].getVector3fMap().cast<double>();
    r.table_points_C.col(static_cast<Eigen::Index>(i)) = p;
    centroid += p;
  }
  centroid /= static_cast<double>(inliers.indices.size());
  const double tilt = std::acos(std::clamp(table.normal.dot(-centroid.normalized()), -1.0, 1.0));
  if (tilt > o.plane_max_tilt) {
    r.status = SegmentationStatus::NoTable;
    r.reason = "the dominant plane is seen edge-on (" + std::to_string(tilt * 180 / M_PI) +
               " degrees from the viewing direction): not a table";
    r.table_points_C.resize(3, 0);
    return false;
  }
  r.table = table;
  return true;
}

// 4a. The downsampled points between min_height and max_height above the table.
Eigen::Matrix3Xd pointsAboveTable(const Cloud& down, const TablePlane& table, const SegmentationOptions& o) {
  std::vector<Eigen::Vector3d> above_list;
  for (const auto& p : down) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    const double h = table.distance(q);
    if (h > o.min_height && h < o.max_height) above_list.push_back(q);
  }
  Eigen::Matrix3Xd above(3, static_cast<Eigen::Index>(above_list.size()));
  for (std::size_t i = 0; i < above_list.size(); ++i) above.col(static_cast<Eigen::Index>(i)) = above_list[i];
  return above;
}

// 4b. Euclidean clusters of `points` (breadth-first over a grid of cluster_tolerance) with between
//     min_cluster_points and max_cluster_points points, as index lists.
std::vector<std::vector<int>> euclideanClusters(const Eigen::Matrix3Xd& points,
                                                const SegmentationOptions& o) {
  const detail::PointGrid grid(points, o.cluster_tolerance);
  std::vector<std::vector<int>> clusters;
  std::vector<char> seen(static_cast<std::size_t>(points.cols()), 0);
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < seen.size(); ++seed) {
    if (seen[seed]) continue;
    queue.assign(1, static_cast<int>(seed));
    seen[seed] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head)
      grid.forEachWithin(points.col(queue[head]), o.cluster_tolerance, [&](int j, double) {
        if (!seen[static_cast<std::size_t>(j)]) {
          seen[static_cast<std::size_t>(j)] = 1;
          queue.push_back(j);
        }
      });
    if (static_cast<int>(queue.size()) >= o.min_cluster_points &&
        static_cast<int>(queue.size()) <= o.max_cluster_points)
      clusters.push_back(queue);
  }
  return clusters;
}

// 4c. The clusters standing on the table (their centroid projects inside the table's hull, with a margin)
//     into r, largest first so that ids are stable across frames of the same scene.
void keepClustersOnTable(const Eigen::Matrix3Xd& above, const std::vector<std::vector<int>>& cluster_indices,
                         const SegmentationOptions& o, SegmentationResult& r) {
  const Eigen::Vector3d n = r.table->normal;
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> table_2d;
  const Eigen::Index hull_step = std::max<Eigen::Index>(1, r.table_points_C.cols() / 5000);
  for (Eigen::Index i = 0; i < r.table_points_C.cols(); i += hull_step)
    table_2d.emplace_back(e1.dot(r.table_points_C.col(i)), e2.dot(r.table_points_C.col(i)));
  const auto hull = detail::convexHull2d(table_2d);
  // The workspace's centre: where the optical axis (C's z) meets the plane, if in front of the camera.
  std::optional<Eigen::Vector3d> aim;
  if (!o.workspace && o.workspace_radius > 0.0 && std::abs(n.z()) > 1e-9 && -r.table->d / n.z() > 0.0)
    aim = Eigen::Vector3d(0.0, 0.0, -r.table->d / n.z());
  for (const auto& ci : cluster_indices) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int idx : ci) c += above.col(idx);
    c /= static_cast<double>(ci.size());
    if (detail::distanceOutsideHull(hull, Eigen::Vector2d(e1.dot(c), e2.dot(c))) > o.outside_table_margin)
      continue;
    if (aim) {
      const Eigen::Vector3d along = c - *aim;
      if ((along - along.dot(n) * n).norm() > o.workspace_radius) continue;  // clutter beyond the workspace
    }
    Cluster cl;
    cl.points_C.resize(3, static_cast<Eigen::Index>(ci.size()));
    for (std::size_t i = 0; i < ci.size(); ++i)
      cl.points_C.col(static_cast<Eigen::Index>(i)) = above.col(ci[i]);
    r.clusters.push_back(std::move(cl));
  }
  std::sort(r.clusters.begin(), r.clusters.end(),
            [](const Cluster& a, const Cluster& b) { return a.points_C.cols() > b.points_C.cols(); });
}

// 5. Normals: the least-variance direction of the neighbours within `radius` (m), toward the camera (the
//    outside of a surface seen from it).
void estimateNormals(Cluster& cl, double radius) {
  const detail::PointGrid cgrid(cl.points_C, radius);
  cl.normals_C.resize(3, cl.points_C.cols());
  for (Eigen::Index i = 0; i < cl.points_C.cols(); ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
    int n = 0;
    const Eigen::Vector3d pi = cl.points_C.col(i);
    cgrid.forEachWithin(pi, radius, [&](int j, double) {
      const Eigen::Vector3d d = cl.points_C.col(j) - pi;  // centred on the query for precision
      sum += d;
      sum2 += d * d.transpose();
      ++n;
    });
    Eigen::Vector3d nrm = -pi.normalized();  // too few neighbours: toward the camera
    if (n >= 3) {
      const Eigen::Matrix3d cov = sum2 / n - (sum / n) * (sum / n).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);
      nrm = es.eigenvectors().col(0);
      if (!nrm.allFinite() || nrm.norm() < 0.5) nrm = -pi.normalized();
    }
    if (nrm.dot(-pi) < 0) nrm = -nrm;
    cl.normals_C.col(i) = nrm.normalized();
  }
}

// 6. Full-resolution pixels of each cluster (organized frames): the cluster of the nearest downsampled point
//    within the cluster tolerance.
void assignPixels(const Cloud& cropped, const std::vector<int>& cropped_pixel, const SegmentationOptions& o,
                  SegmentationResult& r) {
  Eigen::Index total = 0;
  for (const auto& c : r.clusters) total += c.points_C.cols();
  Eigen::Matrix3Xd all(3, total);
  std::vector<int> owner;
  owner.reserve(static_cast<std::size_t>(total));
  for (std::size_t k = 0; k < r.clusters.size(); ++k) {
    all.middleCols(static_cast<Eigen::Index>(owner.size()), r.clusters[k].points_C.cols()) =
        r.clusters[k].points_C;
    owner.insert(owner.end(), static_cast<std::size_t>(r.clusters[k].points_C.cols()), static_cast<int>(k));
  }
  const double reach = std::min(o.cluster_tolerance, 2 * o.voxel_size);
  const detail::PointGrid agrid(all, reach);
  for (std::size_t i = 0; i < cropped.size(); ++i) {
    const Eigen::Vector3d p = cropped[i].getVector3fMap().cast<double>();
    const double h = r.table->distance(p);
    if (!(h > o.min_height && h < o.max_height)) continue;
    int best = -1;
    double best_d2 = 1e300;
    agrid.forEachWithin(p, reach, [&](int j, double d2) {
      if (d2 < best_d2) {
        best_d2 = d2;
        best = j;
      }
    });
    if (best >= 0)
      r.clusters[static_cast<std::size_t>(owner[static_cast<std::size_t>(best)])].pixels.push_back(
          cropped_pixel[i]);
  }
}

}  // namespace

SegmentationResult segmentTabletop(const Frame& frame, const SegmentationOptions& o) {
  checkOptions(o);
  SegmentationResult r;
  r.input_points = frame.numPoints();
  auto t0 = Clock::now();
  std::vector<int> cropped_pixel;
  const auto cropped = cropValidPoints(frame, o, r, cropped_pixel);
  r.stage_seconds.emplace_back("crop", since(t0));
  if (cropped->empty()) {
    r.status = SegmentationStatus::NoValidPoints;
    r.reason = r.valid_points == 0 ? "the frame has no valid points (" + std::to_string(r.input_points) +
                                         " points, all NaN: no sensor return)"
               : r.outside_workspace_points == r.valid_points
                   ? "no valid point inside the workspace box (" + std::to_string(r.valid_points) +
                         " valid points outside it: is the cell's camera pose right?)"
                   : "no valid point inside the crop box (" + std::to_string(r.valid_points) +
                         " valid points outside it)";
    return r;
  }
  t0 = Clock::now();
  const auto down = downsample(cropped, o.voxel_size);
  r.downsampled_points = down->size();
  r.stage_seconds.emplace_back("downsample", since(t0));
  t0 = Clock::now();
  const bool table = fitTablePlane(*down, down, o, r);
  r.stage_seconds.emplace_back("plane", since(t0));
  if (!table) return r;
  t0 = Clock::now();
  const Eigen::Matrix3Xd above = pointsAboveTable(*down, *r.table, o);
  const auto cluster_indices = euclideanClusters(above, o);
  r.stage_seconds.emplace_back("cluster", since(t0));
  t0 = Clock::now();
  keepClustersOnTable(above, cluster_indices, o, r);
  for (auto& cl : r.clusters) estimateNormals(cl, o.normal_radius);
  if (frame.organized() && !r.clusters.empty()) assignPixels(*cropped, cropped_pixel, o, r);
  r.stage_seconds.emplace_back("normals", since(t0));
  return r;
}

}  // namespace tipgrasp::perception
