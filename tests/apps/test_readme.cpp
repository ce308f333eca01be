// The README shows examples/plan_grasp.cpp verbatim (the build compiles it and a test runs it), so the
// example a newcomer reads cannot drift from the code that is checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Readme, ShowsTheCompiledExampleVerbatimAndStaysShort) {
  const auto root = std::filesystem::path(TIPGRASP_DATA_DIR).parent_path();
  const std::string readme = readFile(root / "README.md"),
                    example = readFile(root / "examples" / "plan_grasp.cpp");
  ASSERT_FALSE(example.empty());
  EXPECT_NE(readme.find("```cpp\n" + example + "```"), std::string::npos)
      << "README.md's C++ example differs from examples/plan_grasp.cpp";
  std::size_t lines = 0;
  for (const char c : readme) lines += c == '\n';
  EXPECT_LE(lines, 150u);
  for (const char* doc : {"docs/design.md", "docs/cli.md", "bench/results/INDEX.md"}) {
    EXPECT_NE(readme.find(doc), std::string::npos) << doc;
    EXPECT_TRUE(std::filesystem::exists(root / doc)) << doc;
  }
}

}  // namespace
