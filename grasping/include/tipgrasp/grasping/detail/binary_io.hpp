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

/// A checksum of large files: FNV-1a's step over 8-byte words in four independent lanes, then the lanes and
/// the tail bytes by fnv1a (one multiply per 8 bytes instead of per byte).
inline std::uint64_t wordChecksum(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  std::uint64_t lane[4] = {kFnvOffsetBasis, kFnvOffsetBasis ^ 1, kFnvOffsetBasis ^ 2, kFnvOffsetBasis ^ 3};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 4; ++k) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * k, 8);
      lane[k] = (lane[k] ^ w) * kPrime;
    }
  std::uint64_t h = fnv1a(lane, sizeof(lane));
  return fnv1a(p + i, n - i, h ^ n);
}

/// Which checksum a file or blob carries: fnv1a (every blob and cache written before wordChecksum, and
/// small ones) or wordChecksum (large caches that say so in their format version).
enum class Checksum { Fnv1a, Words };

inline std::uint64_t checksumOf(Checksum kind, const void* data, std::size_t n) {
  return kind == Checksum::Words ? wordChecksum(data, n) : fnv1a(data, n);
}

class BinaryWriter {
 public:
  explicit BinaryWriter(Checksum checksum = Checksum::Fnv1a) : checksum_(checksum) {}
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
    const std::uint64_t sum = checksumOf(checksum_, buf_.data(), buf_.size());
    put(sum);
    return std::move(buf_);
  }
  /// Appends the checksum and writes atomically (temp file + rename). Returns false on failure.
  bool commit(const std::filesystem::path& file) {
    const std::uint64_t sum = checksumOf(checksum_, buf_.data(), buf_.size());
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
  Checksum checksum_;
  std::vector<char> buf_;
};

class BinaryReader {
 public:
  /// Reads the whole file (one read) and verifies the trailing checksum; ok() is false if absent or corrupt.
  explicit BinaryReader(const std::filesystem::path& file, Checksum checksum = Checksum::Fnv1a)
      : checksum_(checksum) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in) return;
    const std::streamoff size = in.tellg();
    if (size <= 0) return;
    buf_.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    if (!in.read(buf_.data(), size)) return;
    verify();
  }
  /// Verifies bytes made by BinaryWriter::finish().
  explicit BinaryReader(std::vector<char> bytes, Checksum checksum = Checksum::Fnv1a)
      : checksum_(checksum), buf_(std::move(bytes)) {
    verify();
  }
  bool ok() const { return ok_; }
  template <class T>
  bool get(T& v) {
    return getBytes(&v, sizeof(T));
  }
  bool getBytes(void* out, std::size_t n) {
    if (!ok_ || n > buf_.size() - pos_) return ok_ = false;
    if (n == 0) return true;  // `out` may then be null (an empty vector's data()), which memcpy must not get
    std::memcpy(out, buf_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool atEnd() const { return pos_ == buf_.size(); }
  /// Bytes not read yet: a count read from the data is checked against it before anything is allocated.
  std::size_t remaining() const { return buf_.size() - pos_; }

 private:
  void verify() {
    if (buf_.size() < sizeof(std::uint64_t)) return;
    std::uint64_t sum;
    std::memcpy(&sum, buf_.data() + buf_.size() - sizeof(sum), sizeof(sum));
    buf_.resize(buf_.size() - sizeof(sum));
    ok_ = checksumOf(checksum_, buf_.data(), buf_.size()) == sum;
  }
  Checksum checksum_ = Checksum::Fnv1a;
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  bool ok_ = false;
};

}  // namespace tipgrasp::grasping::detail
