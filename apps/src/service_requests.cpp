#include "tipgrasp/apps/service_requests.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tipgrasp::apps {
namespace {

// What a JSON value is, in words, for messages ("a string", "the number 3", ...; long values cut).
std::string describe(const Json& v) {
  std::string text = v.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  if (v.is_string()) return "the string " + text;
  if (v.is_number()) return "the number " + text;
  if (v.is_boolean()) return text;
  if (v.is_null()) return "null";
  if (v.is_array()) return "an array of " + std::to_string(v.size());
  return "an object";
}

[[noreturn]] void fail(const std::string& field, const std::string& expected, const Json& got) {
  throw RequestError(field, "field '" + field + "': expected " + expected + ", got " + describe(got));
}

// The fields of a request body: a JSON object whose keys are all in `allowed`.
class Fields {
 public:
  Fields(const std::string& body, std::initializer_list<const char*> allowed) {
    try {
      json_ = Json::parse(body);
    } catch (const Json::exception& e) {
      throw RequestError(
          "", std::string("the body: expected a JSON object, got text that is not JSON (") + e.what() + ")");
    }
    if (!json_.is_object())
      throw RequestError("", "the body: expected a JSON object, got " + describe(json_));
    for (const auto& item : json_.items()) {
      const std::string& key = item.key();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
        std::string known;
        for (const char* a : allowed) known += (known.empty() ? "" : ", ") + std::string(a);
        throw RequestError(
            key, "field '" + key + "': not a field of this request (expected one of " + known + ")");
      }
    }
  }
  bool has(const char* name) const { return json_.contains(name); }
  const Json& at(const char* name) const { return json_.at(name); }

  std::optional<std::string> string(const char* name) const {
    if (!has(name)) return std::nullopt;
    const auto& v = at(name);
    if (!v.is_string() || v.get_ref<const std::string&>().empty()) fail(name, "a non-empty string", v);
    return v.get<std::string>();
  }
  std::optional<std::string> oneOf(const char* name, std::initializer_list<const char*> values) const {
    auto s = string(name);
    if (s && std::none_of(values.begin(), values.end(), [&](const char* v) { return *s == v; })) {
      std::string list;
      for (const char* v : values) list += (list.empty() ? "" : ", ") + std::string(v);
      fail(name, "one of " + list, at(name));
    }
    return s;
  }
  std::optional<std::uint64_t> unsignedInteger(const char* name, std::uint64_t lo, std::uint64_t hi) const {
    if (!has(name)) return std::nullopt;
    const auto& v = at(name);
    if (!v.is_number_unsigned() || v.get<std::uint64_t>() < lo || v.get<std::uint64_t>() > hi)
      fail(name, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
    return v.get<std::uint64_t>();
  }
  std::optional<double> number(const char* name, double lo, double hi, bool lo_open) const {
    if (!has(name)) return std::nullopt;
    const auto& v = at(name);
    const double x = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(x) || x > hi || (lo_open ? x <= lo : x < lo))
      fail(name,
           "a number in " + std::string(lo_open ? "(" : "[") + std::to_string(lo) + ", " +
               std::to_string(hi) + "]",
           v);
    return x;
  }
  bool flag(const char* name) const {
    if (!has(name)) return false;
    if (!at(name).is_boolean()) fail(name, "true or false", at(name));
    return at(name).get<bool>();
  }

 private:
  Json json_;
};

// A 3 × n matrix from an array of n [x, y, z] (finite); `field` names it in messages.
template <class Matrix>
Matrix columnsOf(const Json& v, const std::string& field, std::size_t max_rows) {
  if (!v.is_array() || v.empty() || v.size() > max_rows)
    fail(field, "a non-empty array of at most " + std::to_string(max_rows) + " triples", v);
  Matrix m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& row = v[i];
    const std::string where = field + "[" + std::to_string(i) + "]";
    if (!row.is_array() || row.size() != 3) fail(where, "an array of 3 numbers", row);
    for (std::size_t k = 0; k < 3; ++k) {
      using Scalar = typename Matrix::Scalar;
      const auto& x = row[k];
      if constexpr (std::is_integral_v<Scalar>) {
        if (!x.is_number_unsigned() ||
            x.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
          fail(where, "3 non-negative vertex indices", row);
        m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) =
            static_cast<int>(x.get<std::uint64_t>());
      } else {
        if (!x.is_number() || !std::isfinite(x.get<double>())) fail(where, "3 finite numbers", row);
        m(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = x.get<double>();
      }
    }
  }
  return m;
}

