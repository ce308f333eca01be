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

}  // namespace tipgrasp::kinematics
