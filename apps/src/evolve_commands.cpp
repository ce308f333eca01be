#include "tipgrasp/apps/evolve_commands.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include "detail/evolve_format.hpp"
#include "detail/evolve_support.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/hash.hpp"
#include "tipgrasp/grasping/plan_cost.hpp"
#include "tipgrasp/grasping/restart_memory.hpp"
#include "tipgrasp/learning/memory.hpp"

namespace tipgrasp::apps {

using detail::Clock;
using detail::evaluate;
using detail::executorCell;
using detail::extraMean;
using detail::fmt;
using detail::gatherOne;
using detail::hasEvaluation;
using detail::mixSeed;
using detail::ObjectCache;
using detail::rstarTable;
using detail::since;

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
        objects_(cache_),
        cell_(executorCell(o)) {
    params_ = Json{{"dreaming", learning::toJson(o.dreaming)},
                   {"forest", learning::toJson(o.forest)},
                   {"objects", o.objects},
                   {"experiences_per_object", o.experiences_per_object},
                   {"seed", o.seed},
                   {"planner", grasping::toJson(o.planner)},
                   {"rstar", rstarTrainingJson(o)["rstar"]},
                   {"executor", o.executor.empty() ? Json(nullptr) : Json(o.executor)},
                   {"cell", cell_ ? Json(cell_->source) : Json(nullptr)}};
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
      std::map<std::string, int> refused;  // with an executor: why picks did not count
      while (have < o_.experiences_per_object && plans < max_plans) {
        ++plans;
        std::string why;
        auto e = gatherOne(session, cell_, object, hfts, o_.planner, g, rng, &why);
        if (!e) {
          ++refused[why.substr(0, why.find(':'))];
          continue;
        }
        e->object =
            n;  // the name as given (a mesh path's model is named by its stem): the quota counts by it
        memory_->addExperience(*e);
        ++have;
      }
      if (cell_) {
        progress_ << "[gen " << g << "] " << n << ": " << have << " picks succeeded in " << plans << " plans";
        for (const auto& [status, count] : refused) progress_ << ", " << status << " " << count;
        progress_ << std::endl;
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
  std::shared_ptr<const kinematics::Cell> cell_;  ///< EvolveOptions::executor's cell, or null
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