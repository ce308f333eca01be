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

double experienceQualityFloor(const std::vector<learning::Experience>& experiences) {
  std::map<std::string, std::vector<double>> by_object;
  for (const auto& e : experiences) by_object[e.object].push_back(e.q1);
  double floor = std::numeric_limits<double>::infinity();
  for (auto& [name, v] : by_object) {
    std::sort(v.begin(), v.end());
    floor = std::min(floor, v[static_cast<std::size_t>(0.05 * static_cast<double>(v.size() - 1))]);
  }
  return std::isfinite(floor) ? floor : 0.0;
}

std::vector<learning::Experience> strongestExperiences(const std::vector<learning::Experience>& experiences,
                                                       double share) {
  if (!(share > 0.0 && share <= 1.0))
    throw InvalidArgument(
        describeMismatch("strongestExperiences share", "a share in (0, 1]", std::to_string(share)));
  std::map<std::string, std::vector<std::size_t>> by_object;
  for (std::size_t i = 0; i < experiences.size(); ++i) by_object[experiences[i].object].push_back(i);
  std::vector<bool> keep(experiences.size(), false);
  for (auto& [name, idx] : by_object) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return experiences[a].q1 > experiences[b].q1; });
    const auto k = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil(share * static_cast<double>(idx.size()))));
    for (std::size_t j = 0; j < k; ++j) keep[idx[j]] = true;  // k <= idx.size() as share <= 1
  }
  std::vector<learning::Experience> out;
  for (std::size_t i = 0; i < experiences.size(); ++i)
    if (keep[i]) out.push_back(experiences[i]);
  return out;
}

double defaultAlpha(const std::string& kind) {
  return kind == "kdtree" ? 3.0 : 0.5;
}

PlanningSession::PlanningSession(const std::string& hand, const std::filesystem::path& cache_dir,
                                 const HeuristicChoice& choice)
    : hand_(loadHand(hand)), checker_(hand_), cache_dir_(cache_dir) {
  heuristic_params_ = Json{{"kind", choice.kind}};
  if (choice.kind == "kdtree") {
    heuristic_ = learning::KdTreeHeuristic::loadOrBuild(hand_, checker_, choice.kdtree, cache_dir_);
    heuristic_params_["params"] = learning::toJson(choice.kdtree);
  } else if (choice.kind == "forest" || choice.kind == "rstar") {
    if (choice.memory.empty())
      throw InvalidArgument(
          describeMismatch("--heuristic " + choice.kind, "a --memory DB to load it from", "none"));
    if (!std::filesystem::exists(choice.memory))
      throw FileError(describeMismatch("--memory", "an existing memory (made by tipgrasp evolve)",
                                       "'" + choice.memory.string() + "', which does not exist"));
    const auto memory = learning::Memory::open(choice.memory, hand_);
    auto load = [&](const std::string& kind) {
      const auto m = memory->model(kind);
      if (!m)
        throw FileError(
            describeMismatch("memory " + choice.memory.string(), "a trained '" + kind + "' model",
                             "none; " + std::string(kind == "rstar" ? "run tipgrasp evolve with --train-rstar"
                                                                    : "run tipgrasp evolve first")));
      heuristic_params_[kind + "_generation"] = m->first;
      return learning::ForestHeuristic::deserialize(hand_, m->second);
    };
    heuristic_params_["memory"] = choice.memory.string();
    r_ = load("forest");
    if (choice.kind == "rstar") {
      rstar_ = load("rstar");
      rstar_min_q1_ = experienceQualityFloor(memory->allExperiences());
      heuristic_params_["rstar_min_q1"] = rstar_min_q1_;
    }
  } else {
    throw InvalidArgument(
        describeMismatch("--heuristic", "kdtree, forest or rstar", "'" + choice.kind + "'"));
  }
  makePlanners();
}

PlanningSession::PlanningSession(const kinematics::HandModel& hand, const std::filesystem::path& cache_dir,
                                 std::shared_ptr<const learning::ForestHeuristic> r,
                                 std::shared_ptr<const learning::ForestHeuristic> rstar, double rstar_min_q1)
    : hand_(hand),
      checker_(hand_),
      cache_dir_(cache_dir),
      r_(std::move(r)),
      rstar_(std::move(rstar)),
      rstar_min_q1_(rstar_min_q1) {
  heuristic_params_ = Json{{"kind", rstar_ ? "rstar" : "forest"}};
  makePlanners();
}

void PlanningSession::makePlanners() {
  if (r_) heuristic_ = rstar_ ? std::static_pointer_cast<const grasping::ReachabilityHeuristic>(rstar_) : r_;
  planner_ = std::make_unique<grasping::GraspPlanner>(hand_, checker_, *heuristic_);
  if (rstar_) rstar_planner_ = std::make_unique<learning::RStarPlanner>(hand_, checker_, rstar_, r_);
}

