#pragma once
// What every fuzz target shares: the input as text or split into files, a scratch folder of its own, and
// the rule that bad input is refused with a tipgrasp::Error (anything else escaping is a finding).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::fuzz {

/// Separates the files of one input ("recording.json", then a depth PNG, ...); a seed file is its parts
/// joined by it (scripts in fuzz/make_seeds.py).
inline constexpr std::string_view kPartSeparator = "\n--tipgrasp-fuzz-part--\n";

/// The input cut at each kPartSeparator (one part if it has none).
inline std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t at = all.find(kPartSeparator, begin);
    parts.emplace_back(all.substr(begin, at == std::string_view::npos ? std::string_view::npos : at - begin));
    if (at == std::string_view::npos) return parts;
    begin = at + kPartSeparator.size();
  }
}

/// A folder of this process's own under /dev/shm (RAM) or the temporary directory, emptied on each call.
inline std::filesystem::path scratchFolder() {
  static const std::filesystem::path folder = [] {
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    return base / ("tipgrasp_fuzz_" + std::to_string(::getpid()));
  }();
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

/// Writes `bytes` to `file` (its folder created).
inline void writeFile(const std::filesystem::path& file, std::string_view bytes) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Runs `parse`; a `Refusal` (tipgrasp::Error unless said) is the refusal with a message that the parsers
/// promise, so it is caught (its message must not be empty); any other exception propagates and libFuzzer
/// reports it.
template <typename Refusal = Error, typename Parse>
void refusedOrParsed(Parse&& parse) {
  try {
    parse();
  } catch (const Refusal& e) {
    if (std::string_view(e.what()).empty()) __builtin_trap();
  }
}

}  // namespace tipgrasp::fuzz
