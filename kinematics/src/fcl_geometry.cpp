#include "tipgrasp/kinematics/fcl_geometry.hpp"

#include <vector>

namespace tipgrasp::kinematics {

std::shared_ptr<fcl::CollisionGeometryd> makeFclMesh(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBd>>();
  std::vector<fcl::Vector3d> v;
  v.reserve(mesh.numVertices());
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) v.emplace_back(mesh.vertices.col(i));
  std::vector<fcl::Triangle> t;
  t.reserve(mesh.numTriangles());
  for (Eigen::Index i = 0; i < mesh.triangles.cols(); ++i)
    t.emplace_back(mesh.triangles(0, i), mesh.triangles(1, i), mesh.triangles(2, i));
  bvh->beginModel();
  bvh->addSubModel(v, t);
  bvh->endModel();
  bvh->computeLocalAABB();  // the mesh's box in its frame, for the callers' quick rejections
  return bvh;
}

std::shared_ptr<fcl::CollisionGeometryd> makeFclGeometry(const CollisionShape& s) {
  switch (s.type) {
    case CollisionShape::Type::Box:
      return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case CollisionShape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(s.size[0], s.size[1]);
    case CollisionShape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(s.size[0]);
    case CollisionShape::Type::Mesh:
      return makeFclMesh(*s.mesh);
  }
  return nullptr;
}

}  // namespace tipgrasp::kinematics
