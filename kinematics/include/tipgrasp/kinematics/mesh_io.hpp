#pragma once
/// Triangle-mesh loading (STL, PLY, OBJ, DAE, ...) through Assimp. Vertices are returned as stored in the
/// file times `scale` (no re-centring), duplicates joined, faces triangulated.

#include <Eigen/Core>
#include <filesystem>

#include "tipgrasp/core/types.hpp"

namespace tipgrasp::kinematics {

/// Throws FileError if the file is missing, unreadable or holds no triangles.
TriangleMesh loadTriangleMesh(const std::filesystem::path& file,
                              const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// A file's vertices with their per-vertex normals (as stored, not renormalized), for point clouds such as a
/// face-less PLY with nx, ny, nz. `normals` is empty if the file has none.
struct PointCloudWithNormals {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
};

/// Reads every vertex of the file (faces, if any, are ignored). Throws FileError if missing, unreadable or
/// empty.
PointCloudWithNormals loadPointCloud(const std::filesystem::path& file);

}  // namespace tipgrasp::kinematics
