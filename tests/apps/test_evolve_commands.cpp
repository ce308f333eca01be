// The execution–dreaming loop end to end on a small scale: |S_n| and ε on the training objects fall, the
// memory holds everything, a run resumes to its target, `plan --heuristic forest|rstar` plans from it, and
// `tipgrasp evolve` killed with SIGKILL at random moments (gathering, dreaming, training) leaves a memory
// whose last generation is whole and from which the run completes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/rng.hpp"
#include "tipgrasp/grasping/hfts.hpp"
#include "tipgrasp/learning/memory.hpp"
#include "tipgrasp/learning/rstar_planner.hpp"

namespace {

using namespace tipgrasp;
namespace fs = std::filesystem;

fs::path tempDir(const std::string& tag) {
  const auto d = fs::temp_directory_path() / ("tipgrasp_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Small but real: N_i = 3000, 8 experiences per object, a light forest.
apps::EvolveOptions smallEvolution(const fs::path& dir, int generations) {
  apps::EvolveOptions o;
  o.memory = dir / "memory.db";
  // The kd-tree and HFTS caches are keyed by content and written atomically: shared with the rest of the
  // suite, so that each test does not rebuild the kd-tree (1e5 checked samples, about a minute under the
  // sanitizers).
  o.cache_dir = grasping::defaultCacheDirectory();
  o.out_dir = dir / "out";
  o.generations = generations;
  o.dreaming.manifold_samples = 3000;
  o.dreaming.max_components = 4;
  o.dreaming.beta = 1.5;
  o.forest.forest.num_trees = 5;
  o.forest.forest.max_depth = 8;
  o.objects = {"box", "ball"};
  o.experiences_per_object = 8;
  o.eval_objects = {"box", "ball"};
  o.eval_grasps = 8;
  o.kdtree_baseline = false;
  o.planner.search.alpha = learning::defaultAlpha("forest");
  o.planner.termination.time_limit = 2.0;
  o.rstar_candidates = 1;  // one R* model, no practice (RStarKeepsTheCandidate… below tests the choice)
  return o;
}

// The same over 4 generations (64 experiences, enough for R*), then R* trained and a small table, no
// adaptation.
apps::EvolveOptions smallRStarEvolution(const fs::path& dir, int table_grasps) {
  auto o = smallEvolution(dir, 4);
  o.train_rstar = true;
  o.rstar_min_experiences = 60;
  o.table_grasps = table_grasps;
  o.rstar_adapt_experiences = 0;
  return o;
}

// The R* model stored in the memory of `o`.
std::shared_ptr<const learning::ForestHeuristic> storedRStar(const apps::EvolveOptions& o,
                                                             const kinematics::HandModel& hand) {
  return learning::ForestHeuristic::deserialize(
      hand, learning::Memory::open(o.memory, hand)->model("rstar")->second);
}

// rstar_candidates.csv's rows: model, candidate, coverage threshold, practice cost, kept, then the practice
// R*/R of each evaluation object (NaN for an empty field: one candidate, no practice).
struct CandidateRow {
  std::string model;
  int candidate = -1;
  double threshold = 0, cost = 0;
  bool kept = false;
  std::vector<double> per_object;
};
std::vector<CandidateRow> readCandidates(const fs::path& csv_path, const std::vector<std::string>& objects) {
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);
  std::string header = "model,candidate,coverage_threshold,practice_cost,kept";
  for (const auto& n : objects) header += ",practice_" + n;
  EXPECT_EQ(line, header);
  const auto number = [](const std::string& f) { return f.empty() ? std::nan("") : std::stod(f); };
  std::vector<CandidateRow> rows;
  while (std::getline(csv, line)) {
    std::stringstream in(line);
    std::vector<std::string> field(5 + objects.size());
    for (auto& f : field) std::getline(in, f, ',');
    CandidateRow r{field[0], std::stoi(field[1]), std::stod(field[2]), number(field[3]), field[4] == "1", {}};
    for (std::size_t i = 0; i < objects.size(); ++i) r.per_object.push_back(number(field[5 + i]));
    rows.push_back(r);
  }
  return rows;
}

// A CSV file with a header line as one map per row (no quoted fields).
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& path) {
  std::ifstream csv(path);
  std::string line, field;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::stringstream in(line); std::getline(in, field, ',');) names.push_back(field);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(csv, line)) {
    auto& row = rows.emplace_back();
    std::stringstream in(line);
    for (const auto& n : names) {
      if (!std::getline(in, field, ',')) field.clear();
      row[n] = field;
    }
  }
  return rows;
}

