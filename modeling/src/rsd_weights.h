#pragma once
// The box fit's use of the RSD's minimal radius (internal to modeling): the paper's Sec. III-B, "for
// fitting boxes points with very high estimated minimal radius are preferred [...]. We incorporated
// this preference in the random sampling step for each model fitting algorithm."
#include <algorithm>
#include <cmath>
#include <vector>

#include "s2g/core/rng.h"

namespace s2g::modeling::internal {

/// A minimal radius as a share of the plane cap, in [0, 1]: 1 on a plane (capped), near 0 on an edge
/// or in noise; 0 where the RSD had no neighbour (NaN). The box fit's sampling preference and inlier
/// weight (Sec. IV-C: inliers "weighted by the size of their minimal radius").
inline double CapShare(double r_min, double cap) { return std::isfinite(r_min) ? std::clamp(r_min / cap, 0.0, 1.0) : 0.0; }

/// Draws indices 0..n-1 with probability proportional to their weights (non-negative), by bisection in
/// their running sum; uniformly when every weight is 0.
class WeightedPick {
 public:
  explicit WeightedPick(const std::vector<double>& weights) : sum_(weights.size()) {
    double s = 0;
    for (std::size_t i = 0; i < weights.size(); ++i) sum_[i] = s += weights[i];
  }
  std::size_t Pick(core::Rng& rng) const {
    const double total = sum_.empty() ? 0.0 : sum_.back();
    if (!(total > 0)) return rng.UniformInt(sum_.size());
    const double u = rng.Uniform() * total;
    const auto it = std::upper_bound(sum_.begin(), sum_.end(), u);
    return std::min<std::size_t>(static_cast<std::size_t>(it - sum_.begin()), sum_.size() - 1);
  }

 private:
  std::vector<double> sum_;
};

}  // namespace s2g::modeling::internal
