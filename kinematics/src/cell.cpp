#include "tipgrasp/kinematics/cell.hpp"

#include <cmath>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::kinematics {
namespace {

const Json& field(const Json& j, const std::string& key, const std::string& where,
                  const std::string& expected) {
  if (!j.is_object() || !j.contains(key))
    throw ModelError(describeMismatch(where + "." + key, expected, "no such key"));
  return j[key];
}

Eigen::VectorXd numbers(const Json& j, int n, const std::string& where, const std::string& unit) {
  if (!j.is_array() || static_cast<int>(j.size()) != n)
    throw ModelError(describeMismatch(where, std::to_string(n) + " numbers (" + unit + ")", j.dump()));
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    if (!j[i].is_number()) throw ModelError(describeMismatch(where, "numbers (" + unit + ")", j.dump()));
    v[i] = j[i].get<double>();
    if (!std::isfinite(v[i]))
      throw ModelError(describeMismatch(where, "finite numbers (" + unit + ")", j.dump()));
  }
  return v;
}

// {"xyz": [m], "rpy": [rad]} with URDF's convention R = Rz(yaw) Ry(pitch) Rx(roll); "rpy" defaults to zero.
Pose readPose(const Json& j, const std::string& where) {
  if (!j.is_object())
    throw ModelError(describeMismatch(where, "a pose {\"xyz\": [m], \"rpy\": [rad]}", j.dump()));
  const Eigen::Vector3d xyz = numbers(field(j, "xyz", where, "3 numbers (m)"), 3, where + ".xyz", "m");
  const Eigen::Vector3d rpy = j.contains("rpy") ? Eigen::Vector3d(numbers(j["rpy"], 3, where + ".rpy", "rad"))
                                                : Eigen::Vector3d::Zero();
  Pose X = Pose::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

Eigen::Vector3d readSize(const Json& j, const std::string& where) {
  const Eigen::Vector3d s = numbers(j, 3, where, "m");
  for (int i = 0; i < 3; ++i)
    if (!(s[i] > 0.0)) throw ModelError(describeMismatch(where, "side lengths > 0 (m)", j.dump()));
  return s;
}

CellBox readBox(const Json& j, const std::string& name, const std::string& where) {
  CellBox b;
  b.name = j.is_object() && j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : name;
  b.X_WBox = readPose(field(j, "X_W", where, "the box centre's pose in W"), where + ".X_W");
  b.size = readSize(field(j, "size", where, "3 side lengths (m)"), where + ".size");
  return b;
}

Eigen::Vector2d readRange(const Json& j, const std::string& key, const std::string& where,
                          const std::string& unit, const Eigen::Vector2d& fallback) {
  if (!j.contains(key)) return fallback;
  const Eigen::Vector2d r = numbers(j[key], 2, where + "." + key, unit);
  if (!(r[0] <= r[1]))
    throw ModelError(describeMismatch(where + "." + key, "[low, high] with low <= high", j[key].dump()));
  return r;
}

// The placement region must lie over the table's top face, and the table's top must be the plane z = 0 of W
// within 1 mm (objects are placed on it).
void checkTableUnderPlacements(const Cell& c) {
  const Eigen::Vector3d half = c.table.size / 2.0;
  const Eigen::Vector3d top = c.table.X_WBox * Eigen::Vector3d(0, 0, half.z());
  const Eigen::Vector3d up = c.table.X_WBox.linear().col(2);
  if (std::abs(top.z()) > 1e-3 || up.z() < 1.0 - 1e-9)
    throw ModelError(describeMismatch(c.source + " table", "a level table whose top is the plane z = 0 of W",
                                      "a top at z = " + formatValue(top.z()) + " m"));
  for (double x : {c.placement.x[0], c.placement.x[1]})
    for (double y : {c.placement.y[0], c.placement.y[1]}) {
      const Eigen::Vector3d p_T = c.table.X_WBox.inverse() * Eigen::Vector3d(x, y, top.z());
      if (std::abs(p_T.x()) > half.x() || std::abs(p_T.y()) > half.y())
        throw ModelError(
            describeMismatch(c.source + " placement", "a region over the table's top",
                             "the corner (" + formatValue(x) + ", " + formatValue(y) + ") m, off the table"));
    }
}

}  // namespace

std::vector<CellBox> CellBin::boxes() const {
  const double w = wall, sx = size.x(), sy = size.y(), sz = size.z();
  auto at = [&](const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& s) {
    CellBox b{name, X_WBin, s};
    b.X_WBox.translation() = X_WBin * centre;
    return b;
  };
  return {at("bin_floor", {0, 0, w / 2}, {sx, sy, w}),
          at("bin_wall_x+", {sx / 2 - w / 2, 0, sz / 2}, {w, sy, sz}),
          at("bin_wall_x-", {-sx / 2 + w / 2, 0, sz / 2}, {w, sy, sz}),
          at("bin_wall_y+", {0, sy / 2 - w / 2, sz / 2}, {sx - 2 * w, w, sz}),
          at("bin_wall_y-", {0, -sy / 2 + w / 2, sz / 2}, {sx - 2 * w, w, sz})};
}

