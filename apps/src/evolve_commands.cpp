#include "tipgrasp/apps/evolve_commands.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include "detail/evolve_format.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"
#include "tipgrasp/grasping/restart_memory.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace tipgrasp::apps {
namespace {

using detail::extraMean;
using detail::fmt;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::uint64_t mixSeed(std::uint64_t seed, const std::string& tag, int a, int b = 0) {
  std::uint64_t h = fnv1a(&seed, sizeof(seed));
  h = fnv1a(tag.data(), tag.size(), h);
  h = fnv1a(&a, sizeof(a), h);
  return fnv1a(&b, sizeof(b), h);
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return {std::nan(""), std::nan("")};
  for (double x : v) s.mean += x / static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// Objects and their HFTS (from the on-disk HFTS cache), loaded once per run and shared by every session.
class ObjectCache {
 public:
  explicit ObjectCache(std::filesystem::path hfts_cache) : hfts_cache_(std::move(hfts_cache)) {}
  const std::pair<grasping::ObjectModel, grasping::Hfts>& get(const std::string& name) {
    auto it = cache_.find(name);
    if (it == cache_.end()) {
      auto obj = loadObjectArgument(name, std::nullopt);
      auto h = grasping::Hfts::loadOrBuild(obj, {}, hfts_cache_);
      it = cache_.emplace(name, std::make_pair(std::move(obj), std::move(h))).first;
    }
    return it->second;
  }

 private:
  std::filesystem::path hfts_cache_;
  std::map<std::string, std::pair<grasping::ObjectModel, grasping::Hfts>> cache_;
};

// Per plan, in EvaluationRecord::extra["per_plan"] and the R vs R* table: searches (restarts), failed
// validations, ms in the search's Q1, the heuristic, the pad-normal screen, the post-optimization and the
// validation (the rest of a plan's time is the search's own bookkeeping), the counts of the steps that
// grasping::modeledCost weighs, and that modeled cost in ms.
constexpr const char* kPerPlan[] = {"searches",       "failed_validations",
                                    "q1_ms",          "heuristic_ms",
                                    "screen_ms",      "post_optimization_ms",
                                    "validation_ms",  "heuristic_evaluations",
                                    "q1_evaluations", "q1_pruned",
                                    "screened",       "refinements",
                                    "code_matches",   "modeled_ms"};

std::array<double, std::size(kPerPlan)> perPlan(const grasping::PlanStatistics& s) {
  long failed = 0;
  for (const int n : s.validation_failures) failed += n;
  const auto d = [](auto x) { return static_cast<double>(x); };
  return {d(s.restarts),
          d(failed),
          1e3 * s.q1_time_s,
          1e3 * s.heuristic_time_s,
          1e3 * s.screen_time_s,
          1e3 * s.post_optimization_time_s,
          1e3 * s.validation_time_s,
          d(s.heuristic_evaluations),
          d(s.q1_evaluations),
          d(s.q1_pruned),
          d(s.screened),
          d(s.refinements),
          d(s.code_matches),
          1e3 * grasping::modeledCost(s)};
}

learning::EvaluationRecord evaluate(const learning::PlanningSession& session, ObjectCache& objects,
                                    const std::string& name, int generation, const std::string& heuristic,
                                    int grasps, const grasping::PlannerOptions& planner, std::uint64_t seed,
                                    grasping::RestartMemory* restart_memory = nullptr) {
  const auto& [object, hfts] = objects.get(name);
  Rng rng(mixSeed(seed, "eval/" + heuristic + "/" + name, generation));
  std::vector<double> eps, eps_fit, eps_final, q1, time;
  int found = 0, fell_back = 0;
  std::map<std::string, int> fallback_reasons;
  for (const auto reason : learning::kFallbackReasons) fallback_reasons[learning::toString(reason)] = 0;
  // Where the plans' time went, summed over R*'s attempt and its fallback (kPerPlan order).
  std::array<double, std::size(kPerPlan)> per_plan{};
  const auto add = [&](const grasping::PlanStatistics& s) {
    const auto v = perPlan(s);
    for (std::size_t k = 0; k < per_plan.size(); ++k) per_plan[k] += v[k] / std::max(1, grasps);
  };
  for (int i = 0; i < grasps; ++i) {
    const auto p = session.plan(object, hfts, planner, rng, restart_memory);
    add(p.result.stats);
    if (p.fellBack() && p.rstar_attempt) add(p.rstar_attempt->stats);  // R*'s attempt before its fallback
    time.push_back(p.result.time_s);
    fell_back += p.fellBack();
    if (p.fellBack()) ++fallback_reasons[learning::toString(p.fallback)];
    if (!p.result.found()) continue;
    ++found;
    eps.push_back(100 * p.result.epsilon_heuristic);
    eps_fit.push_back(100 * p.result.epsilon_fit);
    eps_final.push_back(100 * p.result.epsilon);
    q1.push_back(p.result.q1);
  }
  learning::EvaluationRecord e;
  e.generation = generation;
  e.object = name;
  e.heuristic = heuristic;
  e.grasps = grasps;
  e.success_rate = static_cast<double>(found) / std::max(1, grasps);
  const auto se = stats(eps), sq = stats(q1), st = stats(time), sf = stats(eps_fit), sl = stats(eps_final);
  e.mean_epsilon_cm = se.mean;
  e.std_epsilon_cm = se.std;
  e.mean_q1 = sq.mean;
  e.std_q1 = sq.std;
  e.mean_time_s = st.mean;
  e.std_time_s = st.std;
  e.extra =
      Json{{"epsilon_fit_cm", {{"mean", sf.mean}, {"std", sf.std}}},
           {"epsilon_final_cm", {{"mean", sl.mean}, {"std", sl.std}}},
           {"fell_back_to_r", fell_back},
           {"fallback_reasons", fallback_reasons},
           {"alpha", planner.search.alpha},
           {"restart_memory_probability", restart_memory ? planner.search.restart_memory_probability : 0.0},
           {"time_limit_s", planner.termination.time_limit}};
  for (std::size_t k = 0; k < per_plan.size(); ++k) e.extra["per_plan"][kPerPlan[k]] = per_plan[k];
  return e;
}

bool hasEvaluation(const std::vector<learning::EvaluationRecord>& all, int g, const std::string& object,
                   const std::string& heuristic) {
  for (const auto& e : all)
    if (e.generation == g && e.object == object && e.heuristic == heuristic) return true;
  return false;
}

// After the last generation (Sec. III-D, Fig. 9): R* trained on M*_E (every experience), then R and R* on
// every evaluation object; with EvolveOptions::rstar_adapt_experiences, R* then learns the objects it has
// too few experiences of (planned with R, stored) and is measured again.
class RStarTable {
 public:
  RStarTable(const EvolveOptions& o, const kinematics::HandModel& hand, const std::string& cache,
             ObjectCache& objects, learning::Memory& memory, std::ostream& progress)
      : o_(o),
        hand_(hand),
        cache_(cache),
        objects_(objects),
        memory_(memory),
        progress_(progress),
        g_(*memory.latestGeneration()),
        rf_(learning::ForestHeuristic::deserialize(hand, memory.model("forest")->second)),
        with_r_(hand, cache, rf_) {}

  Json run(const std::vector<learning::Experience>& stars) {
    std::filesystem::create_directories(o_.out_dir);
    openCsvs();
    auto with_rstar = train(stars, "rstar");
    for (const auto& n : o_.eval_objects) {
      row(n, "R", "table_r", with_r_);
      row(n, "R*", "table_rstar", *with_rstar);
    }
    if (o_.rstar_adapt_experiences <= 0) return table_;
    if (adapt(stars) > 0) with_rstar = train(memory_.allExperiences(), "rstar/adapted");
    for (const auto& n : o_.eval_objects) row(n, "R* adapted", "table_rstar_adapted", *with_rstar);
    return table_;
  }

 private:
  void openCsvs() {
    candidates_csv_.open(o_.out_dir / "rstar_candidates.csv");
    candidates_csv_ << "model,candidate,coverage_threshold,practice_cost,kept";
    for (const auto& n : o_.eval_objects) candidates_csv_ << ",practice_" << n;  // R*/R per object
    candidates_csv_ << "\n";
    csv_.open(o_.out_dir / "rstar_table.csv");
    csv_ << "object,heuristic,grasps,success_rate,err_cm_mean,err_cm_std,err_fit_cm_mean,q1_mean,q1_std,"
            "time_s_mean,time_s_std,fell_back";
    for (const auto reason : learning::kFallbackReasons) csv_ << ",fell_back_" << learning::toString(reason);
    for (const char* k : kPerPlan) csv_ << "," << k << "_mean";
    csv_ << ",restart_memory\n";
  }

  // The mean modeled time of `s`'s practice plans on object `n` (their own RNG streams, the same for every
  // candidate and for R), ms.
  double practice(const learning::PlanningSession& s, const std::string& n) {
    return evaluate(s, objects_, n, g_, "practice", o_.rstar_practice_plans, o_.planner, o_.seed)
        .extra["per_plan"]["modeled_ms"]
        .get<double>();
  }

  // R* trained rstar_candidates times (candidate 0 with the seed a single model has); the one whose
  // practice plans took least modeled time relative to R's is stored and planned with (R for its fallback,
  // at the experiences' Q1 floor).
  std::unique_ptr<learning::PlanningSession> train(const std::vector<learning::Experience>& all,
                                                   const std::string& tag) {
    const auto experiences = learning::strongestExperiences(all, o_.rstar_strongest_share);
    const double floor = learning::experienceQualityFloor(all);
    std::vector<std::shared_ptr<const learning::ForestHeuristic>> models;
    std::vector<double> costs;
    std::vector<std::vector<double>> ratios;  // per candidate, per evaluation object
    for (int k = 0; k < o_.rstar_candidates; ++k) {
      Rng rng(mixSeed(o_.seed, k == 0 ? tag : tag + "/candidate" + std::to_string(k), g_));
      models.push_back(learning::ForestHeuristic::trainRStar(hand_, experiences, o_.forest, rng));
      if (o_.rstar_candidates == 1) break;
      const learning::PlanningSession s(hand_, cache_, rf_, models.back(), floor);
      double cost = 0.0;
      ratios.emplace_back();
      for (const auto& n : o_.eval_objects) {
        if (!r_practice_ms_.count(n)) r_practice_ms_[n] = practice(with_r_, n);
        ratios.back().push_back(practice(s, n) / std::max(r_practice_ms_[n], 1e-9));
        cost += ratios.back().back();
      }
      costs.push_back(cost);
      progress_ << "R* (" << tag << ") candidate " << k << ": practice R*/R summed over "
                << o_.eval_objects.size() << " objects " << fmt(cost) << std::endl;
    }
    const auto kept =
        costs.empty()
            ? 0
            : static_cast<std::size_t>(std::min_element(costs.begin(), costs.end()) - costs.begin());
    for (std::size_t k = 0; k < models.size(); ++k) {
      candidates_csv_ << tag << "," << k << "," << fmt(models[k]->coverageThreshold()) << ","
                      << (costs.empty() ? std::string("") : fmt(costs[k])) << "," << (k == kept);
      for (std::size_t i = 0; i < o_.eval_objects.size(); ++i)
        candidates_csv_ << "," << (ratios.empty() ? std::string("") : fmt(ratios[k][i]));
      candidates_csv_ << "\n";
    }
    candidates_csv_.flush();
    memory_.putModel("rstar", g_, models[kept]->serialize());
    progress_ << "R*: trained on " << experiences.size() << " of |M*_E| = " << all.size() << " experiences"
              << (models.size() > 1
                      ? ", kept candidate " + std::to_string(kept) + " of " + std::to_string(models.size())
                      : std::string())
              << std::endl;
    return std::make_unique<learning::PlanningSession>(hand_, cache_, rf_, models[kept], floor);
  }

  // One row of the table: `s` on object `n`, evaluated and stored as `heuristic`, printed as `label`.
  void row(const std::string& n, const std::string& label, const std::string& heuristic,
           const learning::PlanningSession& s) {
    auto table_planner = o_.planner;
    table_planner.search.restart_memory_probability = o_.table_restart_memory;
    grasping::RestartMemory restarts;  // this row's plans only
    const auto e = evaluate(s, objects_, n, g_, heuristic, o_.table_grasps, table_planner, o_.seed,
                            o_.table_restart_memory > 0 ? &restarts : nullptr);
    memory_.addEvaluation(e);
    csv_ << n << "," << label << "," << e.grasps << "," << fmt(e.success_rate) << ","
         << fmt(e.mean_epsilon_cm) << "," << fmt(e.std_epsilon_cm) << ","
         << fmt(extraMean(e.extra, "epsilon_fit_cm")) << "," << fmt(e.mean_q1) << "," << fmt(e.std_q1) << ","
         << fmt(e.mean_time_s) << "," << fmt(e.std_time_s) << "," << e.extra["fell_back_to_r"].get<int>();
    for (const auto reason : learning::kFallbackReasons)
      csv_ << "," << e.extra["fallback_reasons"][learning::toString(reason)].get<int>();
    for (const char* k : kPerPlan) csv_ << "," << fmt(e.extra["per_plan"][k].get<double>());
    csv_ << "," << fmt(o_.table_restart_memory) << "\n";
    progress_ << "[table] " << n << " " << label << ": err " << fmt(e.mean_epsilon_cm) << " cm, Q "
              << fmt(e.mean_q1) << ", time " << fmt(e.mean_time_s) << " s, success " << fmt(e.success_rate)
              << ", fell back to R " << e.extra["fell_back_to_r"].get<int>() << std::endl;
    table_.push_back({{"object", n},
                      {"heuristic", label},
                      {"err_cm", e.mean_epsilon_cm},
                      {"q1", e.mean_q1},
                      {"time_s", e.mean_time_s},
                      {"success_rate", e.success_rate}});
  }

  // "R* is not generative for new types of objects, the system falls back to R and re-enables its
  // evolution": each evaluation object with fewer than rstar_adapt_experiences experiences is planned with
  // R, and the grasps become pending experiences (the next generation dreams on them too). Returns how many
  // were added.
  int adapt(const std::vector<learning::Experience>& stars) {
    int added = 0;
    for (const auto& n : o_.eval_objects) {
      const int have = static_cast<int>(
          std::count_if(stars.begin(), stars.end(), [&](const auto& e) { return e.object == n; }));
      if (have >= o_.rstar_adapt_experiences) continue;
      const auto& [object, hfts] = objects_.get(n);
      Rng rng(mixSeed(o_.seed, "adapt/" + n, g_));
      int plans = 0, got = 0;
      const int wanted = o_.rstar_adapt_experiences - have;
      while (got < wanted && plans < wanted * o_.max_plans_per_experience) {
        ++plans;
        const auto p = with_r_.plan(object, hfts, o_.planner, rng);
        if (!p.result.found()) continue;
        auto e = experienceOf(object, p.result, g_);
        e.object = n;
        memory_.addExperience(e);
        ++got;
        ++added;
      }
      progress_ << "[adapt] " << n << ": " << have + got << " experiences after " << plans << " plans with R"
                << std::endl;
    }
    return added;
  }

  const EvolveOptions& o_;
  const kinematics::HandModel& hand_;
  const std::string& cache_;
  ObjectCache& objects_;
  learning::Memory& memory_;
  std::ostream& progress_;
  const int g_;
  const std::shared_ptr<const learning::ForestHeuristic> rf_;
  const learning::PlanningSession with_r_;
  std::map<std::string, double> r_practice_ms_;  ///< R's mean modeled practice plan time per object
  std::ofstream candidates_csv_, csv_;
  Json table_ = Json::array();
};

Json rstarTable(const EvolveOptions& o, const kinematics::HandModel& hand, const std::string& cache,
                ObjectCache& objects, learning::Memory& memory, std::ostream& progress) {
  const auto stars = memory.allExperiences();
  if (stars.size() < o.rstar_min_experiences) {
    progress << "R*: only " << stars.size() << " experiences (need " << o.rstar_min_experiences
             << "); not trained" << std::endl;
    return nullptr;
  }
  return RStarTable(o, hand, cache, objects, memory, progress).run(stars);
}

}  // namespace

Json rstarTrainingJson(const EvolveOptions& o) {
  return Json{{"rstar",
               {{"train", o.train_rstar},
                {"min_experiences", o.rstar_min_experiences},
                {"table_grasps", o.table_grasps},
                {"table_restart_memory", o.table_restart_memory},
                {"adapt_experiences", o.rstar_adapt_experiences},
                {"strongest_share", o.rstar_strongest_share},
                {"candidates", o.rstar_candidates},
                {"practice_plans", o.rstar_practice_plans},
                {"centroid_distance_weight", o.forest.centroid_distance_weight},
                {"coverage_holdout", o.forest.coverage_holdout}}}};
}

void applyEvolveConfig(const Json& config, EvolveOptions& o) {
  const Json keys = rstarTrainingJson(o);
  if (!config.is_object())
    throw InvalidArgument(
        describeMismatch("evolve --config", "a JSON object {\"rstar\": {...}}", config.dump()));
  for (const auto& [group, values] : config.items()) {
    if (!keys.contains(group))
      throw InvalidArgument(describeMismatch("evolve --config", "the group \"rstar\"", "'" + group + "'"));
    if (!values.is_object())
      throw InvalidArgument(describeMismatch("evolve --config " + group, "an object", values.dump()));
    for (const auto& [key, value] : values.items()) {
      const std::string where = "evolve --config " + group + "." + key;
      if (!keys[group].contains(key))
        throw InvalidArgument(describeMismatch(where, "one of " + keys[group].dump(), "an unknown key"));
      const Json& like = keys[group][key];
      const bool fits = like.is_boolean()           ? value.is_boolean()
                        : like.is_number_float()    ? value.is_number()
                        : like.is_number_unsigned() ? value.is_number_unsigned()
                                                    : value.is_number_integer();
      if (!fits)
        throw InvalidArgument(describeMismatch(where,
                                               like.is_boolean()           ? "true or false"
                                               : like.is_number_float()    ? "a number"
                                               : like.is_number_unsigned() ? "a whole number >= 0"
                                                                           : "a whole number",
                                               value.dump()));
    }
  }
  const Json r = config.value("rstar", Json::object());
  auto set = [&](const char* key, auto& field) {
    if (r.contains(key)) field = r[key].get<std::decay_t<decltype(field)>>();
  };
  set("train", o.train_rstar);
  set("min_experiences", o.rstar_min_experiences);
  set("table_grasps", o.table_grasps);
  set("table_restart_memory", o.table_restart_memory);
  set("adapt_experiences", o.rstar_adapt_experiences);
  set("strongest_share", o.rstar_strongest_share);
  set("candidates", o.rstar_candidates);
  set("practice_plans", o.rstar_practice_plans);
  set("centroid_distance_weight", o.forest.centroid_distance_weight);
  set("coverage_holdout", o.forest.coverage_holdout);
}

namespace {

void checkEvolveOptions(const EvolveOptions& o) {
  if (o.memory.empty()) throw InvalidArgument(describeMismatch("evolve --memory", "a database path", "none"));
  if (o.generations < 0 || o.experiences_per_object < 1 || o.eval_grasps < 0 || o.objects.empty())
    throw InvalidArgument(describeMismatch(
        "evolve options", "generations >= 0, experiences per object >= 1, training objects",
        std::to_string(o.generations) + " generations, " + std::to_string(o.experiences_per_object) +
            " per object, " + std::to_string(o.objects.size()) + " objects"));
  if (o.rstar_adapt_experiences < 0 || !(o.rstar_strongest_share > 0.0 && o.rstar_strongest_share <= 1.0))
    throw InvalidArgument(describeMismatch(
        "evolve rstar.adapt_experiences, rstar.strongest_share", ">= 0 and a share in (0, 1]",
        std::to_string(o.rstar_adapt_experiences) + " and " + std::to_string(o.rstar_strongest_share)));
  if (o.rstar_candidates < 1 || o.rstar_practice_plans < 1)
    throw InvalidArgument(describeMismatch(
        "evolve rstar.candidates, rstar.practice_plans", "two counts >= 1",
        std::to_string(o.rstar_candidates) + " and " + std::to_string(o.rstar_practice_plans)));
  if (!(o.table_restart_memory >= 0.0 && o.table_restart_memory <= 1.0))
    throw InvalidArgument(describeMismatch("evolve rstar.table_restart_memory", "a probability in [0, 1]",
                                           std::to_string(o.table_restart_memory)));
}

// runEvolution's steps over one memory: bootstrap, the kd-tree baseline, then per generation evaluate R_g,
// gather experiences, dream and train R_{g+1}, committed as one generation.
class EvolutionRun {
 public:
  EvolutionRun(const EvolveOptions& o, std::ostream& progress)
      : o_(o),
        progress_(progress),
        hand_(loadHand(o.hand)),
        checker_(hand_),
        cache_(o.cache_dir.empty() ? grasping::defaultCacheDirectory().string() : o.cache_dir.string()),
        objects_(cache_) {
    params_ = Json{{"dreaming", learning::toJson(o.dreaming)},
                   {"forest", learning::toJson(o.forest)},
                   {"objects", o.objects},
                   {"experiences_per_object", o.experiences_per_object},
                   {"seed", o.seed},
                   {"planner", grasping::toJson(o.planner)},
                   {"rstar", rstarTrainingJson(o)["rstar"]}};
  }

