// The tipgrasp command line. CLI11 lives in this one translation unit only (it is slow to compile).
#include <CLI/CLI.hpp>
#include <iostream>

#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"
#include "tipgrasp/core/error.hpp"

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

  auto* demo = app.add_subcommand("demo",
                                  "The main job on the bundled data: the SDH's description and its open "
                                  "configuration's fingertips (JSON)");
  demo->add_option("--hand", hand, "Bundled hand name or URDF path")->capture_default_str();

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
  } else if (*demo) {
    const auto model = apps::loadHand(hand);
    Json out = apps::handDescription(model);
    out["open_configuration_fk"] = apps::forwardKinematicsReport(model, model.openConfiguration());
    std::cout << formatJson(out) << "\n";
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
