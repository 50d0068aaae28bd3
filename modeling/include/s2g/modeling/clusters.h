#pragma once
/// Euclidean clustering of point sets (the clusters of the single-view modeling paper's Sec. IV-B).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace s2g::modeling {

/// The connected components of the points of P (columns idx) where two points closer than
/// `tolerance` are connected, as PCL's EuclideanClusterExtraction finds them: largest first (ties:
/// the smaller first index), each sorted, those outside [min_size, max_size] dropped. In a grid of
/// cells tolerance / sqrt(3) wide every cell is connected within itself, so only pairs of nearby cells
/// not yet joined are searched for one close pair of points: near linear time on dense scans, where a
/// radius search returns hundreds of neighbours per point.
std::vector<std::vector<int>> EuclideanClusters(const Eigen::Matrix3Xd& P, const std::vector<int>& idx,
                                                double tolerance, std::size_t min_size, std::size_t max_size);

}  // namespace s2g::modeling