// Points per inline mesh or cloud at most (a Kinect frame has 307 200).
constexpr std::size_t kMaxInlineRows = 2000000;

ObjectRequest objectOf(const Fields& f) {
  const int given = int{f.has("object")} + int{f.has("mesh")} + int{f.has("cloud")};
  if (given != 1)
    throw RequestError(
        given == 0 ? "object" : "mesh",
        "fields 'object', 'mesh', 'cloud': expected exactly one of them, got " + std::to_string(given));
  ObjectRequest o;
  o.unit = f.oneOf("unit", {"m", "cm", "mm"});
  const auto name = f.string("name");
  if (f.has("object")) {
    o.kind = ObjectRequest::Kind::Named;
    o.name = *f.string("object");
    if (name) throw RequestError("name", "field 'name': only with an inline 'mesh' or 'cloud'");
  } else if (f.has("mesh")) {
    const auto& m = f.at("mesh");
    if (!m.is_object() || !m.contains("vertices") || !m.contains("triangles") || m.size() != 2)
      fail("mesh", "{\"vertices\": [[x,y,z], ...], \"triangles\": [[i,j,k], ...]}", m);
    o.kind = ObjectRequest::Kind::InlineMesh;
    o.mesh.vertices = columnsOf<Eigen::Matrix3Xd>(m.at("vertices"), "mesh.vertices", kMaxInlineRows);
    o.mesh.triangles = columnsOf<Eigen::Matrix3Xi>(m.at("triangles"), "mesh.triangles", 2 * kMaxInlineRows);
    if (o.mesh.triangles.maxCoeff() >= o.mesh.vertices.cols())
      throw RequestError("mesh.triangles", "field 'mesh.triangles': expected vertex indices below " +
                                               std::to_string(o.mesh.vertices.cols()) + ", got " +
                                               std::to_string(o.mesh.triangles.maxCoeff()));
    o.name = name.value_or("request-mesh");
  } else if (f.at("cloud").is_string()) {
    o.kind = ObjectRequest::Kind::CloudFile;
    o.name = *f.string("cloud");
    if (name) throw RequestError("name", "field 'name': only with an inline 'mesh' or 'cloud'");
  } else {
    const auto& c = f.at("cloud");
    if (!c.is_object() || !c.contains("points") || !c.contains("normals") || c.size() != 2)
      fail("cloud", "a cloud file's path or {\"points\": [[x,y,z], ...], \"normals\": [[x,y,z], ...]}", c);
    o.kind = ObjectRequest::Kind::InlineCloud;
    o.points = columnsOf<Eigen::Matrix3Xd>(c.at("points"), "cloud.points", kMaxInlineRows);
    o.normals = columnsOf<Eigen::Matrix3Xd>(c.at("normals"), "cloud.normals", kMaxInlineRows);
    if (o.normals.cols() != o.points.cols())
      throw RequestError("cloud.normals", "field 'cloud.normals': expected one normal per point (" +
                                              std::to_string(o.points.cols()) + "), got " +
                                              std::to_string(o.normals.cols()));
    o.name = name.value_or("request-cloud");
  }
  return o;
}

constexpr double kMaxSeconds = 3600.0;

}  // namespace

PlanRequest parsePlanRequest(const std::string& body) {
  const Fields f(body, {"object", "mesh", "cloud", "unit", "name", "hand", "heuristic", "seed", "time_limit",
                        "alpha", "grasps", "threads", "budget_s", "record"});
  PlanRequest r;
  r.object = objectOf(f);
  r.hand = f.string("hand").value_or("");
  r.heuristic = f.oneOf("heuristic", {"kdtree", "forest", "rstar"}).value_or("kdtree");
  r.seed = f.unsignedInteger("seed", 0, std::numeric_limits<std::uint64_t>::max()).value_or(1);
  r.time_limit = f.number("time_limit", 0, kMaxSeconds, true);
  r.alpha = f.number("alpha", 0, 1e6, false);
  if (const auto n = f.unsignedInteger("grasps", 1, 100000)) r.grasps = static_cast<std::size_t>(*n);
  r.threads = static_cast<int>(f.unsignedInteger("threads", 0, 1024).value_or(0));
  r.budget_s = f.number("budget_s", 0, kMaxSeconds, true);
  r.record = f.flag("record");
  return r;
}

