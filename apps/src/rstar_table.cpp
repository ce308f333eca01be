#include <algorithm>
#include <fstream>
#include <memory>

#include "detail/evolve_format.hpp"
#include "detail/evolve_support.hpp"

namespace tipgrasp::apps::detail {
namespace {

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
        with_r_(hand, cache, rf_),
        table_planner_(o.planner),
        cell_(executorCell(o)) {
    table_planner_.search.restart_memory_probability = o.table_restart_memory;
  }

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
    grasping::RestartMemory restarts;  // this row's plans only
    const auto e = evaluate(s, objects_, n, g_, heuristic, o_.table_grasps, table_planner_, o_.seed,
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
        auto e = gatherOne(with_r_, cell_, object, hfts, o_.planner, g_, rng);
        if (!e) continue;
        e->object = n;
        memory_.addExperience(*e);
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
  /// The table's plans: o.planner with the table's restart-memory probability.
  grasping::PlannerOptions table_planner_;
  std::shared_ptr<const kinematics::Cell> cell_;  ///< EvolveOptions::executor's cell, or null
  std::map<std::string, double> r_practice_ms_;   ///< R's mean modeled practice plan time per object
  std::ofstream candidates_csv_, csv_;
  Json table_ = Json::array();
};

}  // namespace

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

}  // namespace tipgrasp::apps::detail
