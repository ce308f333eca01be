#include "tipgrasp/apps/hand_commands.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"
#include "tipgrasp/kinematics/self_collision.hpp"

#ifndef TIPGRASP_DATA_DIR
#define TIPGRASP_DATA_DIR "datasets"
#endif

namespace tipgrasp::apps {

std::filesystem::path dataDirectory() {
  if (const char* env = std::getenv("TIPGRASP_DATA_DIR"); env && *env) return env;
  return TIPGRASP_DATA_DIR;
}

std::filesystem::path resolveHandPath(const std::string& hand) {
  std::error_code ec;
  const std::filesystem::path as_path(hand);
  if (as_path.extension() == ".urdf" || std::filesystem::is_regular_file(as_path, ec)) {
    if (!std::filesystem::is_regular_file(as_path, ec))
      throw FileError(describeMismatch("--hand " + hand, "an existing URDF file", "no such file"));
    return as_path;
  }
  const auto bundled = dataDirectory() / "hands" / hand / (hand + ".urdf");
  if (std::filesystem::is_regular_file(bundled, ec)) return bundled;
  std::string names;
  for (const auto& entry : std::filesystem::directory_iterator(dataDirectory() / "hands", ec))
    if (entry.is_directory()) names += (names.empty() ? "" : ", ") + entry.path().filename().string();
  throw FileError(describeMismatch("--hand " + hand, "a URDF path or a bundled hand (" + names + ")",
                                   "'" + hand + "' (looked for " + bundled.string() + ")"));
}

kinematics::HandModel loadHand(const std::string& hand) {
  return kinematics::HandModel::fromUrdfFile(resolveHandPath(hand));
}

Eigen::VectorXd parseNumberList(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
      throw InvalidArgument(
          describeMismatch(what, "comma-separated finite numbers", "'" + t + "' in '" + text + "'"));
    values.push_back(v);
  }
  if (!text.empty() && text.back() == ',')
    throw InvalidArgument(
        describeMismatch(what, "comma-separated finite numbers", "a trailing comma in '" + text + "'"));
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

Json forwardKinematicsReport(const kinematics::HandModel& hand, const Eigen::VectorXd& q) {
  hand.checkConfiguration(q);
  kinematics::HandData data(hand);
  const auto tips = kinematics::fingertipContacts(hand, q, data);
  const kinematics::SelfCollisionChecker checker(hand);
  Json fingertips = Json::array();
  for (std::size_t i = 0; i < tips.size(); ++i) {
    fingertips.push_back(
        {{"name", hand.fingertips()[i].name}, {"p", toJson(tips[i].p)}, {"n", toJson(tips[i].n)}});
  }
  Json colliding = Json::array();
  for (const auto& [a, b] : checker.collidingPairs(data))
    colliding.push_back(Json::array({hand.links()[a].name, hand.links()[b].name}));
  return Json{{"hand", hand.name()},
              {"frame", hand.links()[0].name},
              {"units", {{"q", "rad"}, {"p", "m"}}},
              {"q", toJson(q)},
              {"fingertips", fingertips},
              {"self_collision", !colliding.empty()},
              {"colliding_links", colliding}};
}

Json handDescription(const kinematics::HandModel& hand) {
  using kinematics::JointType;
  Json actuated = Json::array();
  for (int k = 0; k < hand.numActuated(); ++k) {
    const auto& j = hand.joints()[hand.actuatedJoints()[k]];
    actuated.push_back({{"index", k},
                        {"name", j.name},
                        {"lower", j.lower},
                        {"upper", j.upper},
                        {"type", j.type == JointType::Prismatic ? "prismatic" : "revolute"}});
  }
  Json mimics = Json::array();
  for (const auto& j : hand.joints())
    if (j.is_mimic)
      mimics.push_back({{"name", j.name},
                        {"source", hand.joints()[hand.actuatedJoints()[j.source]].name},
                        {"multiplier", j.multiplier},
                        {"offset", j.offset}});
  Json tips = Json::array();
  for (const auto& f : hand.fingertips())
    tips.push_back({{"name", f.name},
                    {"link", hand.links()[f.link].name},
                    {"p_L", toJson(f.p_L)},
                    {"n_L", toJson(f.n_L)}});
  const kinematics::SelfCollisionChecker checker(hand);
  std::ostringstream hash;
  hash << std::hex << hand.contentHash();
  return Json{{"hand", hand.name()},
              {"source", hand.source()},
              {"content_hash", hash.str()},
              {"frame", hand.links()[0].name},
              {"dof", hand.numActuated()},
              {"fingertip_count", hand.numFingertips()},
              {"links", hand.links().size()},
              {"actuated_joints", actuated},
              {"mimic_joints", mimics},
              {"fingertips", tips},
              {"self_collision_pairs_checked", checker.numCheckedPairs()},
              {"open_configuration", toJson(hand.openConfiguration())}};
}

}  // namespace tipgrasp::apps
