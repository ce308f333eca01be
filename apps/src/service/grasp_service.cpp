#include "tipgrasp/apps/grasp_service.hpp"

#include <chrono>
#include <exception>

#include "tipgrasp/apps/execute_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/learning/many_grasps.hpp"
#include "tipgrasp/perception/user_models.hpp"

namespace tipgrasp::apps {
namespace {

ServiceReply badRequest(const RequestError& e) {
  return {400, Json{{"error", e.what()}, {"field", e.field()}}};
}

// The cache key of an object request (inline ones are not cached: "").
std::string objectKey(const ObjectRequest& r) {
  switch (r.kind) {
    case ObjectRequest::Kind::Named:
      return "object:" + r.name + ":" + r.unit.value_or("");
    case ObjectRequest::Kind::CloudFile:
      return "cloud:" + r.name + ":" + r.unit.value_or("");
    default:
      return "";
  }
}

// Catalog objects and mesh files record their collision tree in `cache_dir`; inline meshes and clouds do not
// (a client's each new mesh would leave a file).
grasping::ObjectModel loadObject(const ObjectRequest& r, const std::filesystem::path& cache_dir) {
  grasping::ObjectModelOptions o;
  o.unit_scale = grasping::unitScale(r.unit.value_or("m"));
  switch (r.kind) {
    case ObjectRequest::Kind::Named:
      return loadObjectArgument(r.name, r.unit, cache_dir);
    case ObjectRequest::Kind::CloudFile:
      return perception::loadUserModel({std::filesystem::path(r.name).stem().string(), r.name, o.unit_scale},
                                       o);
    case ObjectRequest::Kind::InlineMesh:
      return grasping::ObjectModel::fromMesh(r.name, r.mesh, o);
    case ObjectRequest::Kind::InlineCloud:
      return grasping::ObjectModel::fromCloud(r.name, r.points, r.normals, o);
  }
  throw InvalidArgument("unknown object request");
}

// The request's budget: its own (capped by the service's) or the service's.
double budgetOf(const std::optional<double>& asked, double max_budget_s) {
  return asked ? std::min(*asked, max_budget_s) : max_budget_s;
}

}  // namespace

GraspService::GraspService(GraspServiceOptions options) : options_(std::move(options)) {
  if (!(options_.max_budget_s > 0))
    throw InvalidArgument(
        describeMismatch("GraspServiceOptions max_budget_s", "> 0 s", std::to_string(options_.max_budget_s)));
  cell_ = std::make_shared<const kinematics::Cell>(
      kinematics::loadCell(options_.cell.empty() ? defaultCellFile() : options_.cell));
  session(options_.hand, "kdtree");
  if (!options_.memory.empty() && std::filesystem::exists(options_.memory))
    for (const char* learned : {"forest", "rstar"}) {
      try {
        session(options_.hand, learned);
      } catch (const Error&) {  // a memory without R or R* yet: such requests get 422
      }
    }
  for (const auto& name : options_.preload) {
    ObjectRequest r;
    r.name = name;
    object(r);
  }
}

GraspService::~GraspService() = default;

std::shared_ptr<const GraspService::LoadedObject> GraspService::object(const ObjectRequest& r) const {
  const std::string key = objectKey(r);
  if (!key.empty()) {
    std::lock_guard lock(mutex_);
    if (const auto it = objects_.find(key); it != objects_.end()) return it->second;
  }
  auto model = loadObject(r, options_.cache_dir);
  auto hfts = grasping::Hfts::loadOrBuild(model, {}, options_.cache_dir);
  auto loaded = std::make_shared<const LoadedObject>(LoadedObject{std::move(model), std::move(hfts)});
  if (!key.empty()) {
    std::lock_guard lock(mutex_);
    return objects_.emplace(key, loaded).first->second;  // a concurrent load of the same key: the first kept
  }
  return loaded;
}

const learning::PlanningSession& GraspService::session(const std::string& hand_name,
                                                       const std::string& heuristic) const {
  const std::string hand = hand_name.empty() ? options_.hand : hand_name;
  const std::string key = hand + "|" + heuristic;
  std::lock_guard lock(mutex_);  // sessions load once; a first request for one waits for it
  auto& slot = sessions_[key];
  if (!slot) {
    learning::HeuristicChoice choice;
    choice.kind = heuristic;
    if (heuristic != "kdtree") {
      if (options_.memory.empty())
        throw InvalidArgument(
            describeMismatch("heuristic " + heuristic, "a service started with --memory DB", "no memory"));
      choice.memory = options_.memory;
    }
    try {
      slot = std::make_unique<learning::PlanningSession>(loadHand(hand), options_.cache_dir, choice);
    } catch (...) {
      sessions_.erase(key);
      throw;
    }
  }
  return *slot;
}

ServiceReply GraspService::plan(const PlanRequest& q) const {
  const auto& s = session(q.hand, q.heuristic);
  const auto obj = object(q.object);
  if (q.record && options_.memory.empty())
    throw RequestError("record", "field 'record': expected a service started with --memory DB, got none");
  const double budget = budgetOf(q.budget_s, options_.max_budget_s);
  grasping::PlannerOptions planner;
  planner.search.alpha = q.alpha.value_or(learning::defaultAlpha(q.heuristic));
  planner.termination.time_limit = std::min(q.time_limit.value_or(planner.termination.time_limit), budget);
  Json report;
  if (q.grasps) {
    learning::ManyGraspsOptions many;
    many.grasps = *q.grasps;
    many.threads = q.threads;
    many.time_limit = budget;
    const auto grasps = learning::planManyGrasps(s, obj->model, obj->hfts, planner, q.seed, many);
    report = manyGraspsReport(s, obj->model, grasps, many, planner, q.seed);
    if (q.record) {
      std::lock_guard lock(record_mutex_);
      report["recorded_experiences"] = recordGrasps(options_.memory, s.hand(), obj->model, grasps);
    }
  } else {
    Rng rng(q.seed);
    const auto p = s.plan(obj->model, obj->hfts, planner, rng);
    report = planReport(s, obj->model, p, planner, q.seed);
    if (q.record) {
      std::lock_guard lock(record_mutex_);
      report["recorded_experience"] =
          p.result.found() ? Json(recordExperience(options_.memory, s.hand(), obj->model, p.result))
                           : Json(nullptr);
    }
  }
  return {200, std::move(report)};
}

ServiceReply GraspService::execute(const ExecuteRequest& q) const {
  if (q.record && options_.memory.empty())
    throw RequestError("record", "field 'record': expected a service started with --memory DB, got none");
  const auto& s = session(q.hand.empty() ? cell_->hand_urdf.string() : q.hand, q.heuristic);
  const auto obj = object(q.object);
  PickOptions pick;
  pick.planner.search.alpha = q.alpha.value_or(learning::defaultAlpha(q.heuristic));
  if (q.time_limit) pick.planner.termination.time_limit = std::min(*q.time_limit, options_.max_budget_s);
  pick.max_trials = q.max_trials;
  std::optional<Eigen::VectorXd> pose;
  if (q.pose) pose = Eigen::VectorXd(*q.pose);
  Rng rng(q.seed);
  const auto [X_WO, r] = pickInCell(s, cell_, obj->model, obj->hfts, pose, q.seed, pick, rng);
  auto report = pickReport(s, obj->model, X_WO, r, pick, q.seed);
  if (q.record) {
    std::lock_guard lock(record_mutex_);
    report["recorded_experience"] =
        r.status == PickStatus::Succeeded
            ? Json(recordExperience(options_.memory, s.hand(), obj->model, r.plan.result,
                                    robot_io::toString(r.execution.outcome)))
            : Json(nullptr);
  }
  return {200, std::move(report)};
}

ServiceReply GraspService::record(const RecordRequest& q) const {
  if (options_.memory.empty())
    throw RequestError("", "the request: expected a service started with --memory DB, got none");
  const auto& s = session(q.hand, "kdtree");
  if (q.q.size() != s.hand().numActuated())
    throw RequestError("grasp.q", "field 'grasp.q': expected " + std::to_string(s.hand().numActuated()) +
                                      " joint angles (" + s.hand().name() + "), got " +
                                      std::to_string(q.q.size()));
  if (static_cast<int>(q.contacts.size()) != s.hand().numFingertips())
    throw RequestError("grasp.contacts", "field 'grasp.contacts': expected " +
                                             std::to_string(s.hand().numFingertips()) + " contacts, got " +
                                             std::to_string(q.contacts.size()));
  const auto obj = object(q.object);
  grasping::PlanResult grasp;
  grasp.status = grasping::PlanStatus::Found;
  grasp.q = q.q;
  grasp.contacts = q.contacts;
  grasp.q1 = q.q1;
  grasp.epsilon = q.epsilon;
  std::lock_guard lock(record_mutex_);
  const auto id = recordExperience(options_.memory, s.hand(), obj->model, grasp, q.outcome);
  return {200, Json{{"status", "recorded"}, {"recorded_experience", id}, {"object", obj->model.name()}}};
}

Json GraspService::health() const {
  std::lock_guard lock(mutex_);
  Json sessions = Json::array();
  for (const auto& [key, s] : sessions_) sessions.push_back(key);
  return Json{{"status", "ok"},
              {"hand", options_.hand},
              {"sessions", sessions},
              {"objects_loaded", objects_.size()},
              {"requests", requests_.load()},
              {"memory", options_.memory.string()},
              {"max_budget_s", options_.max_budget_s}};
}

ServiceReply GraspService::handle(const std::string& method, const std::string& path,
                                  const std::string& body) const {
  ++requests_;
  const bool get = method == "GET", post = method == "POST";
  try {
    if (path == "/health")
      return get ? ServiceReply{200, health()} : ServiceReply{405, Json{{"error", "GET /health"}}};
    if (path == "/objects") {
      if (!get) return {405, Json{{"error", "GET /objects"}}};
      Json names = Json::array();
      const auto catalog = grasping::ObjectCatalog::load(catalogPath());
      for (const auto& e : catalog.entries()) names.push_back(e.name);
      return {200, Json{{"objects", names}}};
    }
    if (path == "/plan" || path == "/execute" || path == "/record") {
      if (!post) return {405, Json{{"error", "POST " + path + " with a JSON body"}}};
      if (path == "/plan") return plan(parsePlanRequest(body));
      if (path == "/execute") return execute(parseExecuteRequest(body));
      return record(parseRecordRequest(body));
    }
    return {404,
            Json{{"error", "no endpoint " + method + " " + path +
                               " (GET /health, GET /objects, POST /plan, POST /execute, POST /record)"}}};
  } catch (const RequestError& e) {
    return badRequest(e);
  } catch (const Error& e) {  // well-formed, but the service cannot serve it (a file it cannot read, ...)
    return {422, Json{{"error", e.what()}}};
  } catch (const std::exception& e) {
    return {500, Json{{"error", std::string("internal error: ") + e.what()}}};
  }
}

}  // namespace tipgrasp::apps