  // Every object is checked, and the memory opened, before hours of work.
  void open() {
    memory_ = learning::Memory::open(o_.memory, hand_);
    progress_ << "evolve: memory " << o_.memory.string() << ", hand " << hand_.name() << ", N_i "
              << o_.dreaming.manifold_samples << ", beta " << o_.dreaming.beta << ", rho " << o_.dreaming.rho
              << ", sigma (variance) " << o_.dreaming.variance << " rad^2, m_hat "
              << o_.dreaming.max_components << std::endl;
    for (const auto& n : o_.objects) loadObjectArgument(n, std::nullopt);
    for (const auto& n : o_.eval_objects) loadObjectArgument(n, std::nullopt);
  }

  std::shared_ptr<const learning::ForestHeuristic> trainR(const Eigen::MatrixXd& manifold, int g) const {
    Rng rng(mixSeed(o_.seed, "forest", g));
    return learning::ForestHeuristic::trainR(hand_, manifold, o_.forest, rng);
  }

  // Generation 0: N_i uniform C_free samples and R_0.
  void bootstrap() {
    if (memory_->latestGeneration()) return;
    progress_ << "[gen 0] bootstrap: " << o_.dreaming.manifold_samples << " uniform C_free samples"
              << std::flush;
    Rng rng(mixSeed(o_.seed, "dream", 0));
    const auto boot =
        learning::dream(hand_, checker_, Eigen::MatrixXd(), Eigen::MatrixXd(), o_.dreaming, rng);
    const auto t = Clock::now();
    const auto r0 = trainR(boot.manifold, 0);
    learning::GenerationRecord rec;
    rec.generation = 0;
    rec.durations = Json{{"sampling", boot.sampling_s}, {"forest", since(t)}};
    rec.parameters = params_;
    rec.figures = Json{{"rejection_rate", boot.rejection_rate}};
    memory_->commitGeneration(rec, boot.manifold, {{"forest", r0->serialize()}}, {});
    progress_ << ", R_0 trained (" << fmt(since(t)) << " s)" << std::endl;
  }

