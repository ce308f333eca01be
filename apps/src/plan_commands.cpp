#include "tipgrasp/apps/plan_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>

#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/object_catalog.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"
#include "tipgrasp/grasping/scene_export.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace tipgrasp::apps {

std::filesystem::path catalogPath() {
  return dataDirectory() / "objects" / "catalog.json";
}

grasping::ObjectModel loadObjectArgument(const std::string& object, const std::optional<std::string>& unit,
                                         const std::filesystem::path& cache_dir) {
  grasping::ObjectModelOptions o;
  o.obb_tree_cache_dir = cache_dir;
  const auto catalog = grasping::ObjectCatalog::load(catalogPath());
  if (catalog.contains(object)) {
    const auto& e = catalog.find(object);
    if (unit && grasping::unitScale(*unit) != e.unit_scale)
      throw InvalidArgument(describeMismatch("--unit " + *unit + " for catalog object '" + object + "'",
                                             "the catalog's own unit, or no --unit", "a different unit"));
    return catalog.loadObject(object, o);
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(object, ec)) {
    std::string names;
    for (const auto& e : catalog.entries()) names += (names.empty() ? "" : ", ") + e.name;
    throw InvalidArgument(describeMismatch(
        "--object", "a catalog name (" + names + ") or a mesh file (PLY, STL, OBJ)", "'" + object + "'"));
  }
  o.unit_scale = grasping::unitScale(unit.value_or("m"));
  return grasping::ObjectModel::fromFile(std::filesystem::path(object).stem().string(), object, o);
}

namespace {

// R*'s own attempt when the plan fell back after it (null otherwise).
Json rstarAttemptJson(const learning::PlanningSession& session, const learning::SessionPlan& plan) {
  if (!plan.fellBack() || !plan.rstar_attempt) return nullptr;
  const auto& a = *plan.rstar_attempt;
  const auto* rstar = dynamic_cast<const learning::ForestHeuristic*>(&session.heuristic());
  return Json{{"time_s", a.time_s},
              {"score", a.score},
              {"coverage_threshold", rstar ? Json(rstar->coverageThreshold()) : Json(nullptr)},
              {"restarts", a.stats.restarts},
              {"restarts_below_coverage", a.stats.restarts_below_min_gamma},
              {"heuristic_evaluations", a.stats.heuristic_evaluations},
              {"heuristic_time_s", a.stats.heuristic_time_s},
              {"post_optimization_time_s", a.stats.post_optimization_time_s},
              {"validation_time_s", a.stats.validation_time_s},
              {"validation_failures", a.stats.validation_failures}};
}

}  // namespace

