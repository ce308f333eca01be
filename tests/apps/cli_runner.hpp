#pragma once
// Runs the tipgrasp binary (TIPGRASP_CLI) with arguments through the shell and returns its exit code and
// what it printed.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tipgrasp::test {

struct CliResult {
  int code = -1;
  std::string out, err;
};

/// `timeout_s` > 0: killed after that long (exit code 124), so that a hang fails the test.
inline CliResult cli(const std::string& args, int timeout_s = 0) {
  const auto dir = std::filesystem::temp_directory_path() / ("tipgrasp_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string limit = timeout_s > 0 ? "timeout -k 5 " + std::to_string(timeout_s) + " " : "";
  const std::string cmd = limit + std::string(TIPGRASP_CLI) + " " + args + " > " + (dir / "out").string() +
                          " 2> " + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream o, e;
  o << std::ifstream(dir / "out").rdbuf();
  e << std::ifstream(dir / "err").rdbuf();
  r.out = o.str();
  r.err = e.str();
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace tipgrasp::test
