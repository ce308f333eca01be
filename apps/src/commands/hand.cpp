// `tipgrasp hand`: a hand's joints, limits, mimic joints and fingertips.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"

namespace tipgrasp::apps::commands {

Command addHand(CLI::App& app) {
  auto hand = std::make_shared<std::string>("sdh");
  auto* describe =
      app.add_subcommand("hand", "Describe a hand: joints, limits, mimic joints, fingertips (JSON)");
  describe->add_option("--hand", *hand, "Bundled hand name or URDF path")->capture_default_str();
  return {describe, [hand] {
            std::cout << formatJson(handDescription(loadHand(*hand))) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
