#include "tipgrasp/kinematics/hand_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "detail/urdf_io.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/file_io.hpp"
#include "tipgrasp/core/hash.hpp"

namespace tipgrasp::kinematics {
using nlohmann::json;
using namespace detail;

int HandModel::linkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int HandModel::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

void HandModel::checkConfiguration(const Eigen::VectorXd& q, double tolerance) const {
  const std::string where = name_ + " configuration q";
  if (q.size() != numActuated())
    throw InvalidArgument(describeMismatch(
        where, std::to_string(numActuated()) + " joint values (actuated joints)", std::to_string(q.size())));
  for (int k = 0; k < numActuated(); ++k) {
    const auto& j = joints_[actuated_[k]];
    if (!std::isfinite(q[k]))
      throw InvalidArgument(describeMismatch(where + "[" + std::to_string(k) + "] (" + j.name + ")",
                                             "a finite value", std::to_string(q[k])));
    if (q[k] < lower_[k] - tolerance || q[k] > upper_[k] + tolerance) {
      std::ostringstream ss;
      ss << "a value in [" << lower_[k] << ", " << upper_[k] << "] rad";
      throw InvalidArgument(describeMismatch(where + "[" + std::to_string(k) + "] (" + j.name + ")", ss.str(),
                                             std::to_string(q[k])));
    }
  }
}

HandModel HandModel::fromUrdfFile(const std::filesystem::path& urdf,
                                  const std::optional<std::filesystem::path>& sidecar) {
  const std::string xml = readFileBytes(urdf, "URDF");
  const std::filesystem::path sidecar_path =
      sidecar ? *sidecar : urdf.parent_path() / (urdf.stem().string() + ".hand.json");
  std::error_code ec;
  if (!std::filesystem::exists(sidecar_path, ec))
    throw FileError(describeMismatch(sidecar_path.string(), "the hand sidecar file next to " + urdf.string(),
                                     "no such file. Write one naming the fingertip links, e.g. "
                                     "{\"fingertips\": [{\"name\": \"f1\", \"link\": "
                                     "\"<link>\", \"point\": [0,0,0], \"normal\": [1,0,0]}, ...]}"));
  const std::string side = readFileBytes(sidecar_path, "hand sidecar");
  return fromUrdfString(xml, side, urdf.parent_path(), urdf.string());
}

// fromUrdfString's steps, each filling part of the model from the URDF or the sidecar.
struct UrdfHandLoader {
  HandModel& m;
  const std::string& source;
  urdf::ModelInterfaceSharedPtr model;
  json side;
  std::vector<urdf::JointSharedPtr> urdf_joints;  ///< in the order their links were placed
  std::map<std::string, int> link_index, joint_index;
  std::vector<int> mimic_root;  ///< per joint: the actuated joint a mimic joint follows (-1 otherwise)

