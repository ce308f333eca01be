#pragma once
// Shared helpers for the kinematics tests: bundled model paths and throw-away hand files.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tipgrasp/kinematics/hand_model.hpp"

namespace tipgrasp::test {

inline std::filesystem::path sdhUrdf() {
  return std::filesystem::path(TIPGRASP_DATA_DIR) / "hands/sdh/sdh.urdf";
}
inline std::filesystem::path fourFingerUrdf() {
  return std::filesystem::path(TIPGRASP_TEST_DATA_DIR) / "hands/four_finger/four_finger.urdf";
}

inline const kinematics::HandModel& sdh() {
  static const kinematics::HandModel model = kinematics::HandModel::fromUrdfFile(sdhUrdf());
  return model;
}
inline const kinematics::HandModel& fourFinger() {
  static const kinematics::HandModel model = kinematics::HandModel::fromUrdfFile(fourFingerUrdf());
  return model;
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A fresh folder under the system temp dir, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("tipgrasp_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Expects `f` to throw E with a message containing every string in `needles`.
template <class E, class F>
void expectThrowWith(F&& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    const std::string m = e.what();
    for (const auto& n : needles)
      EXPECT_NE(m.find(n), std::string::npos) << "message: " << m << "\nlacks: " << n;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

}  // namespace tipgrasp::test
