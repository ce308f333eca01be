#include "tipgrasp/kinematics/arm_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "detail/urdf_io.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/file_io.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/core/rng.hpp"

namespace tipgrasp::kinematics {

using nlohmann::json;
using namespace detail;

namespace {

std::string formatVector(const Eigen::VectorXd& v) {
  std::ostringstream ss;
  ss << "[";
  for (int i = 0; i < v.size(); ++i) ss << (i ? ", " : "") << formatValue(v[i]);
  return ss.str() + "]";
}

Eigen::VectorXd readVector(const json& j, int n, const std::string& where) {
  if (!j.is_array() || static_cast<int>(j.size()) != n)
    throw ModelError(describeMismatch(where, "an array of " + std::to_string(n) + " numbers", j.dump()));
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    if (!j[i].is_number()) throw ModelError(describeMismatch(where, "numbers", j.dump()));
    v[i] = j[i].get<double>();
    if (!std::isfinite(v[i])) throw ModelError(describeMismatch(where, "finite numbers", j.dump()));
  }
  return v;
}

double readLength(const json& opw, const char* key, const std::string& where) {
  if (!opw.contains(key) || !opw[key].is_number())
    throw ModelError(describeMismatch(where + "." + key, "a number (m)",
                                      opw.contains(key) ? opw[key].dump() : "no such key"));
  const double v = opw[key].get<double>();
  if (!std::isfinite(v))
    throw ModelError(describeMismatch(where + "." + key, "a finite length (m)", opw[key].dump()));
  return v;
}

}  // namespace

// fromUrdfString's steps, each filling part of the model from the URDF or the sidecar.
struct UrdfArmLoader {
  ArmModel& m;
  const std::string& source;
  urdf::ModelInterfaceSharedPtr model;
  json side;
  std::vector<urdf::JointConstSharedPtr> path;  ///< the joints from the base link to the tip link

  void parse(const std::string& urdf_xml, const std::string& sidecar_json);
  void findChain();
  void readJoints();
  void collectBodyShapes(const std::filesystem::path& base_dir);
  void readLimits();
  void readHome();
  void readOpw();
  void checkOpwAgainstUrdf();
};

void UrdfArmLoader::parse(const std::string& urdf_xml, const std::string& sidecar_json) {
  if (urdf_xml.find_first_not_of(" \t\r\n") == std::string::npos)
    throw FileError(describeMismatch(source, "a URDF document", "an empty file"));
  checkJointsFormATree(urdf_xml, source);
  try {
    model = urdf::parseURDF(urdf_xml);
  } catch (const std::exception& e) {
    throw FileError(
        describeMismatch(source, "a well-formed URDF", std::string("a parse failure: ") + e.what()));
  }
  if (!model || !model->getRoot())
    throw FileError(describeMismatch(source, "a well-formed URDF with a root link",
                                     "a document urdfdom rejected (its reason is printed above)"));
  m.name_ = model->getName();
  try {
    side = json::parse(sidecar_json);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number past double
    throw FileError(
        describeMismatch(source + " arm sidecar", "valid JSON", std::string("a parse error: ") + e.what()));
  }
  if (!side.is_object())
    throw FileError(describeMismatch(source + " arm sidecar", "a JSON object", side.dump()));
}

// The joints from base_link (default: the URDF root) down to tip_link.
void UrdfArmLoader::findChain() {
  m.base_link_ = side.value("base_link", model->getRoot()->name);
  if (!side.contains("tip_link") || !side["tip_link"].is_string())
    throw ModelError(
        describeMismatch(source + " arm sidecar", "a \"tip_link\" naming the chain's last link (e.g. tool0)",
                         side.contains("tip_link") ? side["tip_link"].dump() : "no \"tip_link\" key"));
  m.tip_link_ = side["tip_link"].get<std::string>();
  for (const auto& name : {m.base_link_, m.tip_link_})
    if (!model->getLink(name))
      throw ModelError(describeMismatch(source + " arm sidecar", "link names of the URDF", "'" + name + "'"));
  for (auto link = model->getLink(m.tip_link_); link->name != m.base_link_;) {
    if (!link->parent_joint)
      throw ModelError(describeMismatch(source + " arm sidecar",
                                        "a base_link above tip_link '" + m.tip_link_ + "'",
                                        "'" + m.base_link_ + "', which is not on its path to the root"));
    path.insert(path.begin(), link->parent_joint);
    link = model->getLink(link->parent_joint->parent_link_name);
  }
}