  void parse(const std::string& urdf_xml, const std::string& sidecar_json);
  void readLinks(const std::filesystem::path& base_dir);
  void readJoints();
  void resolveMimicChains();
  void orderActuatedJoints();
  void readFingertips();
  void readExcludedPairs();
  void readOpenConfiguration();
  void readAxisLimits();
};

void UrdfHandLoader::parse(const std::string& urdf_xml, const std::string& sidecar_json) {
  if (urdf_xml.find_first_not_of(" \t\r\n") == std::string::npos)
    throw FileError(describeMismatch(source, "a URDF document", "an empty file"));
  checkJointsFormATree(urdf_xml, source);
  try {
    model = urdf::parseURDF(urdf_xml);
  } catch (const std::exception& e) {
    throw FileError(
        describeMismatch(source, "a well-formed URDF", std::string("a parse failure: ") + e.what()));
  }
  if (!model)
    throw FileError(
        describeMismatch(source, "a well-formed URDF (XML with one <robot>, links and joints forming a tree)",
                         "a document urdfdom rejected (its reason is printed above)"));
  if (!model->getRoot()) throw ModelError(describeMismatch(source, "a URDF with a root link", "none"));
  m.name_ = model->getName();
  try {
    side = json::parse(sidecar_json);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number past double
    throw FileError(
        describeMismatch(source + " sidecar", "valid JSON", std::string("a parse error: ") + e.what()));
  }
  if (!side.is_object()) throw FileError(describeMismatch(source + " sidecar", "a JSON object", side.dump()));
}

// Depth-first traversal from the root: links and joints get indices in that order.
void UrdfHandLoader::readLinks(const std::filesystem::path& base_dir) {
  std::vector<urdf::LinkConstSharedPtr> stack{model->getRoot()};
  while (!stack.empty()) {
    auto link = stack.back();
    stack.pop_back();
    Link l;
    l.name = link->name;
    for (std::size_t c = 0; c < link->collision_array.size(); ++c)
      l.collision.push_back(toShape(*link->collision_array[c], base_dir,
                                    source + " link '" + link->name + "' collision " + std::to_string(c)));
    if (link->collision_array.empty() && link->collision)
      l.collision.push_back(toShape(*link->collision, base_dir, source));
    link_index[l.name] = static_cast<int>(m.links_.size());
    m.links_.push_back(std::move(l));
    // Push children in reverse so the first child is visited first.
    for (auto it = link->child_joints.rbegin(); it != link->child_joints.rend(); ++it) {
      urdf_joints.push_back(*it);
      stack.push_back(model->getLink((*it)->child_link_name));
    }
  }
}

static JointType jointType(const urdf::Joint& uj, const std::string& where) {
  switch (uj.type) {
    case urdf::Joint::FIXED:
      return JointType::Fixed;
    case urdf::Joint::REVOLUTE:
      return JointType::Revolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::Continuous;
    case urdf::Joint::PRISMATIC:
      return JointType::Prismatic;
    default:
      throw ModelError(describeMismatch(where, "a fixed, revolute, continuous or prismatic joint",
                                        "a floating or planar joint"));
  }
}

// Joints in an order where each joint's parent link has been placed (the order they were discovered).
void UrdfHandLoader::readJoints() {
  for (const auto& uj : urdf_joints) {
    Joint j;
    j.name = uj->name;
    j.parent_link = link_index.at(uj->parent_link_name);
    j.child_link = link_index.at(uj->child_link_name);
    j.X_PJ = toPose(uj->parent_to_joint_origin_transform);
    j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
    const std::string where = source + " joint '" + j.name + "'";
    j.type = jointType(*uj, where);
    if (j.type != JointType::Fixed) {
      const double len = j.axis.norm();
      if (!(len > 1e-12)) throw ModelError(describeMismatch(where, "a non-zero axis", "a zero axis"));
      j.axis /= len;
      if (j.type == JointType::Continuous) {
        j.lower = -std::numbers::pi;
        j.upper = std::numbers::pi;
      } else {
        if (!uj->limits) throw ModelError(describeMismatch(where, "a <limit> element", "none"));
        j.lower = uj->limits->lower;
        j.upper = uj->limits->upper;
        j.max_velocity = std::max(0.0, uj->limits->velocity);
        if (!(j.lower <= j.upper))
          throw ModelError(describeMismatch(where, "limits lower <= upper",
                                            std::to_string(j.lower) + " > " + std::to_string(j.upper)));
      }
    }
    j.is_mimic = static_cast<bool>(uj->mimic);
    joint_index[j.name] = static_cast<int>(m.joints_.size());
    m.links_[j.child_link].parent_joint = static_cast<int>(m.joints_.size());
    m.links_[j.parent_link].child_joints.push_back(static_cast<int>(m.joints_.size()));
    m.joint_order_.push_back(static_cast<int>(m.joints_.size()));
    m.joints_.push_back(std::move(j));
  }
}

// Mimic chains: each mimic joint resolved to an actuated source, multipliers and offsets composed.
void UrdfHandLoader::resolveMimicChains() {
  mimic_root.assign(m.joints_.size(), -1);
  for (std::size_t i = 0; i < m.joints_.size(); ++i) {
    auto& j = m.joints_[i];
    if (!j.is_mimic) continue;
    if (j.type == JointType::Fixed)
      throw ModelError(describeMismatch(source + " joint '" + j.name + "'",
                                        "a movable joint to carry <mimic>", "a fixed joint"));
    double mult = 1.0, off = 0.0;
    std::set<int> visited{static_cast<int>(i)};
    int cur = static_cast<int>(i);
    std::string chain = j.name;
    while (m.joints_[cur].is_mimic) {
      const auto& mim = urdf_joints[cur]->mimic;
      const auto it = joint_index.find(mim->joint_name);
      if (it == joint_index.end())
        throw ModelError(describeMismatch(source + " joint '" + m.joints_[cur].name + "' <mimic>",
                                          "the name of a joint in the URDF", "'" + mim->joint_name + "'"));
      // θ_cur = mim.multiplier · θ_next + mim.offset, and θ_i = mult · θ_cur + off.
      off = mult * mim->offset + off;
      mult = mult * mim->multiplier;
      cur = it->second;
      chain += " -> " + m.joints_[cur].name;
      if (!visited.insert(cur).second)
        throw ModelError(describeMismatch(source + " joint '" + j.name + "' <mimic>",
                                          "a mimic chain that ends at an actuated joint",
                                          "a cycle: " + chain));
      if (m.joints_[cur].type == JointType::Fixed)
        throw ModelError(describeMismatch(source + " joint '" + j.name + "' <mimic>",
                                          "to mimic a movable joint",
                                          "'" + m.joints_[cur].name + "', a fixed joint"));
    }
    j.multiplier = mult;
    j.offset = off;
    mimic_root[i] = cur;
  }
}

// Actuated joints: movable, not mimic. Order: the sidecar's list, else traversal order.
void UrdfHandLoader::orderActuatedJoints() {
  std::vector<int> actuated;
  for (std::size_t i = 0; i < m.joints_.size(); ++i)
    if (m.joints_[i].type != JointType::Fixed && !m.joints_[i].is_mimic)
      actuated.push_back(static_cast<int>(i));
  if (side.contains("actuated_joints")) {
    const auto& list = side["actuated_joints"];
    const std::string where = source + " sidecar actuated_joints";
    if (!list.is_array()) throw ModelError(describeMismatch(where, "an array of joint names", list.dump()));
    std::vector<std::string> actuated_names;
    for (int a : actuated) actuated_names.push_back(m.joints_[a].name);
    std::vector<int> order;
    std::set<int> seen;
    for (const auto& n : list) {
      const std::string name = n.is_string() ? n.get<std::string>() : n.dump();
      const auto it = joint_index.find(name);
      const bool ok = it != joint_index.end() && m.joints_[it->second].type != JointType::Fixed &&
                      !m.joints_[it->second].is_mimic;
      if (!ok || !seen.insert(it->second).second)
        throw ModelError(describeMismatch(
            where, "each actuated joint once (" + joinNames(actuated_names) + ")", "'" + name + "'"));
      order.push_back(it->second);
    }
    if (order.size() != actuated.size())
      throw ModelError(describeMismatch(
          where,
          "all " + std::to_string(actuated.size()) + " actuated joints (" + joinNames(actuated_names) + ")",
          std::to_string(order.size()) + " names"));
    actuated = order;
  }
  m.actuated_ = actuated;
  const int d = static_cast<int>(actuated.size());
  m.lower_.resize(d);
  m.upper_.resize(d);
  for (int k = 0; k < d; ++k) {
    auto& j = m.joints_[actuated[k]];
    j.source = k;
    j.multiplier = 1.0;
    j.offset = 0.0;
    m.lower_[k] = j.lower;
    m.upper_[k] = j.upper;
  }
  for (std::size_t i = 0; i < m.joints_.size(); ++i)
    if (m.joints_[i].is_mimic) m.joints_[i].source = m.joints_[mimic_root[i]].source;
}

void UrdfHandLoader::readFingertips() {
  if (!side.contains("fingertips") || !side["fingertips"].is_array() || side["fingertips"].empty())
    throw ModelError(
        describeMismatch(source + " sidecar", "a non-empty \"fingertips\" array",
                         side.contains("fingertips") ? side["fingertips"].dump() : "no \"fingertips\" key"));
  std::vector<std::string> link_names;
  for (const auto& l : m.links_) link_names.push_back(l.name);
  for (const auto& ft : side["fingertips"]) {
    const std::string where = source + " sidecar fingertip " + std::to_string(m.fingertips_.size());
    if (!ft.is_object() || !ft.contains("link") || !ft["link"].is_string())
      throw ModelError(describeMismatch(where, "an object with a \"link\" name", ft.dump()));
    FingertipFrame f;
    f.name = ft.value("name", "fingertip_" + std::to_string(m.fingertips_.size()));
    const std::string link = ft["link"].get<std::string>();
    f.link = m.linkIndex(link);
    if (f.link < 0)
      throw ModelError(describeMismatch(where + " ('" + f.name + "')",
                                        "a link of the URDF (" + joinNames(link_names) + ")",
                                        "'" + link + "'"));
    if (ft.contains("point")) f.p_L = readVector3(ft["point"], where + ".point");
    if (!ft.contains("normal"))
      throw ModelError(describeMismatch(where, "a \"normal\" (outward pad normal)", "none"));
    f.n_L = readVector3(ft["normal"], where + ".normal");
    if (!(f.n_L.norm() > 1e-12))
      throw ModelError(describeMismatch(where + ".normal", "a non-zero vector", "zero"));
    f.n_L.normalize();
    m.fingertips_.push_back(std::move(f));
  }
}

// Excluded self-collision pairs: adjacent links plus the sidecar's list.
void UrdfHandLoader::readExcludedPairs() {
  std::set<std::pair<int, int>> excluded;
  auto add_pair = [&](int a, int b) { excluded.insert({std::min(a, b), std::max(a, b)}); };
  for (const auto& j : m.joints_) add_pair(j.parent_link, j.child_link);
  if (side.contains("self_collision") && side["self_collision"].contains("exclude_pairs")) {
    for (const auto& p : side["self_collision"]["exclude_pairs"]) {
      const std::string where = source + " sidecar self_collision.exclude_pairs";
      if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string())
        throw ModelError(describeMismatch(where, "pairs of link names [\"a\", \"b\"]", p.dump()));
      const int a = m.linkIndex(p[0].get<std::string>()), b = m.linkIndex(p[1].get<std::string>());
      if (a < 0 || b < 0) throw ModelError(describeMismatch(where, "names of URDF links", p.dump()));
      add_pair(a, b);
    }
  }
  m.excluded_pairs_.assign(excluded.begin(), excluded.end());
}

