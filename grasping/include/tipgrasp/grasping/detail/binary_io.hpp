#pragma once
// Small helpers for the binary cache files (internal): a checksummed writer and a bounds-checked reader.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tipgrasp/core/hash.hpp"

namespace tipgrasp::grasping::detail {

using tipgrasp::fnv1a;

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    putBytes(&v, sizeof(T));
  }
  // resize + memcpy rather than insert: gcc 12 at -O3 warns falsely (-Wstringop-overflow) on vector::insert.
  void putBytes(const void* data, std::size_t n) {
    if (n == 0) return;
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, data, n);
  }
  /// Appends the checksum and returns the bytes (for a database blob); the writer is spent.
  std::vector<char> finish() {
    const std::uint64_t sum = fnv1a(buf_.data(), buf_.size());
    put(sum);
    return std::move(buf_);
  }
  /// Appends the checksum and writes atomically (temp file + rename). Returns false on failure.
  bool commit(const std::filesystem::path& file) {
    const std::uint64_t sum = fnv1a(buf_.data(), buf_.size());
    put(sum);
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    const auto tmp = file.string() + ".tmp" + std::to_string(reinterpret_cast<std::uintptr_t>(this));
    {
      std::ofstream out(tmp, std::ios::binary);
      if (!out) return false;
      out.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
      if (!out) return false;
    }
    std::filesystem::rename(tmp, file, ec);
    if (ec) std::filesystem::remove(tmp, ec);
    return !ec;
  }

 private:
  std::vector<char> buf_;
};

class BinaryReader {
 public:
  /// Reads the whole file and verifies the trailing checksum; ok() is false if absent or corrupt.
  explicit BinaryReader(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return;
    buf_.assign(std::istreambuf_iterator<char>(in), {});
    verify();
  }
  /// Verifies bytes made by BinaryWriter::finish().
  explicit BinaryReader(std::vector<char> bytes) : buf_(std::move(bytes)) { verify(); }
  bool ok() const { return ok_; }
  template <class T>
  bool get(T& v) {
    return getBytes(&v, sizeof(T));
  }
  bool getBytes(void* out, std::size_t n) {
    if (!ok_ || n > buf_.size() - pos_) return ok_ = false;
    std::memcpy(out, buf_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool atEnd() const { return pos_ == buf_.size(); }

 private:
  void verify() {
    if (buf_.size() < sizeof(std::uint64_t)) return;
    std::uint64_t sum;
    std::memcpy(&sum, buf_.data() + buf_.size() - sizeof(sum), sizeof(sum));
    buf_.resize(buf_.size() - sizeof(sum));
    ok_ = fnv1a(buf_.data(), buf_.size()) == sum;
  }
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  bool ok_ = false;
};

}  // namespace tipgrasp::grasping::detail
