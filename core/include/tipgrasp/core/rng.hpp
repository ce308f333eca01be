#pragma once
/// The one source of randomness: a seeded generator passed in by the caller, never global.
///
/// The engine is std::mt19937_64 (its output sequence is fixed by the C++ standard) and the distributions are
/// implemented here, so the same seed gives the same numbers with any standard library.

#include <cstdint>
#include <random>

namespace tipgrasp {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1), 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Uniform integer in [0, n); n > 0. Unbiased (rejection).
  std::uint64_t uniformIndex(std::uint64_t n);
  /// Standard normal (Marsaglia polar method).
  double normal();
  /// Gamma(shape, 1) for shape > 0 (Marsaglia and Tsang, 2000; shape < 1 by the boost U^(1/shape)).
  double gamma(double shape);
  /// Beta(a, b) for a, b > 0, as G_a / (G_a + G_b) of two gamma variates.
  double beta(double a, double b);
  /// A fresh seed for a child generator (for parallel or nested work).
  std::uint64_t nextSeed() { return engine_(); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace tipgrasp
