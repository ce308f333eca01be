// `tipgrasp-cell`: every tipgrasp command, perception's, the executors' and the service's among them;
// `tipgrasp` runs the command lines it does not run itself here. Exit codes as tipgrasp's (main.cpp).
#include "commands/cell_commands.hpp"

int main(int argc, char** argv) {
  using namespace tipgrasp::apps::commands;
  return runCommandLine(
      argc, argv,
      [](CLI::App& app) {
        return std::vector<Command>{
            addFk(app),       addHand(app),   addQuality(app),           addPlan(app, &planAndExecute),
            addDemo(app),     addEvolve(app), addCompareEvolutions(app), addSimulateScene(app),
            addPerceive(app), addRun(app),    addExecute(app),           addHandCheck(app),
            addArmCheck(app), addServe(app)};
      },
      /*delegate_others=*/false);
}
