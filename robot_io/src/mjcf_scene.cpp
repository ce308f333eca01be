#include "detail/mjcf_scene.hpp"

#include <Eigen/Geometry>
#include <cstdio>
#include <sstream>

namespace tipgrasp::robot_io::detail {
namespace {

// Geom contact classes: the environment (table, bin, obstacles), the objects, the hand, the arm. The arm
// touches only the objects (its motion was checked against the cell); the hand and the arm never touch
// each other or themselves (checked at planning).
constexpr const char* kEnvironment = R"(contype="1" conaffinity="3")";
constexpr const char* kObject = R"(contype="1" conaffinity="7")";
constexpr const char* kHand = R"(contype="2" conaffinity="0")";
constexpr const char* kArm = R"(contype="4" conaffinity="0")";

std::string num(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

std::string poseAttributes(const Pose& X) {
  const Eigen::Quaterniond q(X.linear());
  return "pos=\"" + vec(X.translation()) + "\" quat=\"" + num(q.w()) + " " + num(q.x()) + " " + num(q.y()) +
         " " + num(q.z()) + "\"";
}

void boxGeom(std::ostream& out, const std::string& name, const Pose& X, const Eigen::Vector3d& size,
             const char* contact, const std::string& extra = "") {
  out << "<geom name=\"" << name << "\" type=\"box\" " << poseAttributes(X) << " size=\"" << vec(0.5 * size)
      << "\" " << contact << " " << extra << "/>\n";
}

// A link's collision shapes as geoms (meshes as their vertices: MuJoCo collides their convex hull).
void shapeGeoms(std::ostream& out, std::ostream& assets, const std::string& prefix,
                const std::vector<kinematics::CollisionShape>& shapes, const char* contact, double density,
                double erosion = 0.0) {
  using Type = kinematics::CollisionShape::Type;
  const std::string extra = "density=\"" + num(density) + "\"";
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const auto& shape = shapes[s];
    const std::string name = prefix + "_" + std::to_string(s);
    switch (shape.type) {
      case Type::Box:
        boxGeom(out, name, shape.X_LS, (shape.size.array() - 2.0 * erosion).max(0.001).matrix(), contact,
                extra);
        break;
      case Type::Cylinder:
        out << "<geom name=\"" << name << "\" type=\"cylinder\" " << poseAttributes(shape.X_LS) << " size=\""
            << num(shape.size.x()) << " " << num(0.5 * shape.size.y()) << "\" " << contact << " " << extra
            << "/>\n";
        break;
      case Type::Sphere:
        out << "<geom name=\"" << name << "\" type=\"sphere\" " << poseAttributes(shape.X_LS) << " size=\""
            << num(shape.size.x()) << "\" " << contact << " " << extra << "/>\n";
        break;
      case Type::Mesh:
        if (!shape.mesh || shape.mesh->numVertices() < 4) break;
        assets << "<mesh name=\"" << name << "\" vertex=\"";
        for (Eigen::Index v = 0; v < shape.mesh->vertices.cols(); ++v)
          assets << vec(shape.mesh->vertices.col(v)) << " ";
        assets << "\"/>\n";
        out << "<geom name=\"" << name << "\" type=\"mesh\" mesh=\"" << name << "\" "
            << poseAttributes(shape.X_LS) << " " << contact << " " << extra << "/>\n";
        break;
    }
  }
}

void armBodies(std::ostream& out, std::ostream& assets, const kinematics::Cell& cell,
               const kinematics::HandModel& hand, const PhysicsOptions& o);

void handLink(std::ostream& out, std::ostream& assets, const kinematics::HandModel& hand, int link,
              const PhysicsOptions& o) {
  const auto& l = hand.links()[static_cast<std::size_t>(link)];
  // A fingertip's link, for the erosion: the first link from its frame's link towards the root that has
  // collision shapes (as GraspValidator counts it).
  bool fingertip_link = false;
  for (const auto& tip : hand.fingertips()) {
    int k = tip.link;
    while (hand.links()[static_cast<std::size_t>(k)].collision.empty() &&
           hand.links()[static_cast<std::size_t>(k)].parent_joint >= 0)
      k = hand.joints()[static_cast<std::size_t>(hand.links()[static_cast<std::size_t>(k)].parent_joint)]
              .parent_link;
    if (k == link) fingertip_link = true;
  }
  for (std::size_t i = 0; i < hand.fingertips().size(); ++i) {
    const auto& tip = hand.fingertips()[i];
    if (tip.link != link) continue;
    out << "<geom name=\"pad_" << i << "\" type=\"sphere\" pos=\"" << vec(tip.p_L - o.pad_radius * tip.n_L)
        << "\" size=\"" << num(o.pad_radius) << "\" " << kHand << "/>\n";
  }
  shapeGeoms(out, assets, "hand_" + l.name, l.collision, kHand, 500.0,
             fingertip_link ? o.fingertip_link_erosion : o.other_link_erosion);
  for (const int j : l.child_joints) {
    const auto& joint = hand.joints()[static_cast<std::size_t>(j)];
    out << "<body name=\"hand_" << hand.links()[static_cast<std::size_t>(joint.child_link)].name << "\" "
        << poseAttributes(joint.X_PJ) << ">\n";
    if (joint.type != kinematics::JointType::Fixed)
      out << "<joint name=\"hand_" << joint.name << "\" type=\""
          << (joint.type == kinematics::JointType::Prismatic ? "slide" : "hinge") << "\" axis=\""
          << vec(joint.axis) << "\" limited=\"true\" range=\"" << num(joint.lower) << " " << num(joint.upper)
          << "\" damping=\"1\" armature=\"0.01\"/>\n";
    handLink(out, assets, hand, joint.child_link, o);
    out << "</body>\n";
  }
}

int rootLink(const kinematics::HandModel& hand) {
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    if (hand.links()[l].parent_joint < 0) return static_cast<int>(l);
  return 0;
}

void armBodies(std::ostream& out, std::ostream& assets, const kinematics::Cell& cell,
               const kinematics::HandModel& hand, const PhysicsOptions& o) {
  const auto& arm = *cell.arm;
  out << "<body name=\"arm_base\" " << poseAttributes(cell.X_WB) << ">\n";
  shapeGeoms(out, assets, "arm_body0", arm.bodies()[0].collision, kArm, 100.0);
  for (int k = 0; k < arm.numJoints(); ++k) {
    const auto& joint = arm.joints()[static_cast<std::size_t>(k)];
    out << "<body name=\"arm_body" << k + 1 << "\" " << poseAttributes(joint.X_PJ) << ">\n";
    out << "<joint name=\"arm_" << joint.name << "\" type=\""
        << (joint.type == kinematics::JointType::Prismatic ? "slide" : "hinge") << "\" axis=\""
        << vec(joint.axis) << "\" limited=\"false\" armature=\"10000\"/>\n";
    shapeGeoms(out, assets, "arm_body" + std::to_string(k + 1),
               arm.bodies()[static_cast<std::size_t>(k + 1)].collision, kArm, 100.0);
  }
  out << "<body name=\"hand_root\" " << poseAttributes(arm.X_LnT() * cell.X_TH) << ">\n";
  handLink(out, assets, hand, rootLink(hand), o);
  out << "</body>\n";
  for (int k = 0; k < arm.numJoints(); ++k) out << "</body>\n";
  out << "</body>\n";
}

void objectBodies(std::ostream& out, std::ostream& assets, const std::vector<SceneObject>& objects,
                  const PhysicsOptions& o) {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& mesh = objects[i].object->mesh();
    const std::string name = "object_" + std::to_string(i);
    assets << "<mesh name=\"" << name << "\" vertex=\"";
    for (Eigen::Index v = 0; v < mesh.vertices.cols(); ++v) assets << vec(mesh.vertices.col(v)) << " ";
    assets << "\"/>\n";
    out << "<body name=\"" << name << "\" " << poseAttributes(objects[i].X_WO) << ">\n<freejoint/>\n"
        << "<geom name=\"" << name << "\" type=\"mesh\" mesh=\"" << name << "\" "
        << (objects[i].object->mass() ? "mass=\"" + num(*objects[i].object->mass())
                                      : "density=\"" + num(o.density))
        << "\" " << kObject << "/>\n</body>\n";
  }
}

}  // namespace

