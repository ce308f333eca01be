// The OBB tree rebuilt from a record of its build against the tree FCL builds itself: the same nodes, bit for
// bit, and so the same answers to every query; a record of another mesh is refused, never half-used.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tipgrasp/core/random_geometry.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/kinematics/fcl_geometry.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::kinematics;

const TriangleMesh& glue() {  // a real scan, 5 256 triangles, millimetres
  static const TriangleMesh m =
      loadTriangleMesh(std::filesystem::path(TIPGRASP_DATA_DIR) / "objects/glue_mm.stl");
  return m;
}

void expectSameTree(const fcl::BVHModel<fcl::OBBd>& a, const fcl::BVHModel<fcl::OBBd>& b) {
  ASSERT_EQ(a.getNumBVs(), b.getNumBVs());
  for (int i = 0; i < a.getNumBVs(); ++i) {
    const auto& na = a.getBV(i);
    const auto& nb = b.getBV(i);
    ASSERT_EQ(na.first_child, nb.first_child) << "node " << i;
    ASSERT_EQ(na.first_primitive, nb.first_primitive) << "node " << i;
    ASSERT_EQ(na.num_primitives, nb.num_primitives) << "node " << i;
    ASSERT_EQ(na.bv.axis, nb.bv.axis) << "node " << i;  // exact: the replay hands back the fitted boxes
    ASSERT_EQ(na.bv.To, nb.bv.To) << "node " << i;
    ASSERT_EQ(na.bv.extent, nb.bv.extent) << "node " << i;
  }
}

TEST(ObbTreeRecord, ReplayedTreeIsFclsOwnNodeForNode) {
  const auto& mesh = glue();
  const auto fcl_own = std::static_pointer_cast<fcl::BVHModel<fcl::OBBd>>(makeFclMesh(mesh));
  ObbTreeRecord record;
  const auto recorded = makeFclMesh(mesh, record);
  EXPECT_EQ(record.boxes.size(), 2 * mesh.numTriangles() - 1);
  EXPECT_GT(record.sides.size(), mesh.numTriangles());  // every triangle is sorted at every level above it
  const auto replayed = replayFclMesh(mesh, record);
  ASSERT_NE(replayed, nullptr);
  expectSameTree(*fcl_own, *recorded);  // recording does not change the build
  expectSameTree(*fcl_own, *replayed);
  EXPECT_EQ(replayed->aabb_local.min_, fcl_own->aabb_local.min_);
  EXPECT_EQ(replayed->aabb_local.max_, fcl_own->aabb_local.max_);
}

TEST(ObbTreeRecord, ReplayedTreeAnswersEveryQueryAsFclsOwn) {
  const auto& mesh = glue();
  const auto fcl_own = makeFclMesh(mesh);
  ObbTreeRecord record;
  makeFclMesh(mesh, record);
  const std::shared_ptr<fcl::CollisionGeometryd> replayed = replayFclMesh(mesh, record);
  ASSERT_NE(replayed, nullptr);
  const auto probe = std::make_shared<fcl::Boxd>(10.0, 4.0, 25.0);  // mm, like the mesh
  const Eigen::Vector3d lo = fcl_own->aabb_local.min_, hi = fcl_own->aabb_local.max_;
  Rng rng(7);
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = uniformRotation(rng).toRotationMatrix();
    for (int d = 0; d < 3; ++d) X.translation()[d] = rng.uniform(lo[d], hi[d]);
    fcl::CollisionRequestd req(16, true);
    fcl::CollisionResultd ra, rb;
    fcl::collide(fcl_own.get(), fcl::Transform3d::Identity(), probe.get(), X, req, ra);
    fcl::collide(replayed.get(), fcl::Transform3d::Identity(), probe.get(), X, req, rb);
    ASSERT_EQ(ra.numContacts(), rb.numContacts()) << "pose " << k;
    for (std::size_t c = 0; c < ra.numContacts(); ++c) {
      EXPECT_EQ(ra.getContact(c).b1, rb.getContact(c).b1);
      EXPECT_EQ(ra.getContact(c).penetration_depth, rb.getContact(c).penetration_depth);
    }
    hits += ra.isCollision();
  }
  EXPECT_GT(hits, 20);  // the poses probe the surface, not only free space
  EXPECT_LT(hits, 200);
}

TEST(ObbTreeRecord, ARecordOfAnotherMeshIsRefused) {
  const auto& mesh = glue();
  ObbTreeRecord record;
  makeFclMesh(mesh, record);
  TriangleMesh fewer = mesh;  // one triangle less: the record holds two boxes too many
  fewer.triangles.conservativeResize(3, fewer.triangles.cols() - 1);
  EXPECT_EQ(replayFclMesh(fewer, record), nullptr);
  ObbTreeRecord short_sides = record;  // the boxes fit, the splits run out
  short_sides.sides.pop_back();
  EXPECT_EQ(replayFclMesh(mesh, short_sides), nullptr);
  ObbTreeRecord long_sides = record;  // splits left over
  long_sides.sides.push_back(1);
  EXPECT_EQ(replayFclMesh(mesh, long_sides), nullptr);
  EXPECT_EQ(replayFclMesh(TriangleMesh{}, record), nullptr);
}

}  // namespace
