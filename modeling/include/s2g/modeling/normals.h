#pragma once
/// Surface normals from k nearest neighbours, as PCL's NormalEstimation computes them (the
/// neighbourhood's covariance, its smallest eigenvector, turned towards the viewpoint), with the
/// neighbours found on a uniform grid instead of a k-d tree.
#include <vector>

#include "s2g/core/types.h"

namespace s2g::modeling {

/// Normals of the points P.col(idx[i]) (3 x idx.size()) from each point's k nearest among them (itself
/// included); NaN where fewer than 3 points are given.
Eigen::Matrix3Xd EstimateNormals(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k,
                                 const Eigen::Vector3d& viewpoint);

}  // namespace s2g::modeling
