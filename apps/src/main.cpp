// The tipgrasp command line. CLI11 lives in this one translation unit only (it is slow to compile).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <optional>

#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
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
  plan->add_option("--time-limit", planner_options.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  plan->add_option("--alpha", planner_options.alpha, "Weight of reachability R in Q + alpha R")
      ->capture_default_str();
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
  demo->add_option("--time-limit", demo_options.planner.time_limit, "Budget per plan, seconds")
      ->capture_default_str();
  demo->add_option("--alpha", demo_options.planner.alpha, "Weight of reachability R")->capture_default_str();
  demo->add_option("--out", demo_options.out_dir, "Folder for scene PLYs and demo.json")
      ->capture_default_str();
  demo->add_option("--cache", cache_dir, "Cache folder for the kd-tree and HFTS files")
      ->capture_default_str();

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

  CLI11_PARSE(app, argc, argv);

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
    const apps::PlanningSession session(hand, cache_dir);
    Rng rng(seed);
    const auto result = session.planner().plan(obj, session.hfts(obj), planner_options, rng);
    const std::string text = formatJson(apps::planReport(session, obj, result, planner_options, seed));
    std::cout << text << "\n";
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      if (!out)
        throw FileError(
            describeMismatch("--json " + json_file, "a writable file", "a path that cannot be opened"));
      out << text << "\n";
    }
    if (!scene_file.empty() && result.found())
      grasping::writeGraspScenePly(scene_file, obj, session.hand(), result.q, result.X_OH, result.contacts);
    return result.found() ? 0 : 1;
  } else if (*demo) {
    const apps::PlanningSession session(hand, cache_dir);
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