Json planReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                const learning::SessionPlan& plan, const grasping::PlannerOptions& options,
                std::uint64_t seed) {
  const auto& r = plan.result;
  auto contacts = [](const std::vector<Contact>& cs) {
    Json a = Json::array();
    for (const auto& c : cs) a.push_back(toJson(c));
    return a;
  };
  Json failures = Json::object();
  for (int k = 1; k < static_cast<int>(r.stats.validation_failures.size()); ++k)
    failures[grasping::toString(static_cast<grasping::ValidationFailure>(k))] =
        r.stats.validation_failures[k];
  Json out{{"status", grasping::toString(r.status)},
           {"hand", session.hand().name()},
           {"object", object.name()},
           {"frame", "object (mesh file coordinates, metres)"},
           {"contacts", contacts(r.contacts)},
           {"q", r.found() ? toJson(r.q) : Json::array()},
           {"X_OH", r.found() ? toJson(r.X_OH) : Json::array()},
           {"fingertips_achieved", contacts(r.fingertips_achieved)},
           {"achieved_contacts", contacts(r.achieved_contacts)},
           {"com", toJson(object.centerOfMass())},
           {"q1", r.q1},
           {"epsilon_cm", 100 * r.epsilon},
           {"epsilon_fit_cm", 100 * r.epsilon_fit},
           {"epsilon_heuristic_cm", 100 * r.epsilon_heuristic},
           {"time_s", r.time_s},
           {"params",
            {{"seed", seed},
             {"heuristic", session.heuristic().name()},
             {"heuristic_params", session.heuristicParams()},
             {"fell_back_to_r", plan.fellBack()},
             {"fallback_reason", learning::toString(plan.fallback)},
             {"rstar_attempt", rstarAttemptJson(session, plan)},
             {"hfts", grasping::toJson(grasping::HftsOptions{})},
             {"planner", grasping::toJson(options)},
             {"torque_scale_used", options.torque_scale_from_object ? 1.0 / object.maxRadius()
                                                                    : options.search.quality.torque_scale}}},
           {"stats",
            {{"restarts", r.stats.restarts},
             {"q1_evaluations", r.stats.q1_evaluations},
             {"q1_pruned", r.stats.q1_pruned},
             {"q1_bound_rays", r.stats.q1_bound_rays},
             {"restarts_below_min_gamma", r.stats.restarts_below_min_gamma},
             {"q1_time_s", r.stats.q1_time_s},
             {"heuristic_time_s", r.stats.heuristic_time_s},
             {"post_optimization_time_s", r.stats.post_optimization_time_s},
             {"validation_time_s", r.stats.validation_time_s},
             {"heuristic_evaluations", r.stats.heuristic_evaluations},
             {"screened", r.stats.screened},
             {"screen_time_s", r.stats.screen_time_s},
             {"refinements", r.stats.refinements},
             {"code_matches", r.stats.code_matches},
             {"modeled_time_s", grasping::modeledCost(r.stats)},
             {"validation_failures", failures},
             {"penetrating_links", r.stats.penetrating_links},
             {"scene_colliding_links", r.stats.scene_colliding_links}}}};
  if (options.scene.arm) {
    Json arm = Json::object(), motion = Json::object();
    for (int k = 1; k < grasping::kNumArmCheckFailures; ++k)
      arm[grasping::toString(static_cast<grasping::ArmCheckFailure>(k))] = r.stats.arm_failures[k];
    for (int k = 1; k < grasping::kNumMotionStatuses; ++k)
      motion[grasping::toString(static_cast<grasping::MotionStatus>(k))] = r.stats.motion_failures[k];
    out["stats"]["arm_failures"] = arm;
    out["stats"]["screen_arm_rejections"] = r.stats.screen_arm_rejections;
    out["stats"]["arm_time_s"] = r.stats.arm_time_s;
    if (options.scene.motion) {
      out["stats"]["motion_failures"] = motion;
      out["stats"]["motion_time_s"] = r.stats.motion_time_s;
    }
  }
  return out;
}

Json manyGraspsReport(const learning::PlanningSession& session, const grasping::ObjectModel& object,
                      const learning::ManyGrasps& many, const learning::ManyGraspsOptions& o,
                      const grasping::PlannerOptions& options, std::uint64_t seed) {
  Json grasps = Json::array();
  for (const auto& g : many.grasps) {
    Json one = planReport(session, object, g.plan, options, g.seed);
    one["seed"] = g.seed;
    one["objective"] = g.objective;
    grasps.push_back(std::move(one));
  }
  return Json{{"status", learning::toString(many.status)},
              {"hand", session.hand().name()},
              {"object", object.name()},
              {"requested", o.grasps},
              {"grasps", std::move(grasps)},
              {"plans", many.plans},
              {"not_found", many.not_found},
              {"duplicates", many.duplicates},
              {"contact_tolerance_m", o.contact_tolerance},
              {"time_limit_reached", many.time_limit_reached},
              {"time_s", many.time_s},
              {"threads", many.threads},
              {"seed", seed}};
}

learning::Experience experienceOf(const grasping::ObjectModel& object, const grasping::PlanResult& plan,
                                  int generation) {
  if (!plan.found() || plan.contacts.empty())
    throw InvalidArgument(
        describeMismatch("an experience of '" + object.name() + "'", "a found grasp",
                         std::string("a plan with status ") + grasping::toString(plan.status)));
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : plan.contacts) centroid += c.p / static_cast<double>(plan.contacts.size());
  learning::Experience e;
  e.object = object.name();
  e.q = plan.q;
  e.centroid_distance = (centroid - object.centerOfMass()).norm();
  e.q1 = plan.q1;
  e.epsilon = plan.epsilon;
  e.generation = generation;
  e.contacts = plan.contacts;
  return e;
}

namespace {

std::unique_ptr<learning::Memory> openForRecording(const std::filesystem::path& memory_file,
                                                   const kinematics::HandModel& hand) {
  if (memory_file.empty())
    throw InvalidArgument(describeMismatch("plan --record", "a memory database (--memory)", "none"));
  return learning::Memory::open(memory_file, hand);
}

}  // namespace

std::int64_t recordExperience(const std::filesystem::path& memory_file, const kinematics::HandModel& hand,
                              const grasping::ObjectModel& object, const grasping::PlanResult& plan,
                              const std::string& outcome) {
  auto e = experienceOf(object, plan, 0);  // refuses a plan without a grasp before the memory is made
  const auto memory = openForRecording(memory_file, hand);
  e.generation = memory->latestGeneration().value_or(0);
  e.outcome = outcome;
  return memory->addExperience(e);
}