  // The kd-tree baseline of [14], once per evaluation object.
  void baseline() {
    if (!o_.kdtree_baseline) return;
    const auto all = memory_->evaluations();
    const learning::PlanningSession kd(hand_, cache_, learning::HeuristicChoice{});
    auto po = o_.planner;
    po.search.alpha = learning::defaultAlpha("kdtree");
    for (const auto& n : o_.eval_objects)
      if (!hasEvaluation(all, 0, n, "kdtree") && o_.eval_grasps > 0) {
        const auto e = evaluate(kd, objects_, n, 0, "kdtree", o_.eval_grasps, po, o_.seed);
        memory_->addEvaluation(e);
        progress_ << "[baseline] kdtree " << n << ": eps " << fmt(e.mean_epsilon_cm) << " cm, success "
                  << fmt(e.success_rate) << std::endl;
      }
  }

  // Evaluates R_g on every evaluation object the memory has no evaluation of yet; returns the time, s.
  double evaluateGeneration(int g, const learning::PlanningSession& session) {
    const auto t = Clock::now();
    const auto all = memory_->evaluations();
    for (const auto& n : o_.eval_objects)
      if (!hasEvaluation(all, g, n, "forest") && o_.eval_grasps > 0) {
        const auto e = evaluate(session, objects_, n, g, "forest", o_.eval_grasps, o_.planner, o_.seed);
        memory_->addEvaluation(e);
        progress_ << "[gen " << g << "] eval " << n << ": eps " << fmt(e.mean_epsilon_cm) << " cm (fit "
                  << fmt(extraMean(e.extra, "epsilon_fit_cm")) << "), success " << fmt(e.success_rate) << ", "
                  << fmt(e.mean_time_s) << " s/grasp" << std::endl;
      }
    return since(t);
  }