// Planning with a memory's R in these tests: its α and a generous budget (they assert outcomes, not speed).
grasping::PlannerOptions learnedPlannerOptions() {
  grasping::PlannerOptions po;
  po.search.alpha = learning::defaultAlpha("forest");
  po.termination.time_limit = 5.0;
  return po;
}

}  // namespace

TEST(Evolve, SmallEvolutionImprovesAndIsStoredAndResumes) {
  const auto dir = tempDir("evolve");
  auto o = smallEvolution(dir, 3);
  std::ostringstream log;
  apps::runEvolution(o, log);
  o.generations = 6;  // resumed: continues from generation 3 to 6, then trains R* and writes the table
  o.train_rstar = true;
  o.rstar_min_experiences = 50;
  o.table_grasps = 3;
  o.rstar_adapt_experiences = 0;  // adaptation: RStarLearnsAnObject… below
  apps::runEvolution(o, log);
  const auto hand = apps::loadHand("sdh");
  const auto memory = learning::Memory::open(o.memory, hand);
  ASSERT_EQ(memory->latestGeneration(), 6);
  const auto gens = memory->generations();
  ASSERT_EQ(gens.size(), 7u);
  EXPECT_EQ(memory->manifold().cols(), 3000);
  EXPECT_TRUE(memory->pendingExperiences().empty());
  EXPECT_EQ(memory->allExperiences().size(), 6u * 16u);
  // P.1: fewer new samples as the manifold moves to the experiences (first two vs last two generations).
  const double early = double(gens[1].new_samples + gens[2].new_samples);
  const double late = double(gens[5].new_samples + gens[6].new_samples);
  EXPECT_LT(late, early) << log.str();
  // P.2 on the training objects: R's ε at generation 6 below generation 0.
  for (const std::string obj : {"box", "ball"}) {
    double e0 = -1, e6 = -1;
    for (const auto& e : memory->evaluations()) {
      if (e.object != obj || e.heuristic != "forest") continue;
      if (e.generation == 0) e0 = e.mean_epsilon_cm;
      if (e.generation == 6) e6 = e.mean_epsilon_cm;
    }
    ASSERT_GT(e0, 0) << obj;
    ASSERT_GT(e6, 0) << obj;
    EXPECT_LT(e6, e0) << obj << ": " << e0 << " -> " << e6;
  }
  // The report: one CSV row per generation with the documented leading columns, and the plots.
  std::ifstream csv(o.out_dir / "generations.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("generation,new_samples,m,bic,seconds,eps_box_cm,eps_ball_cm", 0), 0u) << header;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 7);
  for (const char* png : {"new_samples.png", "epsilon.png", "manifold_pca.png"})
    EXPECT_GT(fs::file_size(o.out_dir / png), 1000u) << png;
  // The memory plans on an object it never saw, with R and (after training R*) with R*.
  const learning::PlanningSession forest(apps::loadHand("sdh"), o.cache_dir,
                                         learning::HeuristicChoice{"forest", o.memory, {}});
  const auto pen = apps::loadObjectArgument("pen", std::nullopt);
  const auto po = learnedPlannerOptions();
  Rng rng(1);
  EXPECT_TRUE(forest.plan(pen, forest.hfts(pen), po, rng).result.found());
  // R* from the same memory plans on a training object; the R vs R* table has a row per object and heuristic.
  const learning::PlanningSession rstar(apps::loadHand("sdh"), o.cache_dir,
                                        learning::HeuristicChoice{"rstar", o.memory, {}});
  EXPECT_EQ(rstar.heuristic().name(), "rstar");
  const auto box = apps::loadObjectArgument("box", std::nullopt);
  EXPECT_TRUE(rstar.plan(box, rstar.hfts(box), po, rng).result.found());
  for (const auto& e : memory->allExperiences()) EXPECT_EQ(e.contacts.size(), 3u);  // R*'s input C(γ)
  // R*'s grasps must reach the Q1 floor: with a floor no grasp reaches, R* validates force-closure grasps
  // as LowQuality and searches on to its restart limit, so every plan falls back: "not_found" where R* is
  // tried (or "below_coverage" when rstar.termination.max_restarts_below_min_gamma of its searches ended
  // below its coverage threshold first), "known_uncovered" where the coverage record says R* is not worth
  // trying. The record sees every attempt fail. With the session's floor (what the experiences reached), R*'s
  // own grasps all reach it.
  const auto r_model = learning::ForestHeuristic::deserialize(hand, memory->model("forest")->second);
  const auto rstar_model = learning::ForestHeuristic::deserialize(hand, memory->model("rstar")->second);
  const learning::RStarPlanner fallback_planner(rstar.hand(), rstar.checker(), rstar_model, r_model);
  const auto box_hfts = rstar.hfts(box);
  auto ro = learning::rstarPlannerOptions(po, rstar_model->coverageThreshold(), 1e9);
  const int uncovered_limit = ro.rstar.termination.max_restarts_below_min_gamma;
  learning::RStarCoverage coverage;
  int low_quality = 0, attempts = 0;
  double max_failed_per_search = 0;
  for (int i = 0; i < 6; ++i) {
    const auto p = fallback_planner.plan(box, box_hfts, ro, rng, &coverage);
    ASSERT_TRUE(p.fellBack());
    EXPECT_TRUE(p.result.found()) << i;
    const bool tried = p.fallback != learning::FallbackReason::KnownUncovered;
    EXPECT_EQ(p.rstar_attempt.has_value(), tried) << i;
    const auto rstar_stats = tried ? p.rstar_attempt->stats : grasping::PlanStatistics{};
    if (i == 0) {
      EXPECT_TRUE(tried);  // an unseen object: R* is tried
    }
    if (tried) {  // R* found nothing; "below_coverage" exactly when enough of its searches ended below
      EXPECT_FALSE(rstar_stats.restarts == 0) << i;
      // R*'s search screens its pad normals (rstar.search.screen_pad_normals); the fallback keeps po's (off).
      EXPECT_GT(rstar_stats.screened, 0) << i;
      EXPECT_EQ(p.result.stats.screened, 0) << i;
      EXPECT_EQ(p.fallback, rstar_stats.restarts_below_min_gamma >= uncovered_limit
                                ? learning::FallbackReason::BelowCoverage
                                : learning::FallbackReason::NotFound)
          << i;
    }
    attempts += tried;
    // R* validates at most rstar.search.leaf_candidates hands per search (2 from rstarPlannerOptions, where
    // po has 4).
    long failed = 0;
    for (const int n : rstar_stats.validation_failures) failed += n;
    EXPECT_LE(failed, static_cast<long>(rstar_stats.restarts) * ro.rstar.search.leaf_candidates) << i;
    if (p.fallback == learning::FallbackReason::NotFound)
      max_failed_per_search =
          std::max(max_failed_per_search, static_cast<double>(failed) / std::max(1, rstar_stats.restarts));
    low_quality += rstar_stats.validation_failures[static_cast<int>(grasping::ValidationFailure::LowQuality)];
  }
  EXPECT_NEAR(coverage.coverageProbability(box.contentHash()), 3.0 / (4.0 + attempts), 1e-12);
  EXPECT_GT(low_quality, 0);
  EXPECT_GT(max_failed_per_search, 1.0);  // more than one hand per search: the option, not a limit of 1
  ro.rstar.validation.min_q1 = learning::experienceQualityFloor(memory->allExperiences());
  int own = 0;
  for (int i = 0; i < 6; ++i) {
    const auto p = fallback_planner.plan(box, box_hfts, ro, rng);
    if (p.fellBack()) continue;
    ++own;
    EXPECT_GE(p.result.q1, ro.rstar.validation.min_q1);
  }
  EXPECT_GT(own, 0);
  // On an object it has no experiences of, R*'s searches end below its coverage threshold: it validates
  // none of those leaves and, after rstar.termination.max_restarts_below_min_gamma of them, falls back as
  // below_coverage; with the option at 0 it validates every search's leaves, as before.
  const auto key = apps::loadObjectArgument("key", std::nullopt);
  const auto key_hfts = rstar.hfts(key);
  for (const int uncovered : {uncovered_limit, 0}) {
    ro.rstar.termination.max_restarts_below_min_gamma = uncovered;
    if (uncovered == 0) {  // leaves below coverage validated like the others
      ro.rstar.search.min_candidate_gamma = -std::numeric_limits<double>::infinity();
      ro.rstar.search.abandon_below_min_gamma_margin = std::numeric_limits<double>::infinity();
    }
    int below = 0;
    for (int i = 0; i < 3; ++i) {
      const auto p = fallback_planner.plan(key, key_hfts, ro, rng);
      ASSERT_TRUE(p.rstar_attempt.has_value());
      below += p.rstar_attempt->stats.restarts_below_min_gamma;
      if (uncovered > 0 && p.fallback == learning::FallbackReason::BelowCoverage) {
        EXPECT_EQ(p.rstar_attempt->stats.restarts_below_min_gamma, uncovered) << i;
      }
    }
    if (uncovered > 0) {
      EXPECT_GT(below, 0);
    } else {
      EXPECT_EQ(below, 0);
    }
  }
  // The table: a row per object and heuristic, with where each row's plan time went. Per plan, the timed
  // parts fit in the plan's time, every plan searched at least once, R's search computes Q1 and R*'s does
  // not (unless it fell back to R).
  const auto table = readCsv(o.out_dir / "rstar_table.csv");
  ASSERT_EQ(table.size(), 4u);
  for (const auto& r : table) {
    const auto num = [&](const char* k) { return std::stod(r.at(k)); };
    const double parts = num("q1_ms_mean") + num("heuristic_ms_mean") + num("screen_ms_mean") +
                         num("post_optimization_ms_mean") + num("validation_ms_mean");
    EXPECT_GT(parts, 0.0) << r.at("object") << " " << r.at("heuristic");
    EXPECT_LE(parts, 1e3 * num("time_s_mean") * (1 + 1e-6)) << r.at("object") << " " << r.at("heuristic");
    EXPECT_GE(num("searches_mean"), 1.0);
    EXPECT_GE(num("failed_validations_mean"), 0.0);
    if (r.at("heuristic") == "R") {
      EXPECT_GT(num("q1_ms_mean"), 0.0) << r.at("object");
      EXPECT_EQ(num("screen_ms_mean"), 0.0) << r.at("object");  // R's search does not screen
    } else if (r.at("fell_back") == "0") {
      EXPECT_EQ(num("q1_ms_mean"), 0.0) << r.at("object");
      EXPECT_GT(num("screen_ms_mean"), 0.0) << r.at("object");
    }
  }
  fs::remove_all(dir);
}

// Sec. III-D: R* is not generative for an object type it has no experiences of, so the system plans that
// object with R, stores what it plans, and R* learns it: the adapted R* scores new grasps of the object
// (planned by R with another seed, not in its training set) higher than the R* before, and the next
// generation dreams on the new experiences.
TEST(Evolve, RStarLearnsANewObjectFromGraspsPlannedThereWithRAndTheNextGenerationDreamsOnThem) {
  const auto dir = tempDir("evolve_adapt");
  auto o = smallRStarEvolution(dir, 3);
  std::ostringstream log;
  apps::runEvolution(o, log);
  const auto hand = apps::loadHand("sdh");
  const auto before = storedRStar(o, hand);
  o.eval_objects = {"box", "ball", "pen"};
  o.eval_grasps = 2;
  o.rstar_adapt_experiences = 12;
  o.table_restart_memory = 0.5;  // the table's plans only: the adaptation below is the same either way
  apps::runEvolution(o, log);
  {
    const auto memory = learning::Memory::open(o.memory, hand);
    ASSERT_EQ(memory->latestGeneration(), 4);
    const auto pending = memory->pendingExperiences();
    ASSERT_EQ(pending.size(), 12u) << log.str();
    for (const auto& e : pending) {
      EXPECT_EQ(e.object, "pen");
      EXPECT_EQ(e.generation, 4);
      EXPECT_EQ(e.contacts.size(), 3u);
    }
    EXPECT_EQ(memory->allExperiences().size(), 4u * 16u + 12u);  // box and ball had 32 each: not adapted
    const auto after = learning::ForestHeuristic::deserialize(hand, memory->model("rstar")->second);
    // Fresh pen grasps planned by R (another seed than the adaptation's plans).
    const learning::PlanningSession forest(apps::loadHand("sdh"), o.cache_dir,
                                           learning::HeuristicChoice{"forest", o.memory, {}});
    const auto pen = apps::loadObjectArgument("pen", std::nullopt);
    const auto po = learnedPlannerOptions();
    Rng rng(99);
    double gain = 0;
    int n = 0;
    for (int i = 0; i < 10; ++i) {
      const auto p = forest.plan(pen, forest.hfts(pen), po, rng).result;
      if (!p.found()) continue;
      const auto e = apps::experienceOf(pen, p, 4);
      gain +=
          after->evaluate(computeGraspCode(e.contacts, after->codeOptions()), e.centroid_distance).score -
          before->evaluate(computeGraspCode(e.contacts, before->codeOptions()), e.centroid_distance).score;
      ++n;
    }
    ASSERT_GT(n, 5);
    EXPECT_GT(gain / n, 10.0) << "mean gain in R* score (log-density) " << gain / n;
  }
  std::ifstream table(o.out_dir / "rstar_table.csv");
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "restart_memory");
  std::map<std::string, int> rows;
  while (std::getline(table, line)) {
    std::stringstream in(line);
    std::string object, heuristic;
    std::getline(in, object, ',');
    std::getline(in, heuristic, ',');
    ++rows[heuristic];
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "0.5") << line;
  }
  EXPECT_EQ(rows, (std::map<std::string, int>{{"R", 3}, {"R*", 3}, {"R* adapted", 3}}));
  // The next generation dreams on the pen's experiences beside the training objects' quota.
  o.generations = 5;
  o.train_rstar = false;
  apps::runEvolution(o, log);
  const auto memory = learning::Memory::open(o.memory, hand);
  EXPECT_EQ(memory->generations().back().experiences, 2u * 8u + 12u);
  EXPECT_TRUE(memory->pendingExperiences().empty());
  fs::remove_all(dir);
}

