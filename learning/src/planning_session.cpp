#include "tipgrasp/learning/planning_session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::learning {

double experienceQualityFloor(const std::vector<Experience>& experiences) {
  std::map<std::string, std::vector<double>> by_object;
  for (const auto& e : experiences) by_object[e.object].push_back(e.q1);
  double floor = std::numeric_limits<double>::infinity();
  for (auto& [name, v] : by_object) {
    std::sort(v.begin(), v.end());
    floor = std::min(floor, v[static_cast<std::size_t>(0.05 * static_cast<double>(v.size() - 1))]);
  }
  return std::isfinite(floor) ? floor : 0.0;
}

std::vector<Experience> strongestExperiences(const std::vector<Experience>& experiences, double share) {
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
  std::vector<Experience> out;
  for (std::size_t i = 0; i < experiences.size(); ++i)
    if (keep[i]) out.push_back(experiences[i]);
  return out;
}

double defaultAlpha(const std::string& kind) {
  return kind == "kdtree" ? 3.0 : 0.5;
}

PlanningSession::PlanningSession(const kinematics::HandModel& hand, const std::filesystem::path& cache_dir,
                                 const HeuristicChoice& choice)
    : hand_(hand), checker_(hand_), cache_dir_(cache_dir) {
  heuristic_params_ = Json{{"kind", choice.kind}};
  if (choice.kind == "kdtree") {
    heuristic_ = KdTreeHeuristic::loadOrBuild(hand_, checker_, choice.kdtree, cache_dir_);
    heuristic_params_["params"] = toJson(choice.kdtree);
  } else if (choice.kind == "forest" || choice.kind == "rstar") {
    if (choice.memory.empty())
      throw InvalidArgument(
          describeMismatch("--heuristic " + choice.kind, "a --memory DB to load it from", "none"));
    if (!std::filesystem::exists(choice.memory))
      throw FileError(describeMismatch("--memory", "an existing memory (made by tipgrasp evolve)",
                                       "'" + choice.memory.string() + "', which does not exist"));
    const auto memory = Memory::open(choice.memory, hand_);
    auto load = [&](const std::string& kind) {
      const auto m = memory->model(kind);
      if (!m)
        throw FileError(
            describeMismatch("memory " + choice.memory.string(), "a trained '" + kind + "' model",
                             "none; " + std::string(kind == "rstar" ? "run tipgrasp evolve with --train-rstar"
                                                                    : "run tipgrasp evolve first")));
      heuristic_params_[kind + "_generation"] = m->first;
      return ForestHeuristic::deserialize(hand_, m->second);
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
                                 std::shared_ptr<const ForestHeuristic> r,
                                 std::shared_ptr<const ForestHeuristic> rstar, double rstar_min_q1)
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
  if (rstar_) rstar_planner_ = std::make_unique<RStarPlanner>(hand_, checker_, rstar_, r_);
}

RStarPlannerOptions PlanningSession::rstarOptions(const grasping::PlannerOptions& options) const {
  if (!rstar_)
    throw InvalidArgument(describeMismatch("PlanningSession::rstarOptions", "a session with R*",
                                           "a '" + heuristic_->name() + "' session"));
  return rstarPlannerOptions(options, rstar_->coverageThreshold(), rstar_min_q1_);
}

SessionPlan PlanningSession::plan(const grasping::ObjectModel& object, const grasping::Hfts& hfts,
                                  const grasping::PlannerOptions& options, Rng& rng,
                                  grasping::RestartMemory* memory, bool use_coverage) const {
  if (!rstar_planner_) {
    SessionPlan out;
    out.result = planner_->plan(object, hfts, options, rng, memory);
    return out;
  }
  return rstar_planner_->plan(object, hfts, rstarOptions(options), rng,
                              use_coverage ? &rstar_coverage_ : nullptr, memory);
}

grasping::Hfts PlanningSession::hfts(const grasping::ObjectModel& object) const {
  return grasping::Hfts::loadOrBuild(object, {}, cache_dir_);
}

}  // namespace tipgrasp::learning
