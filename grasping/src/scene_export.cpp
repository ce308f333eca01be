#include "tipgrasp/grasping/scene_export.hpp"

#include <fstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/primitive_shapes.hpp"
#include "tipgrasp/kinematics/arm_model.hpp"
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

// The triangle mesh of one collision shape in its own frame.
TriangleMesh shapeMesh(const kinematics::CollisionShape& s) {
  using T = kinematics::CollisionShape::Type;
  switch (s.type) {
    case T::Box:
      return makeBox(s.size);
    case T::Cylinder:
      return makeFrustum(s.size[0], s.size[0], s.size[1], 24);
    case T::Sphere:
      return makeSphere(s.size[0], 2);
    case T::Mesh:
      break;
  }
  return *s.mesh;
}

// The hand's links at q with its root at X_FH in the scene's frame F.
void addHand(ColouredMesh& scene, const kinematics::HandModel& hand, const Eigen::VectorXd& q,
             const Pose& X_FH) {
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    for (const auto& s : hand.links()[l].collision)
      scene.add(shapeMesh(s), X_FH * data.X_HL[l] * s.X_LS, {60, 110, 220});
}

// The object's mesh, or for a cloud one 2 mm triangle per point in its tangent plane, at X_FO.
void addObject(ColouredMesh& scene, const ObjectModel& object, const Pose& X_FO) {
  if (object.hasMesh()) {
    scene.add(object.mesh(), X_FO, {170, 170, 170});
    return;
  }
  for (Eigen::Index i = 0; i < object.surfacePoints().cols(); ++i) {
    const Eigen::Vector3d p = object.surfacePoints().col(i), n = object.surfaceNormals().col(i);
    const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
    TriangleMesh tri;
    tri.vertices.resize(3, 3);
    tri.vertices << p + 0.001 * a, p - 0.0005 * a + 0.00087 * b, p - 0.0005 * a - 0.00087 * b;
    tri.triangles = Eigen::Matrix3Xi(3, 1);
    tri.triangles << 0, 1, 2;
    scene.add(tri, X_FO, {170, 170, 170});
  }
}

void writePly(const std::filesystem::path& file, const ColouredMesh& scene, const std::string& comment) {
  std::error_code ec;
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file);
  if (!out)
    throw FileError(describeMismatch(file.string(), "a writable scene file", "a path that cannot be opened"));
  out << "ply\nformat ascii 1.0\ncomment " << comment << "\n";
  out << "element vertex " << scene.v.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << scene.t.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < scene.v.size(); ++i)
    out << scene.v[i].x() << ' ' << scene.v[i].y() << ' ' << scene.v[i].z() << ' ' << scene.colour[i].x()
        << ' ' << scene.colour[i].y() << ' ' << scene.colour[i].z() << '\n';
  for (const auto& t : scene.t) out << "3 " << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
  if (!out) throw FileError(describeMismatch(file.string(), "a complete write", "a write error"));
}

}  // namespace

void writeGraspScenePly(const std::filesystem::path& file, const ObjectModel& object,
                        const kinematics::HandModel& hand, const Eigen::VectorXd& q, const Pose& X_OH,
                        const std::vector<Contact>& contacts) {
  ColouredMesh scene;
  addObject(scene, object, Pose::Identity());
  addHand(scene, hand, q, X_OH);
  const TriangleMesh dot = makeSphere(0.003, 1);
  for (const auto& c : contacts) {
    Pose X = Pose::Identity();
    X.translation() = c.p;
    scene.add(dot, X, {230, 40, 40});
  }
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  for (const auto& c : kinematics::fingertipContacts(hand, data)) {
    Pose X = Pose::Identity();
    X.translation() = X_OH * c.p;
    scene.add(makeSphere(0.002, 1), X, {40, 200, 60});
  }
  writePly(file, scene, "tipgrasp grasp scene, object frame, metres");
}

void writeCellScenePly(const std::filesystem::path& file, const kinematics::Cell& cell,
                       const kinematics::HandModel& hand, const Eigen::VectorXd& q_arm,
                       const Eigen::VectorXd& q_hand, const std::vector<PlacedObject>& objects) {
  if (!cell.arm) throw InvalidArgument(describeMismatch("writeCellScenePly", "a cell with an arm", "none"));
  ColouredMesh scene;
  for (const auto& box : cell.fixedBoxes()) scene.add(makeBox(box.size), box.X_WBox, {150, 110, 70});
  std::vector<Pose> X_BL;
  kinematics::armBodyPoses(*cell.arm, q_arm, X_BL);
  for (std::size_t b = 0; b < cell.arm->bodies().size(); ++b)
    for (const auto& s : cell.arm->bodies()[b].collision)
      scene.add(shapeMesh(s), cell.X_WB * X_BL[b] * s.X_LS, {240, 140, 30});
  addHand(scene, hand, q_hand, cell.X_WH(q_arm));
  for (const auto& o : objects) {
    if (!o.object) throw InvalidArgument(describeMismatch("writeCellScenePly", "objects", "a null one"));
    addObject(scene, *o.object, o.X_WO);
  }
  writePly(file, scene, "tipgrasp cell scene, world frame, metres");
}

}  // namespace tipgrasp::grasping
