#include "tipgrasp/perception/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <fstream>
#include <limits>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool hasField(const pcl::PCLPointCloud2& c, const std::string& name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

}  // namespace

Frame readCloudFile(const std::filesystem::path& file, const CloudFileOptions& options) {
  const std::string where = file.string();
  if (!std::filesystem::is_regular_file(file))
    throw FileError(describeMismatch(where, "a PCD or PLY point-cloud file", "no such file"));
  if (std::filesystem::file_size(file) == 0)
    throw FileError(describeMismatch(where, "a PCD or PLY point-cloud file", "an empty file"));
  const std::string ext = lower(file.extension().string());
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == ".pcd") {
    pcl::PCDReader reader;
    rc = reader.read(file.string(), blob);
  } else if (ext == ".ply") {
    pcl::PLYReader reader;
    rc = reader.read(file.string(), blob);
  } else {
    throw FileError(describeMismatch(where, "a .pcd or .ply file", "extension '" + ext + "'"));
  }
  if (rc < 0)
    throw FileError(
        describeMismatch(where, "a readable " + ext.substr(1) + " point cloud", "a malformed file"));
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z"))
    throw FileError(describeMismatch(where, "x, y, z fields", "a cloud without them"));
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw FileError(describeMismatch(where, "at least one point", "an empty cloud"));
  if (blob.data.size() < n * blob.point_step)
    throw FileError(describeMismatch(where, std::to_string(n) + " points of data", "a truncated file"));

  Frame f;
  f.origin = where;
  f.width = static_cast<int>(blob.width);
  f.height = static_cast<int>(blob.height);
  f.points_C.resize(3, static_cast<Eigen::Index>(n));
  const bool colour = hasField(blob, "rgb") || hasField(blob, "rgba");
  if (colour) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    f.rgb.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      f.points_C.col(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap();
      f.rgb[3 * i] = cloud[i].r;
      f.rgb[3 * i + 1] = cloud[i].g;
      f.rgb[3 * i + 2] = cloud[i].b;
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    for (std::size_t i = 0; i < n; ++i)
      f.points_C.col(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap();
  }
  // Treat inf like NaN (no return); scale to metres.
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  std::size_t valid = 0;
  for (Eigen::Index i = 0; i < f.points_C.cols(); ++i) {
    auto p = f.points_C.col(i);
    if (!p.allFinite()) {
      p.setConstant(std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    p *= static_cast<float>(options.unit_scale);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    ++valid;
  }
  if (valid > 0) {
    const double extent = (hi - lo).maxCoeff();
    if (extent > options.max_plausible_extent)
      throw FileError(describeMismatch(
          where, "a scene at most " + std::to_string(options.max_plausible_extent) + " m across (metres)",
          std::to_string(extent) + " m: is the cloud in millimetres? Give its unit (--unit mm)"));
  }
  return f;
}

void writePcd(const std::filesystem::path& file, const Frame& frame) {
  const std::size_t n = frame.numPoints();
  if (n != static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height))
    throw InvalidArgument(describeMismatch("writePcd " + file.string(), "width x height points",
                                           std::to_string(n) + " points for " + std::to_string(frame.width) +
                                               "x" + std::to_string(frame.height)));
  int rc = 0;
  if (!frame.rgb.empty()) {
    pcl::PointCloud<pcl::PointXYZRGB> c(static_cast<std::uint32_t>(frame.width),
                                        static_cast<std::uint32_t>(frame.height));
    for (std::size_t i = 0; i < n; ++i) {
      c[i].getVector3fMap() = frame.points_C.col(static_cast<Eigen::Index>(i));
      c[i].r = frame.rgb[3 * i];
      c[i].g = frame.rgb[3 * i + 1];
      c[i].b = frame.rgb[3 * i + 2];
    }
    c.is_dense = frame.numValid() == n;
    rc = pcl::io::savePCDFileBinary(file.string(), c);
  } else {
    pcl::PointCloud<pcl::PointXYZ> c(static_cast<std::uint32_t>(frame.width),
                                     static_cast<std::uint32_t>(frame.height));
    for (std::size_t i = 0; i < n; ++i)
      c[i].getVector3fMap() = frame.points_C.col(static_cast<Eigen::Index>(i));
    c.is_dense = frame.numValid() == n;
    rc = pcl::io::savePCDFileBinary(file.string(), c);
  }
  if (rc < 0)
    throw FileError(describeMismatch(file.string(), "a writable PCD file", "PCL could not write it"));
}

}  // namespace tipgrasp::perception
