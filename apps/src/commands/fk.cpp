// `tipgrasp fk`: forward kinematics of the hand at given joints.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "tipgrasp/apps/grasp_commands.hpp"
#include "tipgrasp/apps/hand_commands.hpp"

namespace tipgrasp::apps::commands {

Command addFk(CLI::App& app) {
  struct Args {
    std::string hand = "sdh", q;
  };
  auto a = std::make_shared<Args>();
  auto* fk = app.add_subcommand(
      "fk", "Forward kinematics: fingertip points and pad normals in the hand frame (JSON)");
  fk->add_option("--hand", a->hand, "Bundled hand name or URDF path (with its <stem>.hand.json sidecar)")
      ->capture_default_str();
  fk->add_option("--q", a->q,
                 "Actuated joint values in radians, comma-separated (hand order; see `tipgrasp hand`)")
      ->required();
  return {fk, [a] {
            const auto model = loadHand(a->hand);
            std::cout << formatJson(forwardKinematicsReport(model, parseNumberList(a->q, "--q"))) << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
