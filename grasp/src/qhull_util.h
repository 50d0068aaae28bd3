#pragma once
// Reentrant Qhull (libqhull_r) behind an Eigen interface. Internal to s2g_grasp.
#include <Eigen/Core>
#include <string>

#include "s2g/core/status.h"

namespace s2g::grasp::internal {

struct HullSummary {
  /// Smallest signed distance from the origin to a facet plane, measured inwards
  /// (min over facets of -offset; positive when the origin is strictly inside the hull).
  double min_inner_distance = 0.0;
  double volume = 0.0;  ///< hull volume (content) in the points' dimension
  int num_facets = 0;
  core::Status status;  ///< fails with Qhull's own message
};

/// Convex hull of the columns of `points` (dim × n, dim ≥ 2, n ≥ dim + 1).
HullSummary ComputeHull(const Eigen::MatrixXd& points);

}  // namespace s2g::grasp::internal
