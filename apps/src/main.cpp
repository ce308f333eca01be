// The tipgrasp command line: registers one command per file of apps/src/commands/ and runs the one given.
// Exit codes: 0 done, 1 an expected failure (no grasp found), 2 bad input (a message on stderr says what was
// expected and what came), 3 an internal error.
#include <iostream>
#include <string>
#include <vector>

#include "commands/command.hpp"
#include "tipgrasp/core/error.hpp"

namespace {

using namespace tipgrasp::apps::commands;

int run(int argc, char** argv) {
  CLI::App app{"tipgrasp: fingertip grasp planning for multi-fingered hands (SI units: metres, radians)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  const std::vector<Command> commands = {
      addFk(app),       addHand(app),   addQuality(app),           addPlan(app),
      addDemo(app),     addEvolve(app), addCompareEvolutions(app), addSimulateScene(app),
      addPerceive(app), addRun(app),    addExecute(app),           addHandCheck(app),
      addArmCheck(app)};
  if (argc > 1 && argv[1][0] != '-') {  // CLI11 would only say that a subcommand is required
    std::string known;
    bool found = false;
    for (const auto& c : commands) {
      found |= c.app->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!found)
      throw tipgrasp::InvalidArgument(tipgrasp::describeMismatch("tipgrasp", "a command (" + known + ")",
                                                                 "'" + std::string(argv[1]) + "'"));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every bad flag or value prints CLI11's message and exits 2, as bad input
    // does.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& c : commands)
    if (*c.app) return c.run();
  return 2;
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
