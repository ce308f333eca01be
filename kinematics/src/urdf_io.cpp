#include "detail/urdf_io.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <map>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/mesh_io.hpp"

namespace tipgrasp::kinematics::detail {

Pose toPose(const urdf::Pose& p) {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

std::filesystem::path resolveMeshPath(const std::string& uri, const std::filesystem::path& base_dir,
                                      const std::string& where) {
  std::string path = uri;
  if (path.rfind("file://", 0) == 0) return path.substr(7);
  if (path.rfind("package://", 0) == 0) {
    // package://<pkg>/<rest>: resolved relative to the URDF's folder (tipgrasp hands are self-contained).
    const auto rest = path.substr(10);
    const auto slash = rest.find('/');
    if (slash == std::string::npos)
      throw ModelError(describeMismatch(where, "a mesh URI package://<package>/<path>", uri));
    return base_dir / rest.substr(slash + 1);
  }
  std::filesystem::path p(path);
  return p.is_absolute() ? p : base_dir / p;
}

CollisionShape toShape(const urdf::Collision& col, const std::filesystem::path& base_dir,
                       const std::string& where) {
  CollisionShape s;
  s.X_LS = toPose(col.origin);
  if (!col.geometry) throw ModelError(describeMismatch(where, "a collision geometry", "none"));
  switch (col.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*col.geometry);
      s.type = CollisionShape::Type::Box;
      s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*col.geometry);
      s.type = CollisionShape::Type::Cylinder;
      s.size = Eigen::Vector3d(c.radius, c.length, 0.0);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& c = static_cast<const urdf::Sphere&>(*col.geometry);
      s.type = CollisionShape::Type::Sphere;
      s.size = Eigen::Vector3d(c.radius, 0.0, 0.0);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*col.geometry);
      s.type = CollisionShape::Type::Mesh;
      s.size = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      s.mesh = std::make_shared<TriangleMesh>(
          loadTriangleMesh(resolveMeshPath(m.filename, base_dir, where), s.size));
      break;
    }
    default:
      throw ModelError(
          describeMismatch(where, "a box, cylinder, sphere or mesh", "an unknown geometry type"));
  }
  if (s.type != CollisionShape::Type::Mesh) {
    const int n =
        s.type == CollisionShape::Type::Box ? 3 : (s.type == CollisionShape::Type::Cylinder ? 2 : 1);
    for (int i = 0; i < n; ++i)
      if (!(s.size[i] > 0.0) || !std::isfinite(s.size[i]))
        throw ModelError(describeMismatch(where, "positive finite shape dimensions",
                                          "a dimension of " + std::to_string(s.size[i])));
  }
  return s;
}

Eigen::Vector3d readVector3(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw ModelError(describeMismatch(where, "an array of 3 numbers", j.dump()));
  Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite()) throw ModelError(describeMismatch(where, "finite numbers", j.dump()));
  return v;
}

void checkJointsFormATree(const std::string& urdf_xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  // Not well-formed XML is refused here: urdfdom's TinyXML 1 reads on past such errors (a '<' followed by
  // blanks, say) and would meet the joints this function exists to check unchecked.
  if (doc.Parse(urdf_xml.c_str(), urdf_xml.size()) != tinyxml2::XML_SUCCESS)
    throw FileError(
        describeMismatch(source, "a well-formed URDF (XML)", std::string("an XML error: ") + doc.ErrorStr()));
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child link: (parent link, joint)
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const auto* p = j->FirstChildElement("parent");
    const auto* c = j->FirstChildElement("child");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (!parent || !child) continue;  // urdfdom refuses it with its reason
    const char* name = j->Attribute("name");
    const auto [it, added] =
        parent_of.emplace(child, std::make_pair(std::string(parent), std::string(name ? name : "")));
    if (!added)
      throw FileError(describeMismatch(source, "links and joints forming a tree",
                                       "joint '" + std::string(name ? name : "") + "' giving link '" + child +
                                           "' a second parent (joint '" + it->second.second +
                                           "' gave it one)"));
  }
  for (const auto& [child, up] : parent_of) {
    // Up from `child` at most as many steps as there are joints: back at `child` is a cycle.
    std::string at = up.first;
    for (std::size_t step = 0; step <= parent_of.size(); ++step) {
      if (at == child)
        throw FileError(
            describeMismatch(source, "links and joints forming a tree",
                             "joint '" + up.second + "' closing a cycle through link '" + child + "'"));
      const auto next = parent_of.find(at);
      if (next == parent_of.end()) break;
      at = next->second.first;
    }
  }
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace tipgrasp::kinematics::detail
