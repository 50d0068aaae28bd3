#pragma once
// The k nearest neighbours of every point of a set, found on a uniform grid (internal to modeling):
// one search shared by the normals, the outlier removal and the MLS smoothing.
#include <Eigen/Core>
#include <vector>

namespace s2g::modeling::internal {

struct KNearest {
  std::size_t k = 0;                 // neighbours per point: min(k asked, points)
  std::vector<int> index;            // k per point: positions in the indexed list, nearest first (the point itself among them)
  std::vector<double> squared_distance;  // beside index
  const int* Of(std::size_t q) const { return index.data() + q * k; }
  const double* SquaredOf(std::size_t q) const { return squared_distance.data() + q * k; }
};

/// The k nearest of each point P.col(idx[q]) among the points P.col(idx[m]) (itself included); empty
/// (k = 0) when fewer than 2 points are given.
KNearest FindKNearest(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k);

}  // namespace s2g::modeling::internal
