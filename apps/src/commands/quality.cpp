// `tipgrasp quality`: Ferrari-Canny Q1 of given contacts.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"

namespace tipgrasp::apps::commands {

Command addQuality(CLI::App& app) {
  struct Args {
    std::string contacts;
    grasping::GraspQualityOptions quality;
  };
  auto a = std::make_shared<Args>();
  auto* qual = app.add_subcommand("quality", "Ferrari-Canny Q1 of point contacts with friction (JSON)");
  qual->add_option("--contacts", a->contacts,
                   "JSON {\"contacts\": [{\"p\": [x,y,z], \"n\": [x,y,z]}...], \"com\": [x,y,z]}: metres, "
                   "outward normals")
      ->required();
  qual->add_option("--mu", a->quality.friction_coefficient, "Friction coefficient")->capture_default_str();
  qual->add_option("--edges", a->quality.cone_edges, "Friction pyramid edges")->capture_default_str();
  qual->add_option("--torque-scale", a->quality.torque_scale, "Torque scale lambda (1/m)")
      ->capture_default_str();
  qual->add_flag("--normalize-edges", a->quality.normalize_edges,
                 "Unit-length pyramid edges (default: unit normal part)");
  return {qual, [a] {
            std::cout << formatJson(qualityReport(readContactsFile(a->contacts), a->quality)) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
