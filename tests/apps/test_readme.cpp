// The README shows examples/plan_grasp.cpp verbatim (the build compiles it and a test runs it), so the
// example a newcomer reads cannot drift from the code that is checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Readme, ShowsTheCompiledExampleVerbatimAndStaysShort) {
  const auto root = std::filesystem::path(TIPGRASP_DATA_DIR).parent_path();
  const std::string readme = readFile(root / "README.md"), example = readFile(root / "examples" / "plan_grasp.cpp");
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

// A clone needs nothing outside it: no file of the repository names the design notes, build notes or shared
// folder that the project started from.
TEST(Repository, NoFileReferesToFilesOutsideIt) {
  const auto root = std::filesystem::path(TIPGRASP_DATA_DIR).parent_path();
  const std::vector<std::string> outside = {"DESIGN.md", "BUILD-NOTES", "../shared", "shared/reference",
                                            "shared/datasets", "shared/paper"};
  int files = 0;
  for (auto it = std::filesystem::recursive_directory_iterator(root); it != std::filesystem::end(it); ++it) {
    const auto name = it->path().filename().string();
    if (it->is_directory() && (name == ".git" || name.rfind("build", 0) == 0 || name == "tipgrasp-demo")) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file() || it->file_size() > (1u << 20)) continue;
    const auto ext = it->path().extension().string();
    if (ext != ".cpp" && ext != ".hpp" && ext != ".md" && ext != ".txt" && ext != ".sh" && ext != ".py" &&
        ext != ".json" && ext != ".urdf" && name != "run")
      continue;
    ++files;
    const std::string text = readFile(it->path());
    if (it->path() == std::filesystem::path(__FILE__)) continue;  // this list itself
    for (const auto& o : outside)
      EXPECT_EQ(text.find(o), std::string::npos) << it->path().string() << " names " << o;
  }
  EXPECT_GT(files, 100);
}

}  // namespace
