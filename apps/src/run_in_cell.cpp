#include "tipgrasp/apps/run_in_cell.hpp"

#include <limits>
#include <map>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/scene_obstacles.hpp"
#include "tipgrasp/robot_io/mujoco_executor.hpp"

namespace tipgrasp::apps {
namespace {

// One object of the simulated world: its model and where it is now.
struct WorldObject {
  std::string id;
  const grasping::ObjectModel* model = nullptr;
  Pose X_WO = Pose::Identity();
};

// The catalog models of the world, loaded once each (the library's when it has the id).
class WorldModels {
 public:
  explicit WorldModels(const perception::ObjectLibrary& library) : library_(library) {}
  const grasping::ObjectModel& get(const std::string& id) {
    const auto names = library_.names();
    if (std::find(names.begin(), names.end(), id) != names.end()) return library_.model(id);
    auto it = loaded_.find(id);
    if (it == loaded_.end()) it = loaded_.emplace(id, loadObjectArgument(id, std::nullopt)).first;
    return it->second;
  }

 private:
  const perception::ObjectLibrary& library_;
  std::map<std::string, grasping::ObjectModel> loaded_;
};

// The world the simulation runs: the recording's ground truth, else the recognized objects where perceived.
std::vector<WorldObject> simulatedWorld(const SourceFrame& sf, const perception::PerceptionResult& perceived,
                                        const Pose& X_WC, WorldModels& models) {
  std::vector<WorldObject> world;
  if (sf.recording && !sf.recording->objects.empty()) {
    for (const auto& g : sf.recording->objects) world.push_back({g.id, &models.get(g.id), g.X_WO});
    return world;
  }
  for (const auto& o : perceived.objects)
    if (o.recognition.id != "unknown")
      world.push_back({o.recognition.id, &models.get(o.recognition.id), X_WC * o.recognition.X_CO});
  return world;
}

// The world object of `id` (of any id if empty) whose centre is nearest the perceived one, if within
// `max_distance` m.
std::optional<std::size_t> match(const std::vector<WorldObject>& world, const std::string& id,
                                 const Eigen::Vector3d& centre_W, double max_distance) {
  std::optional<std::size_t> best;
  double best_d = max_distance;
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (!id.empty() && world[i].id != id) continue;
    const double d = (world[i].X_WO * world[i].model->centerOfMass() - centre_W).norm();
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

// The pick's entry of the report: planned on `planned` at X_WO, run on `truth`.
Json pickJson(const PickResult& r, const Pose& X_WO, const grasping::ObjectModel& planned,
              const WorldObject& truth) {
  const auto& g = r.plan.result;
  Json plan{{"status", grasping::toString(g.status)}, {"time_s", r.plan_s}};
  if (g.found()) {
    Json contacts = Json::array();
    for (const auto& c : g.contacts) contacts.push_back(toJson(c));
    plan["q1"] = g.q1;
    plan["q"] = toJson(g.q);
    plan["X_OH"] = toJson(g.X_OH);
    plan["contacts"] = contacts;
  }
  return Json{
      {"status", toString(r.status)},
      {"reason", r.reason},
      {"trials", r.trials},
      {"retried", r.retried},
      {"X_WO", toJson(X_WO)},
      {"world_id", truth.id},
      {"X_WO_world", toJson(truth.X_WO)},
      {"pose_error_m", (X_WO * planned.centerOfMass() - truth.X_WO * truth.model->centerOfMass()).norm()},
      {"plan", plan},
      {"motion", r.motion.planned()
                     ? Json{{"status", grasping::toString(r.motion.status)},
                            {"duration_s", r.motion.duration()},
                            {"level_carry", r.motion.level_carry}}
                     : Json{{"status", grasping::toString(r.motion.status)}, {"reason", r.motion.reason}}},
      {"physics", r.motion.planned() ? robot_io::toJson(r.execution) : Json(nullptr)},
      {"time_s", {{"plan", r.plan_s}, {"motion", r.motion_s}, {"simulate", r.execute_s}}}};
}

// One perceived object picked in the world: planned on its model at the perceived pose, or on its completed
// cloud when unknown, with the scene map; run on the world object it is matched to, which with the other
// objects is left where the simulation put them.
class CellPicker {
 public:
  CellPicker(const learning::PlanningSession& session, const perception::ObjectLibrary& library,
             std::shared_ptr<const kinematics::Cell> cell, const SourceFrame& sf,
             const perception::PerceptionResult& perceived, const Pose& X_WC, std::vector<WorldObject>& world,
             const RunInCellOptions& o)
      : session_(session),
        library_(library),
        arm_(std::make_shared<const grasping::ArmGraspChecker>(cell, session.hand(),
                                                               session.planner().validator())),
        executor_(cell, session.hand()),
        sf_(sf),
        perceived_(perceived),
        X_WC_(X_WC),
        world_(world),
        o_(o),
        rng_(o.run.seed),
        ground_truth_(sf.recording && !sf.recording->objects.empty()) {
    pick_ = o.pick;
    pick_.planner = o.run.planner;
  }

  // Returns the pick's report entry; `succeeded` says whether the object ended in the bin.
  Json pick(std::size_t k, bool& succeeded) {
    succeeded = false;
    const auto& rec = perceived_.objects[k].recognition;
    Json entry{{"object", k}, {"id", rec.id}};
    if (rec.id == "unknown" && !ground_truth_) {
      entry["status"] = "unknown_object";
      entry["reason"] =
          "no model of it to simulate (the simulated world is the perceived one; a recording "
          "with ground truth runs its true object)";
      return entry;
    }
    std::optional<PlanningTarget> target;
    try {
      target.emplace(perceived_, k, sf_.frame, library_, session_, o_.run);
    } catch (const Error& e) {
      entry["status"] = "unplannable";
      entry["reason"] = e.what();
      return entry;
    }
    const grasping::ObjectModel& model = target->model();
    const Pose X_WO = X_WC_ * target->X_CO();
    if (o_.executor) return pickReal(entry, k, *target, X_WO, succeeded);
    const auto in_world =
        match(world_, target->unknown() ? "" : rec.id, X_WO * model.centerOfMass(), o_.match_distance);
    if (!in_world) {
      entry["status"] = "not_in_world";
      entry["reason"] = "no " + (target->unknown() ? std::string("object") : "'" + rec.id + "'") +
                        " within " + formatValue(o_.match_distance) + " m of the perceived " +
                        (target->unknown() ? "cloud's centre" : "pose") + " in the simulated world";
      return entry;
    }
    if (target->unknown()) entry["completion"] = perception::toJson(*target->completed());
    std::shared_ptr<const grasping::SceneObstacles> scene =
        o_.run.scene_collisions && perceived_.scene_map
            ? std::make_shared<const grasping::SceneObstacles>(
                  perceived_.scene_map->obstaclesFor(k, target->X_CO()))
            : grasping::tableOnlyScene(X_WO);
    std::vector<robot_io::SceneObject> others;
    std::vector<std::size_t> other_index;
    for (std::size_t i = 0; i < world_.size(); ++i)
      if (i != *in_world) {
        others.push_back({world_[i].model, world_[i].X_WO});
        other_index.push_back(i);
      }
    const WorldObject truth = world_[*in_world];
    PickOptions pick = pick_;
    if (target->unknown()) pick.motion.squeeze = o_.unknown_squeeze;
    const auto r = pickAndPlace(session_, arm_, executor_, model, target->hfts(), X_WO, scene, others, pick,
                                rng_, robot_io::SceneObject{truth.model, truth.X_WO});
    // The world as the simulation left it.
    if (!r.execution.snapshots.empty()) {
      const auto& last = r.execution.snapshots.back().X_WO;
      world_[*in_world].X_WO = last.at(0);
      for (std::size_t j = 0; j < other_index.size() && j + 1 < last.size(); ++j)
        world_[other_index[j]].X_WO = last[j + 1];
    }
    succeeded = r.status == PickStatus::Succeeded;
    entry.update(pickJson(r, X_WO, model, truth));
    if (target->unknown() && r.plan.result.found())
      entry["contacts_observed"] = target->contactsObserved(r.plan.result.contacts);
    return entry;
  }

 private:
  // The pick on the real devices: planned and run at the perceived pose, nothing simulated.
  Json pickReal(Json entry, std::size_t k, const PlanningTarget& target, const Pose& X_WO, bool& succeeded) {
    std::shared_ptr<const grasping::SceneObstacles> scene =
        o_.run.scene_collisions && perceived_.scene_map
            ? std::make_shared<const grasping::SceneObstacles>(
                  perceived_.scene_map->obstaclesFor(k, target.X_CO()))
            : grasping::tableOnlyScene(X_WO);
    PickOptions pick = pick_;
    if (target.unknown()) pick.motion.squeeze = o_.unknown_squeeze;
    const auto r = pickAndPlace(session_, arm_, *o_.executor, target.model(), target.hfts(), X_WO, scene, {},
                                pick, rng_);
    succeeded = r.status == PickStatus::Succeeded;
    entry.update(
        pickJson(r, X_WO, target.model(), WorldObject{target.model().name(), &target.model(), X_WO}));
    if (target.unknown()) entry["completion"] = perception::toJson(*target.completed());
    return entry;
  }

  const learning::PlanningSession& session_;
  const perception::ObjectLibrary& library_;
  std::shared_ptr<const grasping::ArmGraspChecker> arm_;
  const robot_io::MujocoExecutor executor_;
  const SourceFrame& sf_;
  const perception::PerceptionResult& perceived_;
  const Pose X_WC_;
  std::vector<WorldObject>& world_;
  const RunInCellOptions& o_;
  PickOptions pick_;
  Rng rng_;
  const bool ground_truth_;  // the world is the recording's ground truth
};

}  // namespace

Json runInCell(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, std::shared_ptr<const kinematics::Cell> cell,
               const RunInCellOptions& o) {
  requireOption(o.match_distance > 0.0, "RunInCellOptions.match_distance", "m > 0", o.match_distance);
  requireOption(o.unknown_squeeze >= 0.0, "RunInCellOptions.unknown_squeeze", "m >= 0", o.unknown_squeeze);
  if (!cell) throw InvalidArgument(describeMismatch("run --executor sim", "a cell", "none"));
  const auto sf = readSourceFrame(source, o.run.perceive, "run");
  perception::PerceptionOptions popt = o.run.perceive.pipeline;
  popt.build_scene_map = true;
  const auto perceived = perception::perceive(sf.frame, &library, popt);
  const Pose X_WC = sf.frame.X_WC.value_or(cell->X_WC);
  WorldModels models(library);
  auto world = simulatedWorld(sf, perceived, X_WC, models);

  Json report = perception::toJson(perceived);
  report["source"] = sf.source->describe();
  report["frame_index"] = sf.index;
  report["world"] = o.executor                                       ? "real"
                    : sf.recording && !sf.recording->objects.empty() ? "ground_truth"
                                                                     : "perceived";
  report["X_WC"] = toJson(X_WC);
  CellPicker picker(session, library, cell, sf, perceived, X_WC, world, o);
  Json picks = Json::array();
  int picked = 0;
  for (std::size_t k = 0; k < perceived.objects.size(); ++k) {
    bool succeeded = false;
    picks.push_back(picker.pick(k, succeeded));
    picked += succeeded;
    const Json& physics = picks.back().contains("physics") ? picks.back()["physics"] : Json(nullptr);
    const std::string outcome = physics.is_object() ? physics.value("outcome", "") : "";
    if (o.executor && (outcome == "device_fault" || outcome == "emergency_stopped")) {
      report["stopped"] = physics.value("reason", "");  // no more picks after a device fault
      break;
    }
  }
  report["picks"] = picks;
  report["picked"] = picked;
  return report;
}

}  // namespace tipgrasp::apps
