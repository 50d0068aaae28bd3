#pragma once
// Robust statistics shared by the fits and the pipeline (internal to modeling).
#include <algorithm>
#include <cstddef>
#include <vector>

namespace s2g::modeling::internal {

/// The q-quantile (0..1) of v (nearest rank); 0 for an empty v.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

inline double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

/// Standard deviation of a normal distribution estimated from absolute deviations |d - centre|:
/// 1.4826 x their median (the MAD), insensitive to outliers.
inline double MadSigma(std::vector<double> abs_deviations) { return 1.4826 * Median(std::move(abs_deviations)); }

/// The extreme of v that ignores a few stray values: the k-th largest (high) or smallest (!high), with
/// k = 0.2% of the values and at least 3. A percentile would cut a fixed fraction of the extent instead
/// (1% of a 20 cm box is 2 mm).
inline double RobustExtreme(std::vector<double> v, bool high) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size(), std::max<std::size_t>(3, v.size() / 500));
  const std::size_t rank = high ? v.size() - k : k - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
  return v[rank];
}

}  // namespace s2g::modeling::internal