SessionPlan PlanningSession::plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                  const grasping::PlannerOptions& options, Rng& rng,
                                  grasping::RestartMemory* memory) const {
  SessionPlan out;
  if (!rstar_planner_) {
    out.result = planner_->plan(object, hfts, options, rng, memory);
    return out;
  }
  learning::RStarPlannerOptions o;
  o.min_q1 = rstar_min_q1_;
  o.rstar = options;
  o.fallback = options;
  auto r = rstar_planner_->plan(object, hfts, o, rng, &rstar_coverage_, memory);
  out.result = std::move(r.result);
  out.fell_back = r.fell_back;
  out.fallback_reason = r.fallback_reason;
  if (r.fell_back) {
    out.rstar_attempt_stats = r.rstar_stats;
    out.rstar_attempt = Json{{"time_s", r.rstar_time_s},
                             {"score", r.rstar_score},
                             {"coverage_threshold", rstar_->coverageThreshold()},
                             {"restarts", r.rstar_stats.restarts},
                             {"restarts_below_coverage", r.rstar_stats.restarts_below_min_gamma},
                             {"heuristic_evaluations", r.rstar_stats.heuristic_evaluations},
                             {"heuristic_time_s", r.rstar_stats.heuristic_time_s},
                             {"post_optimization_time_s", r.rstar_stats.post_optimization_time_s},
                             {"validation_time_s", r.rstar_stats.validation_time_s},
                             {"validation_failures", r.rstar_stats.validation_failures}};
  }
  return out;
}

grasping::Hfts PlanningSession::hfts(const grasping::ObjectModel& object) const {
  return grasping::Hfts::loadOrBuild(object, {}, cache_dir_);
}

std::filesystem::path catalogPath() {
  return dataDirectory() / "objects" / "catalog.json";
}

grasping::ObjectModel loadObjectArgument(const std::string& object, const std::optional<std::string>& unit) {
  const auto catalog = grasping::ObjectCatalog::load(catalogPath());
  if (catalog.contains(object)) {
    const auto& e = catalog.find(object);
    if (unit && grasping::unitScale(*unit) != e.unit_scale)
      throw InvalidArgument(describeMismatch("--unit " + *unit + " for catalog object '" + object + "'",
                                             "the catalog's own unit, or no --unit", "a different unit"));
    return catalog.loadObject(object);
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(object, ec)) {
    std::string names;
    for (const auto& e : catalog.entries()) names += (names.empty() ? "" : ", ") + e.name;
    throw InvalidArgument(describeMismatch(
        "--object", "a catalog name (" + names + ") or a mesh file (PLY, STL, OBJ)", "'" + object + "'"));
  }
  grasping::ObjectModelOptions o;
  o.unit_scale = grasping::unitScale(unit.value_or("m"));
  return grasping::ObjectModel::fromFile(std::filesystem::path(object).stem().string(), object, o);
}

Json planReport(const PlanningSession& session, const grasping::ObjectModel& object, const SessionPlan& plan,
                const grasping::PlannerOptions& options, std::uint64_t seed) {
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
             {"fell_back_to_r", plan.fell_back},
             {"fallback_reason", plan.fallback_reason},
             {"rstar_attempt", plan.rstar_attempt},
             {"hfts", grasping::toJson(grasping::HftsOptions{})},
             {"planner", grasping::toJson(options)},
             {"torque_scale_used", options.torque_scale_from_object ? 1.0 / object.maxRadius()
                                                                    : options.search_quality.torque_scale}}},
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
  return out;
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

std::int64_t recordExperience(const std::filesystem::path& memory_file, const kinematics::HandModel& hand,
                              const grasping::ObjectModel& object, const grasping::PlanResult& plan) {
  if (memory_file.empty())
    throw InvalidArgument(describeMismatch("plan --record", "a memory database (--memory)", "none"));
  auto e = experienceOf(object, plan, 0);
  const auto memory = learning::Memory::open(memory_file, hand);
  e.generation = memory->latestGeneration().value_or(0);
  return memory->addExperience(e);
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

Json runDemo(const PlanningSession& session, const DemoOptions& o, std::ostream& table) {
  if (o.grasps_per_object < 1)
    throw InvalidArgument(
        describeMismatch("demo --grasps", "at least 1", std::to_string(o.grasps_per_object)));
  Json rows = Json::array();
  table << "Fig. 9-style table: " << o.grasps_per_object << " grasps per object, hand "
        << session.hand().name() << ", heuristic " << session.heuristic().name() << ", alpha "
        << o.planner.alpha << ", time limit " << o.planner.time_limit << " s, seed " << o.seed << "\n"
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
