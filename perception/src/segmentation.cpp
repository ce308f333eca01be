#include "tipgrasp/perception/segmentation.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <chrono>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/detail/convex_hull_2d.hpp"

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

SegmentationResult segmentTabletop(const Frame& frame, const SegmentationOptions& o) {
  checkOptions(o);
  SegmentationResult r;
  r.input_points = frame.numPoints();

  // 1. Crop and NaN removal, remembering each point's pixel.
  auto t0 = Clock::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cropped(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> cropped_pixel;
  cropped->reserve(frame.numPoints());
  const Eigen::Vector3f lo = o.crop_min.cast<float>(), hi = o.crop_max.cast<float>();
  for (Eigen::Index i = 0; i < frame.points_C.cols(); ++i) {
    const Eigen::Vector3f p = frame.points_C.col(i);
    if (!p.allFinite()) continue;
    ++r.valid_points;
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    cropped->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    cropped_pixel.push_back(static_cast<int>(i));
  }
  r.stage_seconds.emplace_back("crop", since(t0));
  if (cropped->empty()) {
    r.status = SegmentationStatus::NoValidPoints;
    r.reason = r.valid_points == 0 ? "the frame has no valid points (" + std::to_string(r.input_points) +
                                         " points, all NaN: no sensor return)"
                                   : "no valid point inside the crop box (" + std::to_string(r.valid_points) +
                                         " valid points outside it)";
    return r;
  }

  // 2. Voxel grid.
  t0 = Clock::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr down(new pcl::PointCloud<pcl::PointXYZ>);
  {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cropped);
    const auto leaf = static_cast<float>(o.voxel_size);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.filter(*down);
  }
  r.downsampled_points = down->size();
  r.stage_seconds.emplace_back("downsample", since(t0));

  // 3. RANSAC table plane.
  t0 = Clock::now();
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices inliers;
  if (down->size() >= 3) {
    pcl::SACSegmentation<pcl::PointXYZ> sac;
    sac.setOptimizeCoefficients(true);
    sac.setModelType(pcl::SACMODEL_PLANE);
    sac.setMethodType(pcl::SAC_RANSAC);
    sac.setDistanceThreshold(o.plane_distance);
    sac.setMaxIterations(o.plane_iterations);
    sac.setInputCloud(down);
    sac.segment(inliers, coefficients);
  }
  r.stage_seconds.emplace_back("plane", since(t0));
  const double share = down->empty() ? 0.0 : static_cast<double>(inliers.indices.size()) / down->size();
  if (coefficients.values.size() != 4 || share < o.min_table_share) {
    r.status = SegmentationStatus::NoTable;
    r.reason = "no plane holds " + std::to_string(static_cast<int>(100 * o.min_table_share)) +
               "% of the points (the largest holds " + std::to_string(static_cast<int>(100 * share)) +
               "%): is there a table in view?";
    return r;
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
    const Eigen::Vector3d p = (*down)[inliers.indices[i]].getVector3fMap().cast<double>();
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
    return r;
  }
  r.table = table;

  // 4. Points above the table, then Euclidean clusters.
  t0 = Clock::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr above(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : *down) {
    const double h = table.distance(p.getVector3fMap().cast<double>());
    if (h > o.min_height && h < o.max_height) above->push_back(p);
  }
  std::vector<pcl::PointIndices> cluster_indices;
  if (!above->empty()) {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(above);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(o.cluster_tolerance);
    ec.setMinClusterSize(o.min_cluster_points);
    ec.setMaxClusterSize(o.max_cluster_points);
    ec.setSearchMethod(tree);
    ec.setInputCloud(above);
    ec.extract(cluster_indices);
  }
  // Keep clusters standing on the table: their centroid projects inside the table's hull (with a margin).
  const Eigen::Vector3d e1 = table.normal.unitOrthogonal(), e2 = table.normal.cross(e1);
  std::vector<Eigen::Vector2d> table_2d;
  table_2d.reserve(static_cast<std::size_t>(r.table_points_C.cols()));
  for (Eigen::Index i = 0; i < r.table_points_C.cols(); ++i)
    table_2d.emplace_back(e1.dot(r.table_points_C.col(i)), e2.dot(r.table_points_C.col(i)));
  const auto hull = detail::convexHull2d(table_2d);
  for (const auto& ci : cluster_indices) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int idx : ci.indices) c += (*above)[idx].getVector3fMap().cast<double>();
    c /= static_cast<double>(ci.indices.size());
    if (detail::distanceOutsideHull(hull, Eigen::Vector2d(e1.dot(c), e2.dot(c))) > o.outside_table_margin)
      continue;
    Cluster cl;
    cl.points_C.resize(3, static_cast<Eigen::Index>(ci.indices.size()));
    for (std::size_t i = 0; i < ci.indices.size(); ++i)
      cl.points_C.col(static_cast<Eigen::Index>(i)) = (*above)[ci.indices[i]].getVector3fMap().cast<double>();
    r.clusters.push_back(std::move(cl));
  }
  // Largest first, so ids are stable across frames of the same scene.
  std::sort(r.clusters.begin(), r.clusters.end(),
            [](const Cluster& a, const Cluster& b) { return a.points_C.cols() > b.points_C.cols(); });
  r.stage_seconds.emplace_back("cluster", since(t0));

  // 5. Normals, toward the camera (the outside of a surface seen from it).
  t0 = Clock::now();
  for (auto& cl : r.clusters) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
    for (Eigen::Index i = 0; i < cl.points_C.cols(); ++i) {
      const Eigen::Vector3f p = cl.points_C.col(i).cast<float>();
      pts->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    }
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    ne.setSearchMethod(tree);
    ne.setInputCloud(pts);
    ne.setRadiusSearch(o.normal_radius);
    ne.setViewPoint(0, 0, 0);
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    cl.normals_C.resize(3, cl.points_C.cols());
    for (Eigen::Index i = 0; i < cl.points_C.cols(); ++i) {
      Eigen::Vector3d n = normals[static_cast<std::size_t>(i)].getNormalVector3fMap().cast<double>();
      // Too few neighbours for a normal: point it at the camera.
      if (!n.allFinite() || n.norm() < 0.5) n = -cl.points_C.col(i).normalized();
      cl.normals_C.col(i) = n.normalized();
    }
  }
  // Full-resolution pixels of each cluster (organized frames): the nearest downsampled cluster point.
  if (frame.organized() && !r.clusters.empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr all(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<int> owner;
    for (std::size_t k = 0; k < r.clusters.size(); ++k)
      for (Eigen::Index i = 0; i < r.clusters[k].points_C.cols(); ++i) {
        const Eigen::Vector3f p = r.clusters[k].points_C.col(i).cast<float>();
        all->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
        owner.push_back(static_cast<int>(k));
      }
    pcl::KdTreeFLANN<pcl::PointXYZ> kd;
    kd.setInputCloud(all);
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    const float max_d2 = static_cast<float>(o.cluster_tolerance * o.cluster_tolerance);
    for (std::size_t i = 0; i < cropped->size(); ++i) {
      const auto& p = (*cropped)[i];
      const double h = table.distance(p.getVector3fMap().cast<double>());
      if (!(h > o.min_height && h < o.max_height)) continue;
      if (kd.nearestKSearch(p, 1, idx, d2) == 1 && d2[0] <= max_d2)
        r.clusters[owner[idx[0]]].pixels.push_back(cropped_pixel[i]);
    }
  }
  r.stage_seconds.emplace_back("normals", since(t0));
  return r;
}

}  // namespace tipgrasp::perception
