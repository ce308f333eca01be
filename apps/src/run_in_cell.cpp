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

// The world object of `id` whose centre is nearest the perceived one, if within `max_distance` m.
std::optional<std::size_t> match(const std::vector<WorldObject>& world, const std::string& id,
                                 const Eigen::Vector3d& centre_W, double max_distance) {
  std::optional<std::size_t> best;
  double best_d = max_distance;
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (world[i].id != id) continue;
    const double d = (world[i].X_WO * world[i].model->centerOfMass() - centre_W).norm();
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

// The pick's entry of the report.
Json pickJson(const PickResult& r, const Pose& X_WO, const Pose& X_WO_world, const grasping::ObjectModel& m) {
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
  return Json{{"status", toString(r.status)},
              {"reason", r.reason},
              {"trials", r.trials},
              {"retried", r.retried},
              {"X_WO", toJson(X_WO)},
              {"X_WO_world", toJson(X_WO_world)},
              {"pose_error_m", (X_WO * m.centerOfMass() - X_WO_world * m.centerOfMass()).norm()},
              {"plan", plan},
              {"motion", r.motion.planned() ? Json{{"status", grasping::toString(r.motion.status)},
                                                   {"duration_s", r.motion.duration()},
                                                   {"level_carry", r.motion.level_carry}}
                                            : Json{{"status", grasping::toString(r.motion.status)},
                                                   {"reason", r.motion.reason}}},
              {"physics", r.motion.planned() ? robot_io::toJson(r.execution) : Json(nullptr)},
              {"time_s", {{"plan", r.plan_s}, {"motion", r.motion_s}, {"simulate", r.execute_s}}}};
}

}  // namespace

Json runInCell(const std::string& source, const learning::PlanningSession& session,
               const perception::ObjectLibrary& library, std::shared_ptr<const kinematics::Cell> cell,
               const RunInCellOptions& o) {
  requireOption(o.match_distance > 0.0, "RunInCellOptions.match_distance", "m > 0", o.match_distance);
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
  report["world"] = sf.recording && !sf.recording->objects.empty() ? "ground_truth" : "perceived";
  report["X_WC"] = toJson(X_WC);
  const auto arm =
      std::make_shared<const grasping::ArmGraspChecker>(cell, session.hand(), session.planner().validator());
  const robot_io::MujocoExecutor executor(cell, session.hand());
  PickOptions pick = o.pick;
  pick.planner = o.run.planner;
  Rng rng(o.run.seed);
  Json picks = Json::array();
  int picked = 0;
  for (std::size_t k = 0; k < perceived.objects.size(); ++k) {
    const auto& rec = perceived.objects[k].recognition;
    Json entry{{"object", k}, {"id", rec.id}};
    if (rec.id == "unknown") {
      entry["status"] = "unknown_object";
      entry["reason"] = "no model of the object to simulate";
      picks.push_back(entry);
      continue;
    }
    const auto& model = library.model(rec.id);
    const Pose X_WO = X_WC * rec.X_CO;
    const auto in_world = match(world, rec.id, X_WO * model.centerOfMass(), o.match_distance);
    if (!in_world) {
      entry["status"] = "not_in_world";
      entry["reason"] = "no '" + rec.id + "' within " + formatValue(o.match_distance) +
                        " m of the perceived pose in the simulated world";
      picks.push_back(entry);
      continue;
    }
    std::shared_ptr<const grasping::SceneObstacles> scene =
        o.run.scene_collisions && perceived.scene_map
            ? std::make_shared<const grasping::SceneObstacles>(perceived.scene_map->obstaclesFor(k, rec.X_CO))
            : grasping::tableOnlyScene(X_WO);
    std::vector<robot_io::SceneObject> others;
    std::vector<std::size_t> other_index;
    for (std::size_t i = 0; i < world.size(); ++i)
      if (i != *in_world) {
        others.push_back({world[i].model, world[i].X_WO});
        other_index.push_back(i);
      }
    const Pose X_WO_world = world[*in_world].X_WO;
    const auto r = pickAndPlace(session, arm, executor, model, session.hfts(model), X_WO, scene, others, pick,
                                rng, X_WO_world);
    // The world as the simulation left it.
    if (!r.execution.snapshots.empty()) {
      const auto& last = r.execution.snapshots.back().X_WO;
      world[*in_world].X_WO = last.at(0);
      for (std::size_t j = 0; j < other_index.size() && j + 1 < last.size(); ++j)
        world[other_index[j]].X_WO = last[j + 1];
    }
    picked += r.status == PickStatus::Succeeded;
    entry.update(pickJson(r, X_WO, X_WO_world, model));
    picks.push_back(entry);
  }
  report["picks"] = picks;
  report["picked"] = picked;
  return report;
}

}  // namespace tipgrasp::apps
