// readFileBytes: every byte of a file, and each way a path is not a readable file named in the message.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/core/file_io.hpp"

namespace {

using tipgrasp::FileError;
using tipgrasp::readFileBytes;

// A fresh folder of its own under the system's temporary folder, removed at the end.
struct Scratch {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("tipgrasp_file_io_" + std::to_string(::getpid()));
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() { std::filesystem::remove_all(dir); }
};

std::string messageOf(const std::filesystem::path& file) {
  try {
    readFileBytes(file, "mesh");
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FileIo, ReadsEveryByteIncludingNulsAndAnEmptyFile) {
  const Scratch s;
  std::string bytes;
  for (int i = 0; i < 70000; ++i) bytes.push_back(static_cast<char>((i * 7919) % 256));
  std::ofstream(s.dir / "a.bin", std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(readFileBytes(s.dir / "a.bin", "mesh"), bytes);
  std::ofstream(s.dir / "empty.stl").close();
  EXPECT_EQ(readFileBytes(s.dir / "empty.stl", "mesh"), "");
}

TEST(FileIo, APipeIsReadToItsEnd) {
  // A named pipe reports no size: it is read until the writer closes it.
  const Scratch s;
  const auto fifo = s.dir / "cloud.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string text(100000, 'x');
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  const std::string got = readFileBytes(fifo, "cloud");
  writer.join();
  EXPECT_EQ(got, text);
}

TEST(FileIo, AMissingFileAFolderAndAnUnreadableFileAreNamedInTheMessage) {
  const Scratch s;
  EXPECT_EQ(messageOf(s.dir / "nope.stl"),
            (s.dir / "nope.stl").string() + ": expected an existing mesh file, got no such file");
  EXPECT_EQ(messageOf(s.dir), s.dir.string() + ": expected a mesh file, got a directory");
  const auto locked = s.dir / "locked.stl";
  std::ofstream(locked) << "solid x\nendsolid x\n";
  std::filesystem::permissions(locked, std::filesystem::perms::none);
  if (::geteuid() != 0) {  // root reads any file
    EXPECT_EQ(messageOf(locked),
              locked.string() + ": expected a readable mesh file, got a file that cannot be opened");
  }
}

}  // namespace
