// `tipgrasp`: the planning commands (fk, hand, quality, plan), started without perception's or the
// executors' libraries; every other command line runs in `tipgrasp-cell` (main_cell.cpp).
// Exit codes: 0 done, 1 an expected failure (no grasp found), 2 bad input (a message on stderr says what was
// expected and what came), 3 an internal error, 4 a device stopped the motion.
#include "commands/command.hpp"

int main(int argc, char** argv) {
  using namespace tipgrasp::apps::commands;
  return runCommandLine(
      argc, argv,
      [](CLI::App& app) {
        return std::vector<Command>{addFk(app), addHand(app), addQuality(app), addPlan(app, nullptr)};
      },
      /*delegate_others=*/true);
}
