// `tipgrasp compare-evolutions`: Fig. 6 over several evolve runs.
#include <iostream>
#include <memory>

#include "cell_commands.hpp"
#include "tipgrasp/apps/evolve_commands.hpp"

namespace tipgrasp::apps::commands {

Command addCompareEvolutions(CLI::App& app) {
  struct Args {
    std::vector<std::string> runs;
    std::string png = "new_samples_comparison.png";
  };
  auto a = std::make_shared<Args>();
  auto* compare = app.add_subcommand(
      "compare-evolutions", "Fig. 6 over several evolve --out folders: |S_n| per generation, one line each");
  compare->add_option("--runs", a->runs, "evolve --out folders")->delimiter(',')->required();
  compare->add_option("--png", a->png, "Output PNG")->capture_default_str();
  return {compare, [a] {
            writeNewSamplesComparison(std::vector<std::filesystem::path>(a->runs.begin(), a->runs.end()),
                                      a->png);
            std::cout << a->png << "\n";
            return 0;
          }};
}

}  // namespace tipgrasp::apps::commands