// R* is trained with several seeds and the candidate whose practice plans were fastest relative to R's is
// the one stored, reproducibly; candidate 0 is the model a single training gives.
TEST(Evolve,
     RStarKeepsTheCandidateWhosePracticePlansWereFastestReproduciblyAndCandidateZeroIsTheSingleModel) {
  const auto dir = tempDir("evolve_candidates");
  auto o = smallRStarEvolution(dir, 1);
  o.rstar_candidates = 3;
  o.rstar_practice_plans = 3;
  std::ostringstream log;
  apps::runEvolution(o, log);
  const auto hand = apps::loadHand("sdh");
  const auto rows = readCandidates(o.out_dir / "rstar_candidates.csv", o.eval_objects);
  ASSERT_EQ(rows.size(), 3u) << log.str();
  int kept = -1;
  double best = std::numeric_limits<double>::infinity();
  int argmin = -1;
  for (const auto& r : rows) {
    EXPECT_EQ(r.model, "rstar");
    ASSERT_TRUE(std::isfinite(r.cost) && r.cost > 0) << r.candidate;
    double sum = 0;  // the cost is the sum of the objects' ratios (each printed to 6 digits)
    for (const double x : r.per_object) sum += x;
    EXPECT_NEAR(r.cost, sum, 1e-5 * r.cost) << r.candidate;
    if (r.kept) {
      EXPECT_EQ(kept, -1) << "one candidate kept";
      kept = r.candidate;
    }
    if (r.cost < best) {
      best = r.cost;
      argmin = r.candidate;
    }
  }
  EXPECT_EQ(kept, argmin);
  // Different seeds, different models (their coverage thresholds differ), and the stored one is the kept one.
  EXPECT_NE(rows[0].threshold, rows[1].threshold);
  EXPECT_NE(rows[1].threshold, rows[2].threshold);
  const auto stored = storedRStar(o, hand);
  EXPECT_NEAR(stored->coverageThreshold(), rows[static_cast<std::size_t>(kept)].threshold,
              1e-5 * std::abs(rows[static_cast<std::size_t>(kept)].threshold) + 1e-9);
  // The practice costs are modeled times (grasping::modeledCost), so a second training on the same
  // experiences practises, costs and keeps exactly as the first, whatever the machine's load.
  const auto text = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const auto first = text(o.out_dir / "rstar_candidates.csv");
  apps::runEvolution(o, log);
  EXPECT_EQ(text(o.out_dir / "rstar_candidates.csv"), first);
  // One candidate: no practice, and the model is candidate 0 of the run above (same seed, same experiences).
  o.rstar_candidates = 1;
  apps::runEvolution(o, log);
  const auto single = readCandidates(o.out_dir / "rstar_candidates.csv", o.eval_objects);
  ASSERT_EQ(single.size(), 1u);
  EXPECT_TRUE(single[0].kept);
  EXPECT_TRUE(std::isnan(single[0].cost));
  for (const double x : single[0].per_object) EXPECT_TRUE(std::isnan(x));
  const auto one = storedRStar(o, hand);
  EXPECT_NEAR(one->coverageThreshold(), rows[0].threshold, 1e-5 * std::abs(rows[0].threshold) + 1e-9);
  fs::remove_all(dir);
}

