#pragma once
// Reentrant Qhull (libqhull_r) behind an Eigen interface. Internal to s2g_grasp.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::grasp::internal {

struct HullSummary {
  /// Smallest signed distance from the origin to a facet plane, measured inwards
  /// (min over facets of -offset; positive when the origin is strictly inside the hull).
  double min_inner_distance = 0.0;
  double volume = 0.0;  ///< hull volume (content) in the points' dimension, when asked for
  int num_facets = 0;
  core::Status status;  ///< fails with Qhull's own message
};

/// Convex hull of the columns of `points` (dim × n, dim ≥ 2, n ≥ dim + 1); its volume too when
/// `volume` is set.
HullSummary ComputeHull(const Eigen::MatrixXd& points, bool volume);

/// Facets of a 3-D convex hull (Qhull, triangulated): outward unit normals ν and offsets δ with
/// ν·x <= δ inside, and each pair of facets that share an edge.
struct Hull3Facets {
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  std::vector<std::pair<int, int>> edges;  ///< indices into normals, one pair per shared edge
  core::Status status;
};
Hull3Facets ComputeHull3Facets(const Eigen::Matrix3Xd& points);

}  // namespace s2g::grasp::internal
