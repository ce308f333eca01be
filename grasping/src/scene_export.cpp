#include "tipgrasp/grasping/scene_export.hpp"

#include <fstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

struct ColouredMesh {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> colour;
  std::vector<Eigen::Vector3i> t;
  void add(const TriangleMesh& m, const Pose& X, const Eigen::Vector3i& rgb) {
    const int base = static_cast<int>(v.size());
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) {
      v.push_back(X * Eigen::Vector3d(m.vertices.col(i)));
      colour.push_back(rgb);
    }
    for (Eigen::Index i = 0; i < m.triangles.cols(); ++i) t.push_back(m.triangles.col(i).array() + base);
  }
};

}  // namespace

void writeGraspScenePly(const std::filesystem::path& file, const ObjectModel& object,
                        const kinematics::HandModel& hand, const Eigen::VectorXd& q, const Pose& X_OH,
                        const std::vector<Contact>& contacts) {
  ColouredMesh scene;
  if (object.hasMesh()) {
    scene.add(object.mesh(), Pose::Identity(), {170, 170, 170});
  } else {  // a cloud: one 2 mm triangle per point, in its tangent plane
    for (Eigen::Index i = 0; i < object.surfacePoints().cols(); ++i) {
      const Eigen::Vector3d p = object.surfacePoints().col(i), n = object.surfaceNormals().col(i);
      const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
      TriangleMesh tri;
      tri.vertices.resize(3, 3);
      tri.vertices << p + 0.001 * a, p - 0.0005 * a + 0.00087 * b, p - 0.0005 * a - 0.00087 * b;
      tri.triangles = Eigen::Matrix3Xi(3, 1);
      tri.triangles << 0, 1, 2;
      scene.add(tri, Pose::Identity(), {170, 170, 170});
    }
  }
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  using T = kinematics::CollisionShape::Type;
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    for (const auto& s : hand.links()[l].collision) {
      TriangleMesh m;
      switch (s.type) {
        case T::Box:
          m = makeBox(s.size);
          break;
        case T::Cylinder:
          m = makeFrustum(s.size[0], s.size[0], s.size[1], 24);
          break;
        case T::Sphere:
          m = makeSphere(s.size[0], 2);
          break;
        case T::Mesh:
          m = *s.mesh;
          break;
      }
      scene.add(m, X_OH * data.X_HL[l] * s.X_LS, {60, 110, 220});
    }
  const TriangleMesh dot = makeSphere(0.003, 1);
  for (const auto& c : contacts) {
    Pose X = Pose::Identity();
    X.translation() = c.p;
    scene.add(dot, X, {230, 40, 40});
  }
  for (const auto& c : kinematics::fingertipContacts(hand, data)) {
    Pose X = Pose::Identity();
    X.translation() = X_OH * c.p;
    scene.add(makeSphere(0.002, 1), X, {40, 200, 60});
  }
  std::error_code ec;
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file);
  if (!out)
    throw FileError(describeMismatch(file.string(), "a writable scene file", "a path that cannot be opened"));
  out << "ply\nformat ascii 1.0\ncomment tipgrasp grasp scene, object frame, metres\n";
  out << "element vertex " << scene.v.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << scene.t.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < scene.v.size(); ++i)
    out << scene.v[i].x() << ' ' << scene.v[i].y() << ' ' << scene.v[i].z() << ' ' << scene.colour[i].x()
        << ' ' << scene.colour[i].y() << ' ' << scene.colour[i].z() << '\n';
  for (const auto& t : scene.t) out << "3 " << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
  if (!out) throw FileError(describeMismatch(file.string(), "a complete write", "a write error"));
}

}  // namespace tipgrasp::grasping