// Options that would only fail after hours of generations are refused before the first, and touch nothing.
TEST(Evolve, BadOptionsAreRefusedBeforeAnyWork) {
  const auto dir = tempDir("evolve_bad");
  std::ostringstream log;
  for (int k = 0; k < 9; ++k) {
    auto o = smallEvolution(dir, 1);
    if (k == 5) o.table_restart_memory = -0.1;
    if (k == 6) o.table_restart_memory = 1.5;
    if (k == 7) o.rstar_candidates = 0;
    if (k == 8) o.rstar_practice_plans = 0;
    if (k == 0) o.rstar_adapt_experiences = -1;
    if (k == 1) o.rstar_strongest_share = 0.0;
    if (k == 2) o.rstar_strongest_share = 1.5;
    if (k == 3) o.experiences_per_object = 0;
    if (k == 4) o.memory.clear();
    try {
      apps::runEvolution(o, log);
      ADD_FAILURE() << "case " << k << " was accepted";
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(k < 3    ? "rstar"
                          : k == 3 ? "per object"
                          : k == 4 ? "--memory"
                          : k < 7  ? "rstar.table_restart_memory"
                                   : "rstar.candidates"),
                std::string::npos)
          << what;
    }
    EXPECT_FALSE(fs::exists(o.memory)) << k;
  }
  fs::remove_all(dir);
}

