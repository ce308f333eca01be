// `tipgrasp evolve`: the execution-dreaming loop and its experiments; R*'s training and table settings come
// from --config FILE (the "rstar" keys of the output's params).
#include <fstream>
#include <iostream>
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/learning/planning_session.hpp"

namespace tipgrasp::apps::commands {

Command addEvolve(CLI::App& app) {
  struct Args {
    EvolveOptions evolve;
    std::string config;
  };
  auto a = std::make_shared<Args>();
  auto& o = a->evolve;
  o.planner.search.alpha = learning::defaultAlpha("forest");
  o.cache_dir = grasping::defaultCacheDirectory();
  auto* evolve =
      app.add_subcommand("evolve",
                         "The execution-dreaming loop (paper Fig. 3, Alg. 1): plan grasps on the training "
                         "objects, dream, retrain R; evaluate every generation; resumes from its memory; "
                         "writes CSVs and PNG plots");
  evolve->add_option("--memory", o.memory, "Memory database (SQLite; created if absent)")->required();
  evolve->add_option("--hand", o.hand, "Bundled hand name or URDF path")->capture_default_str();
  evolve
      ->add_option("--generations", o.generations,
                   "Evolved generations the memory should hold at the end (a resumed run continues to it)")
      ->capture_default_str();
  evolve->add_option("--ni", o.dreaming.manifold_samples, "N_i, samples in the manifold M_M")
      ->capture_default_str();
  evolve
      ->add_option("--beta", o.dreaming.beta,
                   "Evolution speed beta (1 balanced, 1.5 aggressive, 0.5 conservative)")
      ->capture_default_str();
  evolve->add_option("--rho", o.dreaming.rho, "Relaxation rho >= beta")->capture_default_str();
  evolve
      ->add_option("--sigma", o.dreaming.variance,
                   "Variance (rad^2) of the Gaussian around each experience (the paper's sigma)")
      ->capture_default_str();
  evolve->add_option("--m-hat", o.dreaming.max_components, "Largest GMM size tried by BIC")
      ->capture_default_str();
  evolve->add_option("--objects", o.objects, "Training objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  evolve
      ->add_option("--experiences", o.experiences_per_object,
                   "Experiences per training object per generation")
      ->capture_default_str();
  evolve->add_option("--eval-objects", o.eval_objects, "Objects evaluated every generation")
      ->delimiter(',')
      ->capture_default_str();
  evolve->add_option("--eval-grasps", o.eval_grasps, "Grasps per evaluated object per generation")
      ->capture_default_str();
  evolve->add_flag("!--no-baseline", o.kdtree_baseline, "Skip the kd-tree baseline evaluation");
  evolve->add_flag("--train-rstar", o.train_rstar,
                   "After the last generation, train R* on M*_E and write the R vs R* table (Fig. 9)");
  evolve->add_option(
      "--config", a->config,
      "JSON file {\"rstar\": {...}}: R*'s training and the table's settings, the keys the output's "
      "params.rstar prints (docs/cli.md)");
  evolve->add_option("--alpha", o.planner.search.alpha, "Weight of R in Q + alpha R")->capture_default_str();
  evolve->add_option("--time-limit", o.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  evolve
      ->add_option(
          "--executor", o.executor,
          "Check each gathered grasp by running it: sim (the object on the cell's table, planned with "
          "the arm and its motion, picked and placed in MuJoCo; only successes become experiences)")
      ->check(CLI::IsMember({"sim"}));
  evolve->add_option("--cell", o.cell, "With --executor: cell file (default: the bundled KR5 cell)");
  evolve->add_option("--seed", o.seed, "Seed")->capture_default_str();
  evolve->add_option("--out", o.out_dir, "Folder for the CSVs and plots")->capture_default_str();
  evolve->add_option("--cache", o.cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();
  return {evolve, [a] {
            if (!a->config.empty()) applyEvolveConfig(readJsonFile(a->config, "evolve --config"), a->evolve);
            std::cout << formatJson(runEvolution(a->evolve, std::cout)) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
