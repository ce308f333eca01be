#include "tipgrasp/core/file_io.hpp"

#include <fstream>
#include <iterator>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp {

std::string readFileBytes(const std::filesystem::path& file, const std::string& what) {
  const std::string where = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw FileError(describeMismatch(where, "an existing " + what + " file", "no such file"));
  if (std::filesystem::is_directory(file, ec))
    throw FileError(describeMismatch(where, "a " + what + " file", "a directory"));
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw FileError(describeMismatch(where, "a readable " + what + " file", "a file that cannot be opened"));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in ? static_cast<std::streamoff>(in.tellg()) : -1;
  std::string bytes;
  if (size >= 0) {
    bytes.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    if (!in.read(bytes.data(), size))
      throw FileError(describeMismatch(where, "a readable " + what + " file", "a read error"));
  } else {  // a pipe or a device has no size: read to its end
    in.clear();
    bytes.assign(std::istreambuf_iterator<char>(in), {});
    if (in.bad()) throw FileError(describeMismatch(where, "a readable " + what + " file", "a read error"));
  }
  return bytes;
}

}  // namespace tipgrasp