// The open configuration: the sidecar's, else 0 clamped to the limits.
void UrdfHandLoader::readOpenConfiguration() {
  const int d = m.numActuated();
  m.open_ = Eigen::VectorXd::Zero(d);
  for (int k = 0; k < d; ++k) m.open_[k] = std::clamp(0.0, m.lower_[k], m.upper_[k]);
  if (!side.contains("open_configuration")) return;
  const auto& oc = side["open_configuration"];
  const std::string where = source + " sidecar open_configuration";
  if (!oc.is_array() || static_cast<int>(oc.size()) != d)
    throw ModelError(describeMismatch(where, std::to_string(d) + " numbers", oc.dump()));
  for (int k = 0; k < d; ++k) {
    if (!oc[k].is_number()) throw ModelError(describeMismatch(where, "numbers", oc.dump()));
    m.open_[k] = oc[k].get<double>();
  }
  m.checkConfiguration(m.open_);
}

// Per-coordinate speed and acceleration limits: the sidecar's axis_limits, else from the URDF's velocity.
void UrdfHandLoader::readAxisLimits() {
  const int d = m.numActuated();
  m.max_velocity_.resize(d);
  for (int k = 0; k < d; ++k) {
    const double v = m.joints_[m.actuated_[k]].max_velocity;
    m.max_velocity_[k] = v > 0.0 ? v : 1.0;
  }
  m.max_acceleration_ = m.max_velocity_ / 0.5;
  if (!side.contains("axis_limits")) return;
  const auto& al = side["axis_limits"];
  auto read = [&](const char* key, Eigen::VectorXd& out) {
    if (!al.contains(key)) return;
    const auto& a = al[key];
    const std::string where = source + " sidecar axis_limits." + key;
    if (!a.is_array() || static_cast<int>(a.size()) != d)
      throw ModelError(describeMismatch(where, std::to_string(d) + " numbers > 0", a.dump()));
    for (int k = 0; k < d; ++k) {
      if (!a[k].is_number() || !(a[k].get<double>() > 0.0) || !std::isfinite(a[k].get<double>()))
        throw ModelError(describeMismatch(where, "finite numbers > 0", a.dump()));
      out[k] = a[k].get<double>();
    }
  };
  read("velocity_rad_s", m.max_velocity_);
  read("acceleration_rad_s2", m.max_acceleration_);
}

HandModel HandModel::fromUrdfString(const std::string& urdf_xml, const std::string& sidecar_json,
                                    const std::filesystem::path& base_dir, const std::string& source) {
  HandModel m;
  m.source_ = source;
  m.content_hash_ = fnv1a(std::string(1, '\0') + sidecar_json, fnv1a(urdf_xml));
  UrdfHandLoader loader{m, source, {}, {}, {}, {}, {}, {}};
  loader.parse(urdf_xml, sidecar_json);
  loader.readLinks(base_dir);
  loader.readJoints();
  loader.resolveMimicChains();
  loader.orderActuatedJoints();
  loader.readFingertips();
  loader.readExcludedPairs();
  loader.readOpenConfiguration();
  loader.readAxisLimits();
  return m;
}

}  // namespace tipgrasp::kinematics