// Movable joints become ArmJoints; fixed joints between them are composed into the next joint's frame.
void UrdfArmLoader::readJoints() {
  Pose pending = Pose::Identity();
  m.bodies_.push_back(ArmBody{{m.base_link_}, {}, {}});
  for (const auto& uj : path) {
    const Pose origin = toPose(uj->parent_to_joint_origin_transform);
    if (uj->type == urdf::Joint::FIXED) {
      pending = pending * origin;
      continue;
    }
    const std::string where = source + " joint '" + uj->name + "'";
    if (uj->type != urdf::Joint::REVOLUTE && uj->type != urdf::Joint::CONTINUOUS &&
        uj->type != urdf::Joint::PRISMATIC)
      throw ModelError(describeMismatch(where,
                                        "a revolute, continuous, prismatic or fixed joint on the arm's chain",
                                        "a floating or planar joint"));
    ArmJoint j;
    j.name = uj->name;
    j.type = uj->type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
    j.X_PJ = pending * origin;
    j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z);
    if (!(j.axis.norm() > 1e-12)) throw ModelError(describeMismatch(where, "a non-zero axis", "a zero axis"));
    j.axis.normalize();
    if (uj->type == urdf::Joint::CONTINUOUS) {
      j.lower = -std::numbers::pi;
      j.upper = std::numbers::pi;
    } else {
      if (!uj->limits) throw ModelError(describeMismatch(where, "a <limit> element", "none"));
      j.lower = uj->limits->lower;
      j.upper = uj->limits->upper;
      if (!(j.lower <= j.upper))
        throw ModelError(describeMismatch(where, "limits lower <= upper",
                                          formatValue(j.lower) + " > " + formatValue(j.upper)));
    }
    if (!uj->limits || !(uj->limits->velocity > 0.0))
      throw ModelError(describeMismatch(where, "a <limit velocity> > 0 (rad/s or m/s)",
                                        uj->limits ? formatValue(uj->limits->velocity) : "no <limit>"));
    j.max_velocity = uj->limits->velocity;
    m.joints_.push_back(std::move(j));
    m.bodies_.push_back(ArmBody{{uj->child_link_name}, {}, {}});
    pending = Pose::Identity();
  }
  m.X_LnT_ = pending;
  if (m.joints_.empty())
    throw ModelError(describeMismatch(
        source + " arm sidecar",
        "a chain with at least one movable joint from " + m.base_link_ + " to " + m.tip_link_, "none"));
}

// Each body's links: its own, the chain's fixed links up to the next movable joint, and off-chain subtrees
// hung on fixed joints. The tip link's subtree (a hand, a tool) and subtrees behind off-chain movable joints
// are not part of the arm.
void UrdfArmLoader::collectBodyShapes(const std::filesystem::path& base_dir) {
  struct Item {
    urdf::LinkConstSharedPtr link;
    Pose X_BodyLink;
  };
  for (auto& body : m.bodies_) {
    std::vector<Item> stack{{model->getLink(body.link_names[0]), Pose::Identity()}};
    body.link_names.clear();
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      body.link_names.push_back(item.link->name);
      body.X_LLink.push_back(item.X_BodyLink);
      for (std::size_t c = 0; c < item.link->collision_array.size(); ++c) {
        CollisionShape s = toShape(*item.link->collision_array[c], base_dir,
                                   source + " link '" + item.link->name + "' collision " + std::to_string(c));
        s.X_LS = item.X_BodyLink * s.X_LS;
        body.collision.push_back(std::move(s));
      }
      if (item.link->name == m.tip_link_) continue;
      for (const auto& child : item.link->child_joints)
        if (child->type == urdf::Joint::FIXED)
          stack.push_back({model->getLink(child->child_link_name),
                           item.X_BodyLink * toPose(child->parent_to_joint_origin_transform)});
    }
  }
}

