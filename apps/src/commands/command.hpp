#pragma once
// One tipgrasp command: each file of this folder adds its subcommand to the CLI11 app and returns what runs
// it once the command line is parsed (the exit code: 0 done, 1 an expected failure such as no grasp found).
// Bad input throws a tipgrasp::Error, which main() reports with exit code 2.
//
// Two executables share these files (docs/design.md "Executables"): `tipgrasp` runs the planning commands
// (fk, hand, quality, plan) without loading perception's or the executors' libraries, and hands every other
// command to `tipgrasp-cell`, which runs them all.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tipgrasp::apps::commands {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Thrown by a command of `tipgrasp` that needs what only `tipgrasp-cell` links (plan --executor): main()
/// then runs the same command line in `tipgrasp-cell`.
struct NeedsCellExecutable {};

struct PlanArgs;
/// plan --executor: plans with the arm and runs the pick (tipgrasp-cell's planAndExecute); null in
/// `tipgrasp`.
using PlanExecution = int (*)(const PlanArgs&);

Command addFk(CLI::App& app);
Command addHand(CLI::App& app);
Command addQuality(CLI::App& app);
Command addPlan(CLI::App& app, PlanExecution execute);

/// Prints `text` and, unless `file` is empty, writes it there too (FileError if it cannot).
void printAndWrite(const std::string& text, const std::string& file);

/// Runs the command line over the commands `add` registers. With `delegate_others`, a first argument that
/// names none of them (another command, --help, nothing) and a NeedsCellExecutable from a command run the
/// whole command line in the `tipgrasp-cell` next to this executable instead (exec: same process, same exit
/// code). Exit codes: 0 done, 1 an expected failure, 2 bad input, 3 an internal error.
int runCommandLine(int argc, char** argv, const std::function<std::vector<Command>(CLI::App&)>& add,
                   bool delegate_others);

}  // namespace tipgrasp::apps::commands
