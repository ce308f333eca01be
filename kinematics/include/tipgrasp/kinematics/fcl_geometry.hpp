#pragma once
/// FCL collision geometry from tipgrasp shapes (includes FCL: for modules that link it).

#include <fcl/fcl.h>

#include <memory>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

/// An FCL BVH (OBB) over a triangle mesh, in the mesh's frame. OBB rather than OBBRSS: FCL bounds a box or
/// cylinder shape tested against the mesh directly in an OBB, but fits an OBBRSS to its vertices (an eigen
/// decomposition per query); collision tests use only the OBB part of an OBBRSS, so the contacts are the same
/// (bench_planner's plans unchanged; BM_ValidateFound 10-25% faster).
std::shared_ptr<fcl::CollisionGeometryd> makeFclMesh(const TriangleMesh& mesh);

/// The FCL geometry of one link collision shape, in the shape's frame S (see CollisionShape::X_LS).
std::shared_ptr<fcl::CollisionGeometryd> makeFclGeometry(const CollisionShape& shape);

}  // namespace tipgrasp::kinematics
