#pragma once
/// `tipgrasp evolve`: the execution–dreaming loop of the paper (Fig. 3) and its experiments (Sec. IV-A, B).
///
/// Per generation g, with R_g the memory's current forest: evaluate R_g on the evaluation objects (skipped if
/// the memory already holds that evaluation), plan grasps on the training objects until each has
/// `experiences_per_object` successful grasps in M_E (each stored the moment it is made), dream (Algorithm
/// 1), train R_{g+1}, and commit generation g + 1. The memory is the only state: an interrupted run resumes
/// where it stopped. `generations` is the number of evolved generations the memory should hold at the end.
///
/// ε of an evaluation is the heuristic's own positioning error (PlanResult::epsilon_heuristic: Θ_γ as R
/// predicts it, H by the closed-form fit, before any post-optimization), the accuracy dreaming improves; the
/// post-optimized ε (epsilon_fit) and the final ε are kept beside it.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/grasping/planner.hpp"
#include "tipgrasp/learning/dreaming.hpp"
#include "tipgrasp/learning/forest_heuristic.hpp"

namespace tipgrasp::apps {

struct EvolveOptions {
  std::string hand = "sdh";
  std::filesystem::path memory;
  std::filesystem::path cache_dir;
  /// Evolved generations the memory should hold when the run ends (the bootstrap is generation 0).
  int generations = 10;
  learning::DreamingOptions dreaming;
  learning::ForestHeuristicOptions forest;
  /// Training objects (experiences are gathered on them) and experiences per object per generation (paper:
  /// rivella and box, 20 each).
  std::vector<std::string> objects = {"rivella", "box"};
  int experiences_per_object = 20;
  /// Plans allowed per wanted experience before an object is given up for this generation.
  int max_plans_per_experience = 10;
  /// Evaluation objects and grasps per object per generation (paper: the six, 100).
  std::vector<std::string> eval_objects = {"rivella", "box", "pen", "jug", "ball", "key"};
  int eval_grasps = 100;
  /// Evaluate the kd-tree baseline of [14] once on the evaluation objects (the grey line of Fig. 7).
  bool kdtree_baseline = true;
  /// After the last generation: train R* on M*_E and compare R and R* per evaluation object (Fig. 9).
  bool train_rstar = false;
  std::size_t rstar_min_experiences = 100;
  int table_grasps = 100;
  /// The table's plans with a grasping::RestartMemory, one per row (an object's plans with one heuristic
  /// share it, as a cell planning one object again and again would): the probability that a restart starts
  /// from it (SearchOptions::restart_memory_probability), in [0, 1]. 0: none, each plan from scratch (the
  /// paper's protocol). Gathering, evaluation and adaptation never use one.
  double table_restart_memory = 0.0;
  /// Then R* learns the evaluation objects it has fewer experiences of than this (paper Sec. III-D: R* is
  /// not generative for new types of objects, so the system falls back to R and learns them): each is
  /// planned with R until it has that many, the grasps are stored as experiences (the next generation dreams
  /// on them), R* is retrained on all experiences and the table gains an "R* adapted" row per object.
  /// ≥ 0; 0: no adaptation. Default 60.
  int rstar_adapt_experiences = 60;
  /// R* learns from the strongest share of each object's experiences (by validated Q1; see
  /// learning::strongestExperiences), in (0, 1]. Default 1 (all): a smaller share trades R*'s speed and
  /// coverage for grasps closer to R's in Q1.
  double rstar_strongest_share = 1.0;
  /// Each time R* is trained, it is trained this many times (≥ 1, default 4) with different seeds, and the
  /// model kept is the one whose practice plans took least time: `rstar_practice_plans` plans (≥ 1, default
  /// 60) on every evaluation object, each object's mean modeled plan time (grasping::modeledCost; R* with its
  /// fallback, in a fresh session) divided by R's on the same plans' seeds, summed over the objects. Modeled,
  /// so that the same experiences and seed give the same model whatever the machine's load
  /// (`rstar_candidates.csv` in out_dir lists them). 1: one model, no practice. Why: R*'s speed on an object
  /// depends on its training seed, reproducibly (bench/results/INDEX.md).
  int rstar_candidates = 4;
  int rstar_practice_plans = 60;
  /// CSVs and PNG plots go here.
  std::filesystem::path out_dir = "tipgrasp-evolve";
  std::uint64_t seed = 1;
  /// Planner for gathering and evaluation (alpha: see learning::defaultAlpha).
  grasping::PlannerOptions planner;
  /// Where gathered grasps are checked before they count as experiences: "" (default) none, a grasp the
  /// planner found on the free-floating object counts (the paper's simulation); "sim", each plan puts the
  /// object on `cell`'s table at a seeded placement, plans with the arm and its motion in the loop
  /// (apps::pickInCell, one trial) and the grasp counts only if the pick-and-place succeeded in MuJoCo
  /// (stored with outcome "succeeded"). Gathering and R*'s adaptation; the evaluations stay free-floating.
  std::string executor;
  /// With `executor`: the cell file; empty: the bundled one (apps::defaultCellFile).
  std::filesystem::path cell;
};

/// R*'s training and the table's settings, as `tipgrasp evolve --config FILE` reads them and the output's
/// params print them: {"rstar": {"train", "min_experiences", "table_grasps", "table_restart_memory",
/// "adapt_experiences", "strongest_share", "candidates", "practice_plans", "centroid_distance_weight",
/// "coverage_holdout"}} (docs/cli.md lists each with its default).
Json rstarTrainingJson(const EvolveOptions& options);

/// Sets the settings `config` names (a subset of rstarTrainingJson's keys). Throws InvalidArgument naming
/// an unknown key or a value of the wrong type; ranges are checked by runEvolution.
void applyEvolveConfig(const Json& config, EvolveOptions& options);

/// Runs (or resumes) the evolution; progress lines go to `progress`. Returns a summary (paths of the CSVs and
/// plots, the last generation's figures).
Json runEvolution(const EvolveOptions& options, std::ostream& progress);

/// Writes DIR/generations.csv, evaluations.csv, baseline.csv, manifold_pca.csv and the plots
/// (new_samples.png, epsilon.png, manifold_pca.png) from a memory alone.
Json writeEvolutionReport(const std::filesystem::path& memory, const std::string& hand,
                          const std::vector<std::string>& eval_objects, const std::filesystem::path& out_dir);

/// Fig. 6 over several runs: |S_n| per generation of each run's generations.csv (labels = folder names).
void writeNewSamplesComparison(const std::vector<std::filesystem::path>& run_dirs,
                               const std::filesystem::path& png);

}  // namespace tipgrasp::apps
