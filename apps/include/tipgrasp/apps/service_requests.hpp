#pragma once
/// The requests of the grasp service (docs/service.md), parsed and checked before anything runs. Every field
/// is named as the CLI flag it mirrors (`--time-limit` → "time_limit"); unknown fields are refused, so a typo
/// is not silently ignored. Parsing never throws anything but RequestError.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"

namespace tipgrasp::apps {

/// A bad request: `field` names the offending field ("" for the body itself), what() says what was expected
/// and what came. The service answers it with HTTP 400 and {"error", "field"}.
class RequestError : public std::runtime_error {
 public:
  RequestError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// The object of a request: exactly one of "object" (a catalog name or a mesh file on the service's
/// machine), "mesh" (inline: {"vertices": [[x,y,z], ...], "triangles": [[i,j,k], ...]}) or "cloud" (a point
/// cloud file such as a PCD on the service's machine, normals estimated; or inline: {"points": [[x,y,z],
/// ...], "normals": [[x,y,z], ...]}, outward unit normals).
struct ObjectRequest {
  enum class Kind { Named, InlineMesh, CloudFile, InlineCloud };
  Kind kind = Kind::Named;
  /// Named: the catalog name or mesh path. CloudFile: the path. Inline: "name" of the request, else
  /// "request-mesh" / "request-cloud".
  std::string name;
  /// "unit": m, cm or mm (file and inline coordinates; catalog objects know theirs).
  std::optional<std::string> unit;
  TriangleMesh mesh;
  Eigen::Matrix3Xd points, normals;
};

/// POST /plan: {"object"|"mesh"|"cloud", "unit", "name", "hand", "heuristic", "seed", "time_limit",
/// "alpha", "grasps", "threads", "budget_s", "record"}.
struct PlanRequest {
  ObjectRequest object;
  std::string hand;  ///< empty: the service's hand
  std::string heuristic = "kdtree";
  std::uint64_t seed = 1;
  /// Per plan, s (> 0); default the planner's.
  std::optional<double> time_limit;
  std::optional<double> alpha;
  /// Many grasps: N ≥ 1 (the reply is then plan --grasps's).
  std::optional<std::size_t> grasps;
  int threads = 0;
  /// The whole request's budget, s (> 0; capped by the service's limit).
  std::optional<double> budget_s;
  /// Store the grasps found in the service's memory.
  bool record = false;
};

/// POST /execute: {"object"|"mesh", "unit", "name", "hand", "heuristic", "seed", "pose": [x, y, yaw],
/// "time_limit", "max_trials", "alpha", "record"}; executed in the service's simulated cell.
struct ExecuteRequest {
  ObjectRequest object;
  std::string hand;
  std::string heuristic = "kdtree";
  std::uint64_t seed = 1;
  std::optional<Eigen::Vector3d> pose;
  std::optional<double> time_limit;
  std::optional<double> alpha;
  int max_trials = 3;
  bool record = false;
};

/// POST /record: {"object"|"mesh", "unit", "name", "hand", "grasp": a grasp as plan prints it (its "q",
/// "contacts", "q1", "epsilon_cm"), "outcome"}: stores it as an experience in the service's memory.
struct RecordRequest {
  ObjectRequest object;
  std::string hand;
  Eigen::VectorXd q;
  std::vector<Contact> contacts;
  double q1 = 0.0;
  double epsilon = 0.0;  ///< m
  std::string outcome;
};

/// Parse a request body (JSON text). Throw RequestError.
PlanRequest parsePlanRequest(const std::string& body);
ExecuteRequest parseExecuteRequest(const std::string& body);
RecordRequest parseRecordRequest(const std::string& body);

}  // namespace tipgrasp::apps