std::string mjcfScene(const kinematics::Cell& cell, const kinematics::HandModel& hand,
                      const std::vector<SceneObject>& objects, const PhysicsOptions& o) {
  std::ostringstream body, assets;
  body << "<worldbody>\n";
  // Rolling resistance on the environment's contacts (condim and friction combine by maximum).
  const std::string rolling =
      "condim=\"6\" friction=\"" + num(o.friction) + " 0.005 " + num(o.rolling_friction) + "\"";
  for (const auto& b : cell.fixedBoxes())
    boxGeom(body, "env_" + b.name, b.X_WBox, b.size, kEnvironment, rolling);
  armBodies(body, assets, cell, hand, o);
  objectBodies(body, assets, objects, o);
  body << "</worldbody>\n";
  std::ostringstream xml;
  xml << "<mujoco model=\"tipgrasp\">\n"
      << "<compiler angle=\"radian\" inertiafromgeom=\"true\" boundmass=\"0.001\" boundinertia=\"1e-7\"/>\n"
      << "<option timestep=\"" << num(o.timestep)
      << "\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\"100\" noslip_iterations=\"30\"/>\n"
      << "<default><geom friction=\"" << num(o.friction) << " 0.005 0.0001\" condim=\"3\" solref=\""
      << num(o.contact_time_constant) << " 1\" solimp=\"0.99 0.9999 0.001\"/></default>\n"
      << "<asset>\n"
      << assets.str() << "</asset>\n"
      << body.str();
  // The hand's mimic joints follow their source: θ = offset + multiplier · q_source.
  xml << "<equality>\n";
  for (const auto& j : hand.joints())
    if (j.is_mimic && j.source >= 0) {
      const auto& src =
          hand.joints()[static_cast<std::size_t>(hand.actuatedJoints()[static_cast<std::size_t>(j.source)])];
      xml << "<joint joint1=\"hand_" << j.name << "\" joint2=\"hand_" << src.name << "\" polycoef=\""
          << num(j.offset) << " " << num(j.multiplier) << " 0 0 0\"/>\n";
    }
  xml << "</equality>\n<actuator>\n";
  for (int k = 0; k < hand.numActuated(); ++k) {
    const auto& j =
        hand.joints()[static_cast<std::size_t>(hand.actuatedJoints()[static_cast<std::size_t>(k)])];
    xml << "<position name=\"act_" << k << "\" joint=\"hand_" << j.name << "\" kp=\"" << num(o.hand_stiffness)
        << "\" forcelimited=\"true\" forcerange=\"" << num(-o.hand_torque_limit) << " "
        << num(o.hand_torque_limit) << "\" ctrllimited=\"true\" ctrlrange=\"" << num(hand.lowerLimits()[k])
        << " " << num(hand.upperLimits()[k]) << "\"/>\n";
  }
  xml << "</actuator>\n</mujoco>\n";
  return xml.str();
}

}  // namespace tipgrasp::robot_io::detail