bool CellBin::contains(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p = X_WBin.inverse() * p_W;
  return std::abs(p.x()) < size.x() / 2 - wall && std::abs(p.y()) < size.y() / 2 - wall && p.z() > wall &&
         p.z() < size.z();
}

std::vector<CellBox> Cell::fixedBoxes() const {
  std::vector<CellBox> all{table};
  for (auto& b : bin.boxes()) all.push_back(std::move(b));
  all.insert(all.end(), obstacles.begin(), obstacles.end());
  return all;
}

Cell cellFromJson(const Json& j, const std::filesystem::path& base_dir, const std::string& source) {
  if (!j.is_object() || j.value("format", std::string()) != "tipgrasp-cell")
    throw ModelError(
        describeMismatch(source, "a cell file ({\"format\": \"tipgrasp-cell\", ...})",
                         j.is_object() ? "format " + j.value("format", std::string("(none)")) : j.dump()));
  Cell c;
  c.source = source;
  const Json& arm = field(j, "arm", source, "the arm {\"urdf\", \"X_WB\"}");
  const Json& urdf = field(arm, "urdf", source + ".arm", "the arm's URDF path");
  if (!urdf.is_string()) throw ModelError(describeMismatch(source + ".arm.urdf", "a path", urdf.dump()));
  const std::filesystem::path arm_urdf = base_dir / urdf.get<std::string>();
  c.arm = std::make_shared<const ArmModel>(ArmModel::fromUrdfFile(arm_urdf));
  c.X_WB = readPose(field(arm, "X_WB", source + ".arm", "the arm base's pose in W"), source + ".arm.X_WB");

  const Json& hand = field(j, "hand", source, "the hand {\"urdf\", \"mount_link\", \"X_LH\"}");
  const Json& hand_urdf = field(hand, "urdf", source + ".hand", "the hand's URDF path");
  if (!hand_urdf.is_string())
    throw ModelError(describeMismatch(source + ".hand.urdf", "a path", hand_urdf.dump()));
  c.hand_urdf = base_dir / hand_urdf.get<std::string>();
  const std::string mount_link = hand.value("mount_link", c.arm->tipLink());
  const auto [body, X_LnL] = c.arm->findLink(mount_link);
  if (body != c.arm->numJoints())
    throw ModelError(describeMismatch(
        source + ".hand.mount_link", "a link on the arm's last body (e.g. " + c.arm->tipLink() + ")",
        "'" + mount_link + "'" + (body < 0 ? ", not a link of the arm" : ", a link before the last joint")));
  const Pose X_LH = readPose(field(hand, "X_LH", source + ".hand", "the hand root's pose in the mount link"),
                             source + ".hand.X_LH");
  c.X_TH = c.arm->X_LnT().inverse() * X_LnL * X_LH;

  c.table = readBox(field(j, "table", source, "the table box"), "table", source + ".table");
  const Json& bin = field(j, "bin", source, "the bin {\"X_W\", \"size\", \"wall\"}");
  c.bin.X_WBin =
      readPose(field(bin, "X_W", source + ".bin", "the bin floor's pose in W"), source + ".bin.X_W");
  c.bin.size = readSize(field(bin, "size", source + ".bin", "3 side lengths (m)"), source + ".bin.size");
  c.bin.wall = bin.value("wall", 0.01);
  if (!(c.bin.wall > 0.0) || !(2 * c.bin.wall < std::min(c.bin.size.x(), c.bin.size.y())))
    throw ModelError(describeMismatch(source + ".bin.wall",
                                      "a wall thickness > 0 and below half the bin's width (m)",
                                      formatValue(c.bin.wall)));
  c.X_WC = readPose(field(field(j, "camera", source, "the camera {\"X_WC\"}"), "X_WC", source + ".camera",
                          "the camera's optical frame in W"),
                    source + ".camera.X_WC");
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array())
      throw ModelError(describeMismatch(source + ".obstacles", "an array of boxes", j["obstacles"].dump()));
    for (std::size_t i = 0; i < j["obstacles"].size(); ++i)
      c.obstacles.push_back(readBox(j["obstacles"][i], "obstacle_" + std::to_string(i),
                                    source + ".obstacles[" + std::to_string(i) + "]"));
  }
  const Json& place = field(j, "placement", source, "the placement region {\"x\", \"y\", \"yaw\"}");
  c.placement.x = readRange(place, "x", source + ".placement", "m", {0, 0});
  c.placement.y = readRange(place, "y", source + ".placement", "m", {0, 0});
  c.placement.yaw = readRange(place, "yaw", source + ".placement", "rad", c.placement.yaw);
  checkTableUnderPlacements(c);
  return c;
}

Cell loadCell(const std::filesystem::path& file) {
  return cellFromJson(readJsonFile(file, "cell"), file.parent_path(), file.string());
}

std::filesystem::path defaultCellPath(const std::filesystem::path& data_dir) {
  return data_dir / "cells" / "kr5_table.json";
}

}  // namespace tipgrasp::kinematics