void UrdfArmLoader::readLimits() {
  const int n = m.numJoints();
  m.lower_.resize(n);
  m.upper_.resize(n);
  m.max_velocity_.resize(n);
  for (int k = 0; k < n; ++k) {
    m.lower_[k] = m.joints_[k].lower;
    m.upper_[k] = m.joints_[k].upper;
    m.max_velocity_[k] = m.joints_[k].max_velocity;
  }
  const std::string where = source + " arm sidecar acceleration_limits";
  if (!side.contains("acceleration_limits"))
    throw ModelError(describeMismatch(where, std::to_string(n) + " accelerations (rad/s², one per joint)",
                                      "no \"acceleration_limits\" key (a URDF carries none)"));
  m.max_acceleration_ = readVector(side["acceleration_limits"], n, where);
  for (int k = 0; k < n; ++k) {
    if (!(m.max_acceleration_[k] > 0.0))
      throw ModelError(describeMismatch(where + "[" + std::to_string(k) + "]", "an acceleration > 0 (rad/s²)",
                                        formatValue(m.max_acceleration_[k])));
    m.joints_[k].max_acceleration = m.max_acceleration_[k];
  }
}

void UrdfArmLoader::readHome() {
  m.home_ = Eigen::VectorXd::Zero(m.numJoints()).cwiseMax(m.lower_).cwiseMin(m.upper_);
  if (!side.contains("home_configuration")) return;
  const std::string where = source + " arm sidecar home_configuration";
  m.home_ = readVector(side["home_configuration"], m.numJoints(), where);
  try {
    m.checkConfiguration(m.home_);
  } catch (const InvalidArgument& e) {
    throw ModelError(where + ": " + e.what());
  }
}

void UrdfArmLoader::readOpw() {
  if (!side.contains("opw")) return;
  const std::string where = source + " arm sidecar opw";
  const json& o = side["opw"];
  if (!o.is_object()) throw ModelError(describeMismatch(where, "an object of OPW parameters", o.dump()));
  if (m.numJoints() != 6)
    throw ModelError(describeMismatch(where, "an arm of 6 movable joints for OPW parameters",
                                      std::to_string(m.numJoints()) + " joints"));
  for (const auto& j : m.joints_)
    if (j.type != JointType::Revolute)
      throw ModelError(describeMismatch(where, "6 revolute joints", "prismatic joint '" + j.name + "'"));
  OpwParameters p;
  p.a1 = readLength(o, "a1", where);
  p.a2 = readLength(o, "a2", where);
  p.b = readLength(o, "b", where);
  p.c1 = readLength(o, "c1", where);
  p.c2 = readLength(o, "c2", where);
  p.c3 = readLength(o, "c3", where);
  p.c4 = readLength(o, "c4", where);
  if (!(p.c2 > 0.0) || !(std::hypot(p.a2, p.c3) > 0.0))
    throw ModelError(describeMismatch(where, "c2 > 0 and (a2, c3) not both 0", "c2 = " + formatValue(p.c2)));
  p.offsets =
      o.contains("offsets") ? Vector6d(readVector(o["offsets"], 6, where + ".offsets")) : Vector6d::Zero();
  p.sign_corrections = o.contains("sign_corrections")
                           ? Vector6d(readVector(o["sign_corrections"], 6, where + ".sign_corrections"))
                           : Vector6d::Ones();
  for (int i = 0; i < 6; ++i)
    if (std::abs(p.sign_corrections[i]) != 1.0)
      throw ModelError(describeMismatch(where + ".sign_corrections[" + std::to_string(i) + "]", "1 or -1",
                                        formatValue(p.sign_corrections[i])));
  m.opw_ = p;
}

// The OPW tool frame may differ from the URDF tip by a constant transform X_OT (taken at q = 0); the
// parameters must then reproduce the URDF's forward kinematics everywhere: 64 seeded joint sets within the
// limits, to 1e-9 m and 1e-9 rad.
void UrdfArmLoader::checkOpwAgainstUrdf() {
  if (!m.opw_) return;
  const Vector6d zero = m.home_ * 0.0;
  m.X_OT_ = opwForward(*m.opw_, zero).inverse() * armTipPose(m, zero);
  Rng rng(0x6f7077);
  for (int s = 0; s < 64; ++s) {
    Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.uniform(m.lower_[k], m.upper_[k]);
    const Pose X_urdf = armTipPose(m, q);
    const Pose X_opw = opwForward(*m.opw_, q) * m.X_OT_;
    const double dp = (X_urdf.translation() - X_opw.translation()).norm();
    const double dr = Eigen::AngleAxisd(X_urdf.linear().transpose() * X_opw.linear()).angle();
    if (dp > 1e-9 || dr > 1e-9)
      throw ModelError(
          describeMismatch(source + " arm sidecar opw",
                           "parameters that reproduce the URDF's forward kinematics to 1e-9 m and rad",
                           "an error of " + formatValue(dp) + " m, " + formatValue(dr) +
                               " rad at q = " + formatVector(q) + " (check the signs, offsets and lengths)"));
  }
}

