#pragma once
/// Seeded random numbers. No global random state anywhere in scan2grasp: every stochastic stage takes
/// an Rng (or a seed). The generator (xoshiro256**, seeded by SplitMix64) and the distributions are
/// our own, so the same seed gives the same numbers on every platform and standard library.
#include <cstdint>

namespace s2g::core {

class Rng {
 public:
  /// `stream` selects an independent sequence for the same seed (e.g. one per pixel or per trial), so
  /// parallel work stays deterministic whatever the thread count.
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);
  std::uint64_t NextU64();
  /// Uniform in [0, 1).
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n). Precondition n > 0.
  std::uint64_t UniformInt(std::uint64_t n);
  /// Standard normal N(0, 1) (Marsaglia polar method).
  double Normal();
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace s2g::core
