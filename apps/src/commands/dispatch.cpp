// runCommandLine: parses the command line over the registered commands, runs the one given, maps errors to
// exit codes, and (in `tipgrasp`) hands what it does not run itself to `tipgrasp-cell`.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps::commands {
namespace {

// The tipgrasp-cell executable in this executable's folder (/proc/self/exe: this one, wherever it was run
// from).
std::filesystem::path cellExecutable() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable (/proc/self/exe): " + ec.message());
  return self.parent_path() / "tipgrasp-cell";
}

// Replaces this process with tipgrasp-cell over the same arguments (argv[0] kept, so messages name
// `tipgrasp`); returns only if it cannot.
[[noreturn]] void runInCellExecutable(char** argv) {
  const auto cell = cellExecutable();
  ::execv(cell.c_str(), argv);
  throw std::runtime_error("cannot run " + cell.string() + ": " + std::strerror(errno));
}

int parseAndRun(int argc, char** argv, const std::vector<Command>& commands, CLI::App& app,
                bool delegate_others) {
  if (argc > 1 && argv[1][0] != '-') {  // CLI11 would only say that a subcommand is required
    std::string known;
    bool found = false;
    for (const auto& c : commands) {
      found |= c.app->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!found && delegate_others) runInCellExecutable(argv);
    if (!found)
      throw InvalidArgument(
          describeMismatch("tipgrasp", "a command (" + known + ")", "'" + std::string(argv[1]) + "'"));
  } else if (delegate_others) {
    runInCellExecutable(argv);  // --help and friends list every command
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

int runCommandLine(int argc, char** argv, const std::function<std::vector<Command>(CLI::App&)>& add,
                   bool delegate_others) {
  try {
    CLI::App app{"tipgrasp: fingertip grasp planning for multi-fingered hands (SI units: metres, radians)"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "Help for every subcommand");
    const std::vector<Command> commands = add(app);
    try {
      return parseAndRun(argc, argv, commands, app, delegate_others);
    } catch (const NeedsCellExecutable&) {
      runInCellExecutable(argv);
    }
  } catch (const Error& e) {
    std::cerr << "tipgrasp: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tipgrasp: internal error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace tipgrasp::apps::commands
