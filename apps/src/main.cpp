// The tipgrasp command line. CLI11 lives in this one translation unit only (it is slow to compile).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <optional>

#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/apps/perception_commands.hpp"
#include "tipgrasp/apps/plan_commands.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/grasping/scene_export.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace tipgrasp;
  CLI::App app{"tipgrasp: fingertip grasp planning for multi-fingered hands (SI units: metres, radians)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");

  std::string hand = "sdh";
  std::string q_text;
  auto* fk = app.add_subcommand(
      "fk", "Forward kinematics: fingertip points and pad normals in the hand frame (JSON)");
  fk->add_option("--hand", hand, "Bundled hand name or URDF path (with its <stem>.hand.json sidecar)")
      ->capture_default_str();
  fk->add_option("--q", q_text,
                 "Actuated joint values in radians, comma-separated (hand order; see `tipgrasp hand`)")
      ->required();

  auto* describe =
      app.add_subcommand("hand", "Describe a hand: joints, limits, mimic joints, fingertips (JSON)");
  describe->add_option("--hand", hand, "Bundled hand name or URDF path")->capture_default_str();

  std::string object, unit, json_file, scene_file, cache_dir = grasping::defaultCacheDirectory().string();
  std::uint64_t seed = 1;
  grasping::PlannerOptions planner_options;
  auto* plan =
      app.add_subcommand("plan", "Plan one fingertip grasp on an object (JSON; object frame, metres)");
  plan->add_option("--hand", hand, "Bundled hand name or URDF path")->capture_default_str();
  plan->add_option("--object", object,
                   "Catalog name (datasets/objects/catalog.json) or a mesh file (PLY, STL, OBJ)")
      ->required();
  plan->add_option("--unit", unit,
                   "Unit of a mesh file: m, cm or mm (default m; catalog objects know theirs)");
  plan->add_option("--seed", seed, "Seed of the planner's random choices")->capture_default_str();
  plan->add_option("--time-limit", planner_options.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  bool alpha_given = false;
  plan->add_option_function<double>(
      "--alpha",
      [&](double a) {
        planner_options.search.alpha = a;
        alpha_given = true;
      },
      "Weight of reachability R in Q + alpha R (default 3 for kdtree, 0.5 for forest and rstar)");
  learning::HeuristicChoice heuristic_choice;
  plan->add_option("--heuristic", heuristic_choice.kind,
                   "kdtree (baseline), forest (learned R) or rstar (R*, falls back to R); the last two need "
                   "--memory")
      ->check(CLI::IsMember({"kdtree", "forest", "rstar"}))
      ->capture_default_str();
  plan->add_option("--memory", heuristic_choice.memory,
                   "Memory database (made by tipgrasp evolve; with --record, created if absent)");
  bool record = false;
  plan->add_flag("--record", record,
                 "Store a found grasp in --memory as an experience: the next 'tipgrasp evolve' generation "
                 "dreams on it and R* learns from it when next trained");
  plan->add_option("--json", json_file, "Also write the result to this file");
  plan->add_option("--scene", scene_file, "Write a PLY scene (object, hand, contacts) of a found grasp");
  plan->add_option("--cache", cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();

  apps::DemoOptions demo_options;
  auto* demo = app.add_subcommand("demo",
                                  "The main job on the bundled data: plan grasps on the paper's six objects "
                                  "with the SDH and print the Fig. 9 table (Err cm, Q, Time s, success)");
  demo->add_option("--hand", hand, "Bundled hand name or URDF path")->capture_default_str();
  demo->add_option("--grasps", demo_options.grasps_per_object, "Grasps per object")->capture_default_str();
  demo->add_option("--objects", demo_options.objects, "Objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  demo->add_option("--seed", demo_options.seed, "Seed")->capture_default_str();
  demo->add_option("--time-limit", demo_options.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  demo->add_option("--alpha", demo_options.planner.search.alpha, "Weight of reachability R")
      ->capture_default_str();
  demo->add_option("--out", demo_options.out_dir, "Folder for scene PLYs and demo.json")
      ->capture_default_str();
  demo->add_option("--cache", cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();

  apps::EvolveOptions evolve_options;
  evolve_options.planner.search.alpha = learning::defaultAlpha("forest");
  evolve_options.cache_dir = cache_dir;
  auto* evolve =
      app.add_subcommand("evolve",
                         "The execution-dreaming loop (paper Fig. 3, Alg. 1): plan grasps on the training "
                         "objects, dream, retrain R; "
                         "evaluate every generation; resumes from its memory; writes CSVs and PNG plots");
  evolve->add_option("--memory", evolve_options.memory, "Memory database (SQLite; created if absent)")
      ->required();
  evolve->add_option("--hand", evolve_options.hand, "Bundled hand name or URDF path")->capture_default_str();
  evolve
      ->add_option("--generations", evolve_options.generations,
                   "Evolved generations the memory should hold at the end (a resumed run continues to it)")
      ->capture_default_str();
  evolve->add_option("--ni", evolve_options.dreaming.manifold_samples, "N_i, samples in the manifold M_M")
      ->capture_default_str();
  evolve
      ->add_option("--beta", evolve_options.dreaming.beta,
                   "Evolution speed beta (1 balanced, 1.5 aggressive, 0.5 conservative)")
      ->capture_default_str();
  evolve->add_option("--rho", evolve_options.dreaming.rho, "Relaxation rho >= beta")->capture_default_str();
  evolve
      ->add_option("--sigma", evolve_options.dreaming.variance,
                   "Variance (rad^2) of the Gaussian around each experience (the paper's sigma)")
      ->capture_default_str();
  evolve->add_option("--m-hat", evolve_options.dreaming.max_components, "Largest GMM size tried by BIC")
      ->capture_default_str();
  evolve->add_option("--objects", evolve_options.objects, "Training objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  evolve
      ->add_option("--experiences", evolve_options.experiences_per_object,
                   "Experiences per training object per generation")
      ->capture_default_str();
  evolve->add_option("--eval-objects", evolve_options.eval_objects, "Objects evaluated every generation")
      ->delimiter(',')
      ->capture_default_str();
  evolve
      ->add_option("--eval-grasps", evolve_options.eval_grasps, "Grasps per evaluated object per generation")
      ->capture_default_str();
  evolve->add_flag("!--no-baseline", evolve_options.kdtree_baseline, "Skip the kd-tree baseline evaluation");
  evolve->add_flag("--train-rstar", evolve_options.train_rstar,
                   "After the last generation, train R* on M*_E and write the R vs R* table (Fig. 9)");
  evolve->add_option("--table-grasps", evolve_options.table_grasps, "Grasps per object for the R vs R* table")
      ->capture_default_str();
  evolve
      ->add_option("--table-restart-memory", evolve_options.table_restart_memory,
                   "R vs R* table: each row's plans share a restart memory, restarts starting from it with "
                   "this probability (0: every plan from scratch)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  evolve
      ->add_option("--rstar-centroid-weight", evolve_options.forest.centroid_distance_weight,
                   "Weight (1/m) of the contacts' centroid distance r in R*'s input (C(gamma), w r)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  evolve
      ->add_option("--rstar-coverage-holdout", evolve_options.forest.coverage_holdout,
                   "Share of M*_E held out to set R*'s coverage threshold (0: on its training samples)")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  evolve
      ->add_option(
          "--rstar-adapt", evolve_options.rstar_adapt_experiences,
          "After the R vs R* table: experiences R* gathers (and learns) on each evaluation object it "
          "has fewer of, then the table again (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  evolve
      ->add_option("--rstar-candidates", evolve_options.rstar_candidates,
                   "Train R* this many times (seeds) and keep the model whose practice plans are fastest "
                   "relative to R's (1: one model, no practice)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  evolve
      ->add_option("--rstar-practice", evolve_options.rstar_practice_plans,
                   "Practice plans per evaluation object and R* candidate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  evolve
      ->add_option("--rstar-strongest", evolve_options.rstar_strongest_share,
                   "R* learns from this share of each object's experiences, the most stable (by Q1)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  evolve->add_option("--alpha", evolve_options.planner.search.alpha, "Weight of R in Q + alpha R")
      ->capture_default_str();
  evolve
      ->add_option("--time-limit", evolve_options.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  evolve->add_option("--seed", evolve_options.seed, "Seed")->capture_default_str();
  evolve->add_option("--out", evolve_options.out_dir, "Folder for the CSVs and plots")->capture_default_str();
  evolve->add_option("--cache", evolve_options.cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();

  std::vector<std::string> compare_runs;
  std::string compare_png = "new_samples_comparison.png";
  auto* compare = app.add_subcommand(
      "compare-evolutions", "Fig. 6 over several evolve --out folders: |S_n| per generation, one line each");
  compare->add_option("--runs", compare_runs, "evolve --out folders")->delimiter(',')->required();
  compare->add_option("--png", compare_png, "Output PNG")->capture_default_str();

  std::string contacts_file;
  grasping::GraspQualityOptions quality;
  auto* qual = app.add_subcommand("quality", "Ferrari-Canny Q1 of point contacts with friction (JSON)");
  qual->add_option("--contacts", contacts_file,
                   "JSON {\"contacts\": [{\"p\": [x,y,z], \"n\": [x,y,z]}...], \"com\": [x,y,z]}: metres, "
                   "outward normals")
      ->required();
  qual->add_option("--mu", quality.friction_coefficient, "Friction coefficient")->capture_default_str();
  qual->add_option("--edges", quality.cone_edges, "Friction pyramid edges")->capture_default_str();
  qual->add_option("--torque-scale", quality.torque_scale, "Torque scale lambda (1/m)")
      ->capture_default_str();
  qual->add_flag("--normalize-edges", quality.normalize_edges,
                 "Unit-length pyramid edges (default: unit normal part)");

  apps::SimulateSceneOptions sim_options;
  auto* simulate = app.add_subcommand("simulate-scene",
                                      "Render catalog objects standing on a table with a simulated Kinect v1 "
                                      "(noise model) and write a recording "
                                      "with ground truth");
  simulate->add_option("--objects", sim_options.objects, "Objects (catalog names)")
      ->delimiter(',')
      ->capture_default_str();
  simulate->add_option("--seed", sim_options.seed, "Seed of placement and sensor noise")
      ->capture_default_str();
  simulate->add_option("--out", sim_options.out_dir, "Recording folder to write")->capture_default_str();
  simulate
      ->add_option("--azimuths", sim_options.recording.azimuths, "Camera azimuths, radians (one frame each)")
      ->delimiter(',')
      ->capture_default_str();
  simulate->add_option("--distance", sim_options.recording.distance, "Camera distance to the scene, metres")
      ->capture_default_str();
  simulate
      ->add_option("--elevation", sim_options.recording.elevation,
                   "Camera elevation above the table, radians")
      ->capture_default_str();
  bool no_noise = false;
  simulate->add_flag("--no-noise", no_noise, "Render exact depth (no Kinect noise)");

  std::string source;
  apps::PerceiveOptions perceive_options;
  std::vector<std::string> library_objects;
  std::size_t frame_index = 0;
  std::string map_file;
  auto* perceive = app.add_subcommand("perceive",
                                      "Segment a tabletop frame, recognize library objects and their pose, "
                                      "build the scene OctoMap (JSON; camera "
                                      "frame, metres)");
  perceive->add_option("source", source, "A .pcd/.ply cloud, a recording folder, or a .bag file")->required();
  perceive->add_option("--json", json_file, "Also write the result to this file");
  perceive->add_option("--objects", library_objects, "Library objects to recognize (catalog names)")
      ->delimiter(',');
  auto* frame_opt = perceive->add_option("--frame", frame_index, "Only this frame of a multi-frame source");
  perceive->add_option("--topic", perceive_options.topic,
                       "ROS bag topic (default: the first PointCloud2 topic)");
  perceive->add_option("--map", map_file, "Write the scene OctoMap (.bt) of the first perceived frame");
  std::string cloud_unit;
  perceive->add_option("--unit", cloud_unit, "Unit of a .pcd/.ply cloud: m, cm or mm (default m)");

  apps::RunOptions run_options;
  auto* run_cmd = app.add_subcommand(
      "run",
      "Perceive a frame and plan a grasp on every object with the scene map in the collision check (JSON)");
  run_cmd->add_option("source", source, "A .pcd/.ply cloud, a recording folder, or a .bag file")->required();
  run_cmd->add_option("--hand", hand, "Bundled hand name or URDF path")->capture_default_str();
  run_cmd->add_option("--json", json_file, "Also write the result to this file");
  run_cmd->add_option("--objects", library_objects, "Library objects to recognize (catalog names)")
      ->delimiter(',');
  auto* run_frame_opt =
      run_cmd->add_option("--frame", frame_index, "Frame of a multi-frame source (default 0)");
  run_cmd->add_option("--topic", run_options.perceive.topic, "ROS bag topic");
  run_cmd->add_option("--unit", cloud_unit, "Unit of a .pcd/.ply cloud: m, cm or mm (default m)");
  run_cmd->add_option("--seed", run_options.seed, "Seed of the planner")->capture_default_str();
  run_cmd->add_option("--time-limit", run_options.planner.termination.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  run_cmd->add_flag("!--no-scene-collisions", run_options.scene_collisions,
                    "Ignore the table and the other objects when validating grasps");
  run_cmd->add_option("--cache", cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();

  if (argc > 1 && argv[1][0] != '-') {  // CLI11 would only say that a subcommand is required
    std::string known;
    bool found = false;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      found |= sub->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found)
      throw InvalidArgument(
          describeMismatch("tipgrasp", "a command (" + known + ")", "'" + std::string(argv[1]) + "'"));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every bad flag or value prints CLI11's message and exits 2, as bad input
    // does.
    return app.exit(e) == 0 ? 0 : 2;
  }

  auto write_json = [&](const std::string& text) {
    std::cout << text << "\n";
    if (json_file.empty()) return;
    std::ofstream out(json_file);
    if (!out)
      throw FileError(
          describeMismatch("--json " + json_file, "a writable file", "a path that cannot be opened"));
    out << text << "\n";
  };

  if (*fk) {
    const auto model = apps::loadHand(hand);
    const auto q = apps::parseNumberList(q_text, "--q");
    std::cout << formatJson(apps::forwardKinematicsReport(model, q)) << "\n";
  } else if (*describe) {
    std::cout << formatJson(apps::handDescription(apps::loadHand(hand))) << "\n";
  } else if (*qual) {
    std::cout << formatJson(apps::qualityReport(apps::readContactsFile(contacts_file), quality)) << "\n";
  } else if (*plan) {
    const auto obj =
        apps::loadObjectArgument(object, unit.empty() ? std::nullopt : std::optional<std::string>(unit));
    if (record && heuristic_choice.memory.empty())
      throw InvalidArgument(describeMismatch("plan --record", "a memory database (--memory DB)", "none"));
    const learning::PlanningSession session(apps::loadHand(hand), cache_dir, heuristic_choice);
    if (!alpha_given) planner_options.search.alpha = learning::defaultAlpha(heuristic_choice.kind);
    Rng rng(seed);
    const auto plan_result = session.plan(obj, session.hfts(obj), planner_options, rng);
    const auto& result = plan_result.result;
    auto report = apps::planReport(session, obj, plan_result, planner_options, seed);
    if (record)
      report["recorded_experience"] =
          result.found() ? Json(apps::recordExperience(heuristic_choice.memory, session.hand(), obj, result))
                         : Json(nullptr);
    write_json(formatJson(report));
    if (!scene_file.empty() && result.found())
      grasping::writeGraspScenePly(scene_file, obj, session.hand(), result.q, result.X_OH, result.contacts);
    return result.found() ? 0 : 1;
  } else if (*evolve) {
    const auto summary = apps::runEvolution(evolve_options, std::cout);
    std::cout << formatJson(summary) << "\n";
  } else if (*compare) {
    std::vector<std::filesystem::path> dirs(compare_runs.begin(), compare_runs.end());
    apps::writeNewSamplesComparison(dirs, compare_png);
    std::cout << compare_png << "\n";
  } else if (*simulate) {
    if (no_noise) sim_options.recording.noise.enabled = false;
    std::cout << formatJson(apps::simulateScene(sim_options)) << "\n";
  } else if (*perceive) {
    if (*frame_opt) perceive_options.frame = frame_index;
    if (!cloud_unit.empty()) perceive_options.cloud_unit_scale = grasping::unitScale(cloud_unit);
    perceive_options.map_file = map_file;
    const auto library = apps::loadObjectLibrary(library_objects);
    write_json(formatJson(apps::perceiveSource(source, library, perceive_options)));
  } else if (*run_cmd) {
    if (*run_frame_opt) run_options.perceive.frame = frame_index;
    if (!cloud_unit.empty()) run_options.perceive.cloud_unit_scale = grasping::unitScale(cloud_unit);
    const auto library = apps::loadObjectLibrary(library_objects);
    const learning::PlanningSession session(apps::loadHand(hand), cache_dir);
    write_json(formatJson(apps::runSource(source, session, library, run_options)));
  } else if (*demo) {
    const learning::PlanningSession session(apps::loadHand(hand), cache_dir);
    apps::runDemo(session, demo_options, std::cout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const tipgrasp::Error& e) {
    std::cerr << "tipgrasp: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tipgrasp: internal error: " << e.what() << "\n";
    return 3;
  }
}
