#pragma once
// A fresh folder under the system temp folder for one test, removed with everything in it at scope exit.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace tipgrasp::test {

class TempDir {
 public:
  /// `tag` names the folder (with the process id, so that parallel test processes do not meet).
  explicit TempDir(const std::string& tag = "dir")
      : path_(std::filesystem::temp_directory_path() /
              ("tipgrasp_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace tipgrasp::test