Json recordGrasps(const std::filesystem::path& memory_file, const kinematics::HandModel& hand,
                  const grasping::ObjectModel& object, const learning::ManyGrasps& grasps) {
  Json ids = Json::array();
  if (grasps.grasps.empty()) return ids;
  const auto memory = openForRecording(memory_file, hand);
  const int generation = memory->latestGeneration().value_or(0);
  for (const auto& g : grasps.grasps)
    ids.push_back(memory->addExperience(experienceOf(object, g.plan.result, generation)));
  return ids;
}

namespace {

struct MeanStd {
  double mean = 0, std = 0;
};
MeanStd meanStd(const std::vector<double>& x) {
  MeanStd m;
  if (x.empty()) return m;
  for (double v : x) m.mean += v;
  m.mean /= double(x.size());
  for (double v : x) m.std += (v - m.mean) * (v - m.mean);
  m.std = x.size() > 1 ? std::sqrt(m.std / double(x.size() - 1)) : 0.0;
  return m;
}

std::string pm(const MeanStd& m, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f +- %.*f", digits, m.mean, digits, m.std);
  return buf;
}

}  // namespace

Json runDemo(const learning::PlanningSession& session, const DemoOptions& o, std::ostream& table) {
  if (o.grasps_per_object < 1)
    throw InvalidArgument(
        describeMismatch("demo --grasps", "at least 1", std::to_string(o.grasps_per_object)));
  Json rows = Json::array();
  table << "Fig. 9-style table: " << o.grasps_per_object << " grasps per object, hand "
        << session.hand().name() << ", heuristic " << session.heuristic().name() << ", alpha "
        << o.planner.search.alpha << ", time limit " << o.planner.termination.time_limit << " s, seed "
        << o.seed << "\n"
        << "Q = Q1 at the achieved contacts: mu " << o.planner.validation.quality.friction_coefficient << ", "
        << o.planner.validation.quality.cone_edges << " pyramid edges ("
        << (o.planner.validation.quality.normalize_edges ? "unit length" : "unit normal component")
        << "), torque scale 1/r_max of each object; Err = epsilon, the stacked fingertip offset\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%-10s %-18s %-18s %-18s %s\n", "Object", "Err(cm)", "Q", "Time(s)",
                "Success");
  table << line;
  for (const auto& name : o.objects) {
    const auto object = loadObjectArgument(name, std::nullopt);
    const auto hfts = session.hfts(object);
    Rng rng(o.seed);
    std::vector<double> err, q, time;
    int found = 0;
    std::filesystem::path scene;
    for (int i = 0; i < o.grasps_per_object; ++i) {
      const auto r = session.plan(object, hfts, o.planner, rng).result;
      time.push_back(r.time_s);
      if (!r.found()) continue;
      ++found;
      err.push_back(100 * r.epsilon);
      q.push_back(r.q1);
      if (scene.empty()) {
        scene = o.out_dir / (name + "_grasp.ply");
        grasping::writeGraspScenePly(scene, object, session.hand(), r.q, r.X_OH, r.contacts);
      }
    }
    const auto e = meanStd(err), qq = meanStd(q), t = meanStd(time);
    std::snprintf(line, sizeof(line), "%-10s %-18s %-18s %-18s %d/%d\n", name.c_str(), pm(e, 3).c_str(),
                  pm(qq, 3).c_str(), pm(t, 3).c_str(), found, o.grasps_per_object);
    table << line;
    rows.push_back({{"object", name},
                    {"grasps", o.grasps_per_object},
                    {"found", found},
                    {"success_rate", double(found) / o.grasps_per_object},
                    {"epsilon_cm", {{"mean", e.mean}, {"std", e.std}}},
                    {"q1", {{"mean", qq.mean}, {"std", qq.std}}},
                    {"time_s", {{"mean", t.mean}, {"std", t.std}}},
                    {"scene_file", scene.string()}});
  }
  Json out{{"hand", session.hand().name()},
           {"heuristic", session.heuristic().name()},
           {"seed", o.seed},
           {"planner", grasping::toJson(o.planner)},
           {"objects", rows}};
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  std::ofstream(o.out_dir / "demo.json") << formatJson(out) << "\n";
  table << "Scenes and demo.json in " << o.out_dir.string()
        << " (PLY: object grey, hand blue, contacts red)\n";
  return out;
}

}  // namespace tipgrasp::apps
