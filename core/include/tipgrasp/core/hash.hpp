#pragma once
/// 64-bit FNV-1a: the content hash that keys every on-disk cache (hand models, objects, HFTS, kd-trees).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tipgrasp {

inline constexpr std::uint64_t kFnvOffsetBasis = 1469598103934665603ULL;

/// Folds `n` bytes at `data` into the running hash `h`.
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnvOffsetBasis) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

inline std::uint64_t fnv1a(std::string_view s, std::uint64_t h = kFnvOffsetBasis) {
  return fnv1a(s.data(), s.size(), h);
}

}  // namespace tipgrasp