std::pair<int, Pose> ArmModel::findLink(const std::string& name) const {
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    for (std::size_t l = 0; l < bodies_[b].link_names.size(); ++l)
      if (bodies_[b].link_names[l] == name) return {static_cast<int>(b), bodies_[b].X_LLink[l]};
  return {-1, Pose::Identity()};
}

void ArmModel::checkConfiguration(const Eigen::VectorXd& q, double tolerance) const {
  const std::string where = name_ + " arm configuration q";
  if (q.size() != numJoints())
    throw InvalidArgument(
        describeMismatch(where, std::to_string(numJoints()) + " joint values", std::to_string(q.size())));
  for (int k = 0; k < numJoints(); ++k) {
    const std::string at = where + "[" + std::to_string(k) + "] (" + joints_[k].name + ")";
    if (!std::isfinite(q[k]))
      throw InvalidArgument(describeMismatch(at, "a finite value", formatValue(q[k])));
    if (q[k] < lower_[k] - tolerance || q[k] > upper_[k] + tolerance)
      throw InvalidArgument(
          describeMismatch(at, "a value in [" + formatValue(lower_[k]) + ", " + formatValue(upper_[k]) + "]",
                           formatValue(q[k])));
  }
}

ArmModel ArmModel::fromUrdfFile(const std::filesystem::path& urdf,
                                const std::optional<std::filesystem::path>& sidecar) {
  const std::string xml = readFileBytes(urdf, "URDF");
  const std::filesystem::path sidecar_path =
      sidecar ? *sidecar : urdf.parent_path() / (urdf.stem().string() + ".arm.json");
  std::error_code ec;
  if (!std::filesystem::exists(sidecar_path, ec))
    throw FileError(describeMismatch(sidecar_path.string(), "the arm sidecar file next to " + urdf.string(),
                                     "no such file. Write one naming the chain and its accelerations, e.g. "
                                     "{\"tip_link\": \"tool0\", \"acceleration_limits\": [...]}"));
  return fromUrdfString(xml, readFileBytes(sidecar_path, "arm sidecar"), urdf.parent_path(), urdf.string());
}

ArmModel ArmModel::fromUrdfString(const std::string& urdf_xml, const std::string& sidecar_json,
                                  const std::filesystem::path& base_dir, const std::string& source) {
  ArmModel m;
  m.source_ = source;
  m.content_hash_ = fnv1a(std::string(1, '\0') + sidecar_json, fnv1a(urdf_xml));
  UrdfArmLoader loader{m, m.source_, {}, {}, {}};
  loader.parse(urdf_xml, sidecar_json);
  loader.findChain();
  loader.readJoints();
  loader.collectBodyShapes(base_dir);
  loader.readLimits();
  loader.readHome();
  loader.readOpw();
  loader.checkOpwAgainstUrdf();
  return m;
}

void armBodyPoses(const ArmModel& arm, const Eigen::VectorXd& q, std::vector<Pose>& X_BL) {
  if (q.size() != arm.numJoints() || !q.allFinite())
    throw InvalidArgument(describeMismatch(
        arm.name() + " arm configuration q", std::to_string(arm.numJoints()) + " finite joint values",
        std::to_string(q.size()) + (q.allFinite() ? " values" : " values with NaN")));
  X_BL.resize(arm.bodies().size());
  X_BL[0] = Pose::Identity();
  for (int k = 0; k < arm.numJoints(); ++k) {
    const auto& j = arm.joints()[k];
    Pose motion = Pose::Identity();
    if (j.type == JointType::Prismatic)
      motion.translation() = q[k] * j.axis;
    else
      motion.linear() = Eigen::AngleAxisd(q[k], j.axis).toRotationMatrix();
    X_BL[k + 1] = X_BL[k] * j.X_PJ * motion;
  }
}

Pose armTipPose(const ArmModel& arm, const Eigen::VectorXd& q) {
  thread_local std::vector<Pose> X_BL;
  armBodyPoses(arm, q, X_BL);
  return X_BL.back() * arm.X_LnT();
}

}  // namespace tipgrasp::kinematics