  // Plans on the training objects until each has its share of experiences in M_E, each stored the moment
  // it is made.
  void gather(int g, const learning::PlanningSession& session) {
    const auto pending = memory_->pendingExperiences();
    for (const auto& n : o_.objects) {
      int have = 0;
      for (const auto& e : pending) have += e.object == n;
      const auto& [object, hfts] = objects_.get(n);
      Rng rng(mixSeed(o_.seed, "gather/" + n, g, have));
      int plans = 0;
      const int max_plans = o_.max_plans_per_experience * o_.experiences_per_object;
      while (have < o_.experiences_per_object && plans < max_plans) {
        ++plans;
        const auto p = session.plan(object, hfts, o_.planner, rng);
        if (!p.result.found()) continue;
        auto e = experienceOf(object, p.result, g);
        e.object = n;  // the name as given (a mesh path's model is named by its stem): the quota counts by it
        memory_->addExperience(e);
        ++have;
      }
      if (have < o_.experiences_per_object)
        progress_ << "[gen " << g << "] warning: " << n << " gave " << have << " of "
                  << o_.experiences_per_object << " experiences in " << plans << " plans" << std::endl;
    }
  }

  // Dreams on M_E (Algorithm 1), trains R_{g+1} and commits generation g + 1 with its figures.
  void dreamAndCommit(int g, double eval_s, double gather_s) {
    const auto pending = memory_->pendingExperiences();
    const auto t_dream = Clock::now();
    Eigen::MatrixXd E(hand_.numActuated(), static_cast<Eigen::Index>(pending.size()));
    std::vector<std::int64_t> ids;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      E.col(static_cast<Eigen::Index>(i)) = pending[i].q;
      ids.push_back(pending[i].id);
    }
    Rng rng(mixSeed(o_.seed, "dream", g + 1));
    const auto d = learning::dream(hand_, checker_, memory_->manifold(), E, o_.dreaming, rng);
    const double dream_s = since(t_dream);
    const auto t_forest = Clock::now();
    const auto next = trainR(d.manifold, g + 1);
    const double forest_s = since(t_forest);
    learning::GenerationRecord rec;
    rec.generation = g + 1;
    rec.new_samples = d.new_samples;
    rec.components = d.gmm.numComponents();
    rec.bic = d.bic.empty() ? 0.0 : d.bic[static_cast<std::size_t>(d.gmm.numComponents() - 1)];
    rec.experiences = pending.size();
    rec.durations =
        Json{{"gmm", d.gmm_s},      {"sampling", d.sampling_s},       {"resampling", d.resampling_s},
             {"forest", forest_s},  {"dreaming", dream_s + forest_s}, {"gather", gather_s},
             {"evaluation", eval_s}};
    rec.parameters = params_;
    rec.figures = Json{{"bic_per_m", d.bic},
                       {"rejection_rate", d.rejection_rate},
                       {"requested", d.requested},
                       {"kept", d.kept}};
    const auto gmm = d.gmm.toJson().dump();
    memory_->commitGeneration(
        rec, d.manifold, {{"forest", next->serialize()}, {"gmm", std::vector<char>(gmm.begin(), gmm.end())}},
        ids);
    progress_ << "[gen " << g + 1 << "/" << o_.generations << "] |S_n| " << d.new_samples << ", m "
              << d.gmm.numComponents() << ", dreaming " << fmt(dream_s + forest_s) << " s (gmm "
              << fmt(d.gmm_s) << ", forest " << fmt(forest_s) << "), gathering " << fmt(gather_s) << " s"
              << std::endl;
  }

