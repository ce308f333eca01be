#pragma once
// Deterministic data parallelism: work is cut into fixed blocks whatever the number of cores, and callers
// reduce the blocks' partial results in block order, so results never depend on scheduling.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>

namespace tipgrasp::learning::detail {

/// Number of blocks of `block` items covering n items.
inline std::size_t numBlocks(std::size_t n, std::size_t block) {
  return (n + block - 1) / block;
}

/// fn(block_index, begin, end) for every block, on all cores.
template <class Fn>
void forEachBlock(std::size_t n, std::size_t block, Fn&& fn) {
  const std::size_t blocks = numBlocks(n, block);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, blocks, 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b) fn(b, b * block, std::min(n, (b + 1) * block));
      },
      tbb::simple_partitioner());
}

/// fn(i) for i in [0, n), on all cores (one task per item).
template <class Fn>
void forEachIndex(std::size_t n, Fn&& fn) {
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { fn(i); });
}

}  // namespace tipgrasp::learning::detail
