#pragma once
/// FCL collision geometry from tipgrasp shapes (includes FCL: for modules that link it).

#include <fcl/fcl.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "tipgrasp/core/types.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::kinematics {

/// An FCL BVH (OBB) over a triangle mesh, in the mesh's frame. OBB rather than OBBRSS: FCL bounds a box or
/// cylinder shape tested against the mesh directly in an OBB, but fits an OBBRSS to its vertices (an eigen
/// decomposition per query); collision tests use only the OBB part of an OBBRSS, so the contacts are the same
/// (bench_planner's plans unchanged; BM_ValidateFound 10-25% faster).
std::shared_ptr<fcl::CollisionGeometryd> makeFclMesh(const TriangleMesh& mesh);

/// What FCL's OBB-tree build of one mesh computed: the box it fitted at every node, in build order (2T − 1
/// boxes for T triangles), and at every split, the side each of the node's triangles went to (1: the second
/// child), in build order. Replaying it (replayFclMesh) gives the same tree, node for node and bit for bit,
/// without the fits (each a covariance, a 3 × 3 eigen solve and a pass over the node's triangles).
struct ObbTreeRecord {
  std::vector<fcl::OBBd> boxes;
  std::vector<std::uint8_t> sides;
};

/// makeFclMesh that also fills `record` with what the build computed.
std::shared_ptr<fcl::BVHModel<fcl::OBBd>> makeFclMesh(const TriangleMesh& mesh, ObbTreeRecord& record);

/// The OBB tree of `mesh` rebuilt from a record of its build: the same nodes as makeFclMesh(mesh). Returns
/// nullptr if the record does not fit the mesh (the build asked for another number of boxes or sides).
std::shared_ptr<fcl::BVHModel<fcl::OBBd>> replayFclMesh(const TriangleMesh& mesh,
                                                        const ObbTreeRecord& record);

/// The FCL geometry of one link collision shape, in the shape's frame S (see CollisionShape::X_LS).
std::shared_ptr<fcl::CollisionGeometryd> makeFclGeometry(const CollisionShape& shape);

}  // namespace tipgrasp::kinematics