ExecuteRequest parseExecuteRequest(const std::string& body) {
  const Fields f(body, {"object", "mesh", "unit", "name", "hand", "heuristic", "seed", "pose", "time_limit",
                        "alpha", "max_trials", "record"});
  ExecuteRequest r;
  r.object = objectOf(f);
  r.hand = f.string("hand").value_or("");
  r.heuristic = f.oneOf("heuristic", {"kdtree", "forest", "rstar"}).value_or("kdtree");
  r.seed = f.unsignedInteger("seed", 0, std::numeric_limits<std::uint64_t>::max()).value_or(1);
  if (f.has("pose")) {
    const auto& p = f.at("pose");
    if (!p.is_array() || p.size() != 3 || std::any_of(p.begin(), p.end(), [](const Json& x) {
          return !x.is_number() || !std::isfinite(x.get<double>());
        }))
      fail("pose", "[x, y, yaw] (m, m, rad: 3 finite numbers)", p);
    r.pose = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  r.time_limit = f.number("time_limit", 0, kMaxSeconds, true);
  r.alpha = f.number("alpha", 0, 1e6, false);
  r.max_trials = static_cast<int>(f.unsignedInteger("max_trials", 1, 100).value_or(3));
  r.record = f.flag("record");
  return r;
}

RecordRequest parseRecordRequest(const std::string& body) {
  const Fields f(body, {"object", "mesh", "unit", "name", "hand", "grasp", "outcome"});
  RecordRequest r;
  r.object = objectOf(f);
  r.hand = f.string("hand").value_or("");
  r.outcome = f.string("outcome").value_or("");
  if (!f.has("grasp"))
    throw RequestError("grasp", "field 'grasp': expected a grasp as plan prints it, got none");
  const auto& g = f.at("grasp");
  if (!g.is_object()) fail("grasp", "a grasp as plan prints it (an object)", g);
  for (const char* key : {"q", "contacts", "q1"})
    if (!g.contains(key))
      throw RequestError(std::string("grasp.") + key,
                         "field 'grasp." + std::string(key) + "': expected it, got none");
  const auto& q = g.at("q");
  if (!q.is_array() || q.empty() || q.size() > 64 || std::any_of(q.begin(), q.end(), [](const Json& x) {
        return !x.is_number() || !std::isfinite(x.get<double>());
      }))
    fail("grasp.q", "the hand's joint angles (a non-empty array of finite numbers, rad)", q);
  r.q.resize(static_cast<Eigen::Index>(q.size()));
  for (std::size_t i = 0; i < q.size(); ++i) r.q[static_cast<Eigen::Index>(i)] = q[i].get<double>();
  const auto& cs = g.at("contacts");
  if (!cs.is_array() || cs.empty() || cs.size() > 16)
    fail("grasp.contacts", "1 to 16 contacts {\"p\", \"n\"}", cs);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const std::string where = "grasp.contacts[" + std::to_string(i) + "]";
    try {
      r.contacts.push_back(contactFromJson(cs[i], where));
    } catch (const std::exception& e) {
      throw RequestError(where, "field '" + where + "': " + e.what());
    }
  }
  const auto& q1 = g.at("q1");
  if (!q1.is_number() || !std::isfinite(q1.get<double>()) || q1.get<double>() < 0)
    fail("grasp.q1", "a finite number ≥ 0", q1);
  r.q1 = q1.get<double>();
  if (g.contains("epsilon_cm")) {
    const auto& e = g.at("epsilon_cm");
    if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() < 0)
      fail("grasp.epsilon_cm", "a finite number ≥ 0 (cm)", e);
    r.epsilon = e.get<double>() / 100.0;
  }
  return r;
}

}  // namespace tipgrasp::apps
