// The command line's contract for bad input: every bad flag value, unknown flag or refused option exits 2
// with one message that names the flag or option and the value that came; --help exits 0.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace {

using tipgrasp::test::cli;

struct BadCall {
  std::string args;
  std::vector<std::string> message_parts;  // each must appear in what the CLI printed to stderr
};

TEST(Cli, EveryBadFlagValueExitsTwoWithAMessageNamingItAndTheValue) {
  const std::vector<BadCall> calls = {
      {"plan --object ball --seed abc", {"--seed", "abc"}},
      {"plan --object ball --time-limit abc", {"--time-limit", "abc"}},
      {"plan --object ball --time-limit -1", {"termination.time_limit", "got -1"}},
      {"plan --object ball --alpha -2", {"search.alpha", "got -2"}},
      {"plan --object ball --heuristic oracle", {"--heuristic", "oracle"}},
      {"plan --object ball --bogus 3", {"--bogus"}},
      {"plan --object unicorn", {"unicorn"}},
      {"plan", {"--object"}},
      {"demo --grasps many", {"--grasps", "many"}},
      {"evolve --memory /tmp/x.db --generations ten", {"--generations", "ten"}},
      {"fk --q 0.1,abc", {"--q", "abc"}},
      {"quality --contacts /nonexistent/contacts.json", {"/nonexistent/contacts.json"}},
      {"nosuchcommand", {"nosuchcommand"}},
      {"execute --object box --pose 5,5,0", {"--pose", "off the table"}},
      {"execute --object box --pose 0.1,abc,0", {"--pose", "abc"}},
      {"execute --object box --pose 0.1,0.1", {"--pose", "2 numbers"}},
      {"execute --object box --executor robot", {"--executor", "robot"}},
      {"execute --object box --max-trials 0", {"--max-trials", "0"}},
      {"execute --object box --cell /nonexistent/cell.json", {"/nonexistent/cell.json"}},
      {"simulate-scene --objects box --move ball=0.1,0,0", {"--move", "'ball' is not among the objects"}},
      {"simulate-scene --objects box --move box=0.1,abc,0", {"--move", "'abc' is not a number"}},
      {"simulate-scene --objects box --move box=0.1,0", {"--move", "2 numbers"}},
      {"perceive " + std::string(TIPGRASP_DATA_DIR) + "/scenes/tabletop_b --track --frame 1",
       {"--track", "--frame 1"}},
      {"perceive " + std::string(TIPGRASP_DATA_DIR) + "/scenes/tabletop_b --model mug",
       {"--model", "NAME=PATH"}},
      {"perceive " + std::string(TIPGRASP_DATA_DIR) + "/scenes/tabletop_b --model mug=/nonexistent/mug.stl",
       {"--model mug", "/nonexistent/mug.stl"}},
  };
  for (const auto& c : calls) {
    const auto r = cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    for (const auto& part : c.message_parts)
      EXPECT_NE(r.err.find(part), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty() || r.out.find("{") == std::string::npos) << c.args << " printed a result:\n"
                                                                       << r.out;
  }
}

TEST(Cli, HelpExitsZero) {
  for (const std::string args : {"--help", "plan --help", "evolve --help"}) {
    const auto r = cli(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    EXPECT_NE(r.out.find("--"), std::string::npos) << args;
  }
}

}  // namespace
