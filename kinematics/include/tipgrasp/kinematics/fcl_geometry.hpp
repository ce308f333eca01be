#pragma once
/// FCL collision geometry from tipgrasp shapes (includes FCL: for modules that link it).

#include <fcl/fcl.h>

#include <memory>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

/// An FCL BVH (OBBRSS) over a triangle mesh, in the mesh's frame.
std::shared_ptr<fcl::CollisionGeometryd> makeFclMesh(const TriangleMesh& mesh);

/// The FCL geometry of one link collision shape, in the shape's frame S (see CollisionShape::X_LS).
std::shared_ptr<fcl::CollisionGeometryd> makeFclGeometry(const CollisionShape& shape);

}  // namespace tipgrasp::kinematics
