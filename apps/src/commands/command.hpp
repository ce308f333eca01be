#pragma once
// One tipgrasp command: each file of this folder adds its subcommand to the CLI11 app and returns what runs
// it once the command line is parsed (the exit code: 0 done, 1 an expected failure such as no grasp found).
// Bad input throws a tipgrasp::Error, which main() reports with exit code 2.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace tipgrasp::apps::commands {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command addFk(CLI::App& app);
Command addHand(CLI::App& app);
Command addQuality(CLI::App& app);
Command addPlan(CLI::App& app);
Command addDemo(CLI::App& app);
Command addEvolve(CLI::App& app);
Command addCompareEvolutions(CLI::App& app);
Command addSimulateScene(CLI::App& app);
Command addPerceive(CLI::App& app);
Command addRun(CLI::App& app);
Command addExecute(CLI::App& app);

/// Prints `text` and, unless `file` is empty, writes it there too (FileError if it cannot).
void printAndWrite(const std::string& text, const std::string& file);

}  // namespace tipgrasp::apps::commands