// What `plan --record` stored, of any object, is dreamt on by the next generation with the gathered ones.
TEST(Evolve, RecordedExperiencesOfAnyObjectAreDreamtOn) {
  const auto dir = tempDir("evolve_recorded");
  auto o = smallEvolution(dir, 1);
  o.eval_grasps = 0;
  const learning::PlanningSession kd(apps::loadHand("sdh"), o.cache_dir);
  const auto pen = apps::loadObjectArgument("pen", std::nullopt);
  grasping::PlannerOptions po;
  po.termination.time_limit = 30;
  po.termination.max_restarts = 100;
  Rng rng(2);
  const auto p = kd.plan(pen, kd.hfts(pen), po, rng).result;
  ASSERT_TRUE(p.found());
  const auto id = apps::recordExperience(o.memory, kd.hand(), pen, p);
  std::ostringstream log;
  apps::runEvolution(o, log);
  const auto memory = learning::Memory::open(o.memory, kd.hand());
  const auto gens = memory->generations();
  ASSERT_EQ(gens.size(), 2u);
  EXPECT_EQ(gens[1].experiences, 2u * 8u + 1u);  // the training objects' quota and the recorded one
  EXPECT_TRUE(memory->pendingExperiences().empty());
  const auto all = memory->allExperiences();
  EXPECT_EQ(
      std::count_if(all.begin(), all.end(), [&](const auto& e) { return e.id == id && e.object == "pen"; }),
      1);
  fs::remove_all(dir);
}

