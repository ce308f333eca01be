#pragma once
// A mesh's OBB tree (FCL's BVH) read from a record of its build in the cache folder, or built and its record
// stored there; internal to tipgrasp::grasping (ObjectModel builds its BVH with it).

#include <filesystem>
#include <memory>

#include "tipgrasp/kinematics/fcl_geometry.hpp"

namespace tipgrasp::grasping::detail {

/// Meshes of fewer triangles are built every time: FCL builds them in under ~2 ms, about what opening and
/// reading a record takes (bench_kinematics --benchmark_filter=ObbTree).
inline constexpr std::size_t kMinCachedObbTreeTriangles = 1000;

/// The OBB tree of `mesh`, the same nodes as kinematics::makeFclMesh(mesh). With an empty `cache_dir`, or
/// fewer than kMinCachedObbTreeTriangles triangles, it is built; else replayed from
/// `cache_dir`/obbtree-<content hash>.bin when that file is whole and fits the mesh, and otherwise built and
/// its record written there (atomically; a folder that cannot be written is only not used).
std::shared_ptr<fcl::CollisionGeometryd> loadOrBuildObbTree(const TriangleMesh& mesh,
                                                            const std::filesystem::path& cache_dir);

}  // namespace tipgrasp::grasping::detail