  // Evaluates and evolves until the memory holds o.generations generations, each evaluated.
  void evolve() {
    while (true) {
      const int g = *memory_->latestGeneration();
      const auto model = memory_->model("forest");
      if (!model)
        throw FileError(describeMismatch("memory " + o_.memory.string(), "a trained forest", "none"));
      const learning::PlanningSession session(hand_, cache_,
                                              learning::ForestHeuristic::deserialize(hand_, model->second));
      const double eval_s = evaluateGeneration(g, session);
      if (g >= o_.generations) break;
      const auto t_gather = Clock::now();
      gather(g, session);
      dreamAndCommit(g, eval_s, since(t_gather));
    }
  }

  Json finish() {
    Json summary{{"memory", o_.memory.string()}, {"generation", *memory_->latestGeneration()}};
    if (o_.train_rstar) summary["rstar_table"] = rstarTable(o_, hand_, cache_, objects_, *memory_, progress_);
    memory_.reset();
    summary["report"] = writeEvolutionReport(o_.memory, o_.hand, o_.eval_objects, o_.out_dir);
    return summary;
  }

 private:
  const EvolveOptions& o_;
  std::ostream& progress_;
  const kinematics::HandModel hand_;
  const kinematics::SelfCollisionChecker checker_;
  const std::string cache_;
  ObjectCache objects_;
  std::unique_ptr<learning::Memory> memory_;
  Json params_;
};

}  // namespace

Json runEvolution(const EvolveOptions& o, std::ostream& progress) {
  checkEvolveOptions(o);
  EvolutionRun run(o, progress);
  run.open();
  run.bootstrap();
  run.baseline();
  run.evolve();
  return run.finish();
}

}  // namespace tipgrasp::apps