TEST(Evolve, SigkillAtAnyMomentLosesNothingAndTheRunCompletes) {
  const auto dir = tempDir("evolve_kill");
  const auto o = smallEvolution(dir, 8);
  const std::vector<std::string> args = {TIPGRASP_CLI,
                                         "evolve",
                                         "--memory",
                                         o.memory.string(),
                                         "--generations",
                                         "8",
                                         "--ni",
                                         "3000",
                                         "--m-hat",
                                         "4",
                                         "--objects",
                                         "box,ball",
                                         "--experiences",
                                         "8",
                                         "--eval-objects",
                                         "box",
                                         "--eval-grasps",
                                         "4",
                                         "--no-baseline",
                                         "--beta",
                                         "1.5",
                                         "--cache",
                                         o.cache_dir.string(),
                                         "--out",
                                         o.out_dir.string()};
  auto spawn = [&] {
    const pid_t pid = fork();
    if (pid == 0) {
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      execv(argv[0], argv.data());
      _exit(127);
    }
    return pid;
  };
  const auto hand = apps::loadHand("sdh");
  // The kd-tree in the cache first, so that the kills fall in gathering, dreaming and training, not in its
  // build.
  (void)learning::PlanningSession(hand, o.cache_dir);
  Rng rng(7);
  int killed = 0;
  for (int round = 0; round < 5; ++round) {
    const pid_t pid = spawn();
    std::this_thread::sleep_for(std::chrono::milliseconds(100 + rng.uniformIndex(1400)));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ++killed;
    }
    if (!fs::exists(o.memory)) continue;
    const auto memory = learning::Memory::open(o.memory, hand);  // opens, passes the integrity check
    if (const auto g = memory->latestGeneration()) {
      EXPECT_EQ(memory->manifold().cols(), 3000);
      const auto model = memory->model("forest");
      ASSERT_TRUE(model.has_value());
      EXPECT_EQ(model->first, *g) << "the newest forest belongs to the newest generation";
      EXPECT_NO_THROW(learning::ForestHeuristic::deserialize(hand, model->second));
      EXPECT_EQ(memory->generations().back().generation, *g);
      for (const auto& gen : memory->generations())
        if (gen.generation > 0) {
          EXPECT_EQ(gen.experiences, 16u) << "generation " << gen.generation;
        }
    }
  }
  EXPECT_GE(killed, 3) << "the runs ended before they could be killed";
  // Resume to the end.
  const pid_t pid = spawn();
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto memory = learning::Memory::open(o.memory, hand);
  EXPECT_EQ(memory->latestGeneration(), 8);
  EXPECT_TRUE(memory->pendingExperiences().empty());
  // Every generation consumed exactly its 16 experiences (none lost, none counted twice).
  EXPECT_EQ(memory->allExperiences().size(), 8u * 16u);
  fs::remove_all(dir);
}
