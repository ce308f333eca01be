#pragma once
/// The grasp service behind `tipgrasp serve` (docs/service.md): hands, planning sessions (heuristics),
/// objects with their HFTS, the cell and the memory loaded once, answering requests whose replies are the
/// JSON the CLI prints. Transport-free (apps/src/service/http_server.cpp puts it on HTTP); handle() is const
/// and thread-safe: concurrent requests share what is loaded, and each plans on its own.

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tipgrasp/apps/service_requests.hpp"
#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/learning/planning_session.hpp"

namespace tipgrasp::apps {

struct GraspServiceOptions {
  /// The memory: R and R* for "heuristic": "forest" / "rstar", and where "record" stores (empty: none;
  /// such requests are then refused with 400).
  std::filesystem::path memory;
  /// Cache folder of the kd-tree and HFTS files.
  std::filesystem::path cache_dir = grasping::defaultCacheDirectory();
  /// The hand requests plan with unless they name one (bundled name or URDF path).
  std::string hand = "sdh";
  /// The cell of "execute" (empty: the bundled KR5 cell).
  std::filesystem::path cell;
  /// Catalog objects loaded (with their HFTS) before the first request.
  std::vector<std::string> preload = {"rivella", "box", "pen", "jug", "ball", "key"};
  /// The largest time budget of a request, s (> 0, default 30): a request's "budget_s" is capped by it and
  /// a request without one gets it.
  double max_budget_s = 30.0;
};

/// A reply: an HTTP-style status (200 answered, with the result's own status inside; 400 a bad request,
/// {"error", "field"}; 404 no such endpoint; 405 wrong method; 422 a well-formed request the service cannot
/// serve, e.g. an object file it cannot read, {"error"}; 500 an internal error) and the JSON body.
struct ServiceReply {
  int status = 200;
  Json body;
};

class GraspService {
 public:
  /// Loads the default hand's kd-tree session (and R, R* when the memory has them) and the preloaded
  /// objects. Throws what loading them throws.
  explicit GraspService(GraspServiceOptions options);
  ~GraspService();
  GraspService(const GraspService&) = delete;
  GraspService& operator=(const GraspService&) = delete;

  /// One request: GET /health, GET /objects, POST /plan, POST /execute, POST /record.
  ServiceReply handle(const std::string& method, const std::string& path, const std::string& body) const;

  ServiceReply plan(const PlanRequest& request) const;
  ServiceReply execute(const ExecuteRequest& request) const;
  ServiceReply record(const RecordRequest& request) const;
  /// {"status": "ok", "hand", "heuristics", "objects_loaded", "requests", "memory"}.
  Json health() const;

  const GraspServiceOptions& options() const { return options_; }

 private:
  struct LoadedObject {
    grasping::ObjectModel model;
    grasping::Hfts hfts;
  };
  std::shared_ptr<const LoadedObject> object(const ObjectRequest& request) const;
  const learning::PlanningSession& session(const std::string& hand, const std::string& heuristic) const;

  GraspServiceOptions options_;
  std::shared_ptr<const kinematics::Cell> cell_;
  mutable std::mutex mutex_;  // guards the two maps (their entries are immutable once in)
  mutable std::map<std::string, std::shared_ptr<const LoadedObject>> objects_;
  mutable std::map<std::string, std::unique_ptr<learning::PlanningSession>> sessions_;
  mutable std::mutex record_mutex_;  // one writer of the memory at a time
  mutable std::atomic<std::uint64_t> requests_{0};
};

}  // namespace tipgrasp::apps
