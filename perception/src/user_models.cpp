#include "tipgrasp/perception/user_models.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cctype>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/perception/cloud_io.hpp"

namespace tipgrasp::perception {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Points (metres) with outward unit normals from a PCD model.
grasping::ObjectModel loadCloudModel(const UserModel& m, const grasping::ObjectModelOptions& options) {
  CloudFileOptions co;
  co.unit_scale = m.unit_scale;
  const Frame f = readCloudFile(m.file, co);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < f.points_C.cols(); ++i)
    if (f.points_C.col(i).allFinite())
      cloud->push_back(pcl::PointXYZ(f.points_C(0, i), f.points_C(1, i), f.points_C(2, i)));
  if (cloud->size() < 50)
    throw FileError(describeMismatch(m.file.string(), "a point-cloud model with at least 50 valid points",
                                     std::to_string(cloud->size()) + " valid points"));
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(15);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(cloud->size())), N(3, P.cols());
  for (Eigen::Index i = 0; i < P.cols(); ++i)
    P.col(i) = (*cloud)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>();
  const Eigen::Vector3d centroid = P.rowwise().mean();
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    Eigen::Vector3d n = normals[static_cast<std::size_t>(i)].getNormalVector3fMap().cast<double>();
    if (!n.allFinite() || n.norm() < 0.5) continue;  // too few neighbours for a plane
    n.normalize();
    if (n.dot(P.col(i) - centroid) < 0) n = -n;
    P.col(kept) = P.col(i);
    N.col(kept++) = n;
  }
  grasping::ObjectModelOptions o = options;
  o.unit_scale = 1.0;  // readCloudFile applied the unit
  return grasping::ObjectModel::fromCloud(m.name, P.leftCols(kept), N.leftCols(kept), o);
}

}  // namespace

UserModel parseUserModel(const std::string& text) {
  const auto bad = [&](const std::string& what) {
    return InvalidArgument(describeMismatch("--model", "NAME=PATH[:UNIT] with UNIT m, cm or mm",
                                            "'" + text + "' (" + what + ")"));
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  UserModel m;
  m.name = text.substr(0, eq);
  std::string path = text.substr(eq + 1);
  if (m.name.empty()) throw bad("no name");
  const auto colon = path.rfind(':');
  if (colon != std::string::npos && path.find('/', colon) == std::string::npos) {
    try {
      m.unit_scale = grasping::unitScale(path.substr(colon + 1));
    } catch (const InvalidArgument&) {
      throw bad("unknown unit '" + path.substr(colon + 1) + "'");
    }
    path = path.substr(0, colon);
  }
  if (path.empty()) throw bad("no path");
  m.file = path;
  return m;
}

grasping::ObjectModel loadUserModel(const UserModel& m, grasping::ObjectModelOptions options) {
  if (!std::filesystem::is_regular_file(m.file))
    throw FileError(describeMismatch("--model " + m.name, "an existing mesh or cloud file",
                                     m.file.string() + " does not exist"));
  if (lower(m.file.extension().string()) == ".pcd") return loadCloudModel(m, options);
  options.unit_scale = m.unit_scale;
  try {
    return grasping::ObjectModel::fromFile(m.name, m.file, options);
  } catch (const ModelError& e) {
    const std::string what = e.what();
    if (what.find("unit") == std::string::npos) throw;
    throw ModelError("--model " + m.name + ": " + what + " (with --model: " + m.name + "=" + m.file.string() +
                     ":mm)");
  }
}

}  // namespace tipgrasp::perception
