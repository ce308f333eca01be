#include "tipgrasp/core/json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp {

namespace {

bool isFlat(const Json& j) {
  if (!j.is_array()) return false;
  for (const auto& e : j)
    if (e.is_structured() &&
        !(e.is_array() && std::all_of(e.begin(), e.end(), [](const Json& x) { return x.is_primitive(); })))
      return false;
  return true;
}

void format(const Json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out += pad + "  " + Json(it.key()).dump() + ": ";
      format(it.value(), indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (j.is_array() && !j.empty() && !isFlat(j)) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad + "  ";
      format(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else {
    std::string flat = j.dump();
    if (j.is_array()) {  // one space after each comma between items
      std::string spaced;
      bool in_string = false;
      for (char c : flat) {
        if (c == '"') in_string = !in_string;
        spaced += c;
        if (c == ',' && !in_string) spaced += ' ';
      }
      flat = spaced;
    }
    out += flat;
  }
}

}  // namespace

std::string formatJson(const Json& j) {
  std::string out;
  format(j, 0, out);
  return out;
}

Json toJson(const Eigen::VectorXd& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

Json toJson(const Eigen::Vector3d& v) {
  return Json::array({v.x(), v.y(), v.z()});
}

Json toJson(const Contact& c) {
  return Json{{"p", toJson(c.p)}, {"n", toJson(c.n)}};
}

Json toJson(const Pose& X) {
  const Eigen::Matrix4d m = X.matrix();
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return rows;
}

Eigen::Vector3d vector3FromJson(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3)
    throw InvalidArgument(describeMismatch(where, "an array of 3 numbers", j.dump()));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InvalidArgument(describeMismatch(where, "an array of 3 numbers", j.dump()));
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) throw InvalidArgument(describeMismatch(where, "finite numbers", j.dump()));
  return v;
}

Contact contactFromJson(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("p") || !j.contains("n"))
    throw InvalidArgument(describeMismatch(where, "an object {\"p\": [x,y,z], \"n\": [x,y,z]}", j.dump()));
  Contact c;
  c.p = vector3FromJson(j["p"], where + ".p");
  c.n = vector3FromJson(j["n"], where + ".n");
  const double len = c.n.norm();
  if (!(len > 1e-12))
    throw InvalidArgument(describeMismatch(where + ".n", "a non-zero normal", j["n"].dump()));
  c.n /= len;
  return c;
}

Pose poseFromJson(const Json& j, const std::string& where) {
  const std::string expected = "a 4x4 row-major rigid transform [[r00,r01,r02,tx],...,[0,0,0,1]]";
  if (!j.is_array() || j.size() != 4) throw InvalidArgument(describeMismatch(where, expected, j.dump()));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4)
      throw InvalidArgument(describeMismatch(where, expected, j.dump()));
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number()) throw InvalidArgument(describeMismatch(where, expected, j.dump()));
      M(r, c) = j[r][c].get<double>();
    }
  }
  if (!M.allFinite()) throw InvalidArgument(describeMismatch(where, "finite numbers", j.dump()));
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw InvalidArgument(describeMismatch(where, "last row [0,0,0,1]", j[3].dump()));
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw InvalidArgument(describeMismatch(where, "a rotation (orthonormal, det +1)", j.dump()));
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

Json readJsonFile(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in)
    throw FileError(describeMismatch(what + " " + file.string(), "a readable JSON file", "no such file"));
  try {
    return Json::parse(in);
  } catch (const std::exception& e) {
    throw FileError(describeMismatch(what + " " + file.string(), "valid JSON",
                                     std::string("a parse error: ") + e.what()));
  }
}

}  // namespace tipgrasp
