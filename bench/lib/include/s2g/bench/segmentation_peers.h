#pragma once
/// Issue 6's two segmentation peers on a scan, as PCL users run them, each after a RANSAC support
/// plane (1 cm) whose inliers are the table: Euclidean clusters of the rest (2 cm, at least 200
/// points; the tutorial way), and supervoxels of the rest merged by LCCP (voxel 7.5 mm, seeds 3 cm,
/// normal importance 4, no colour, concavity tolerance 10 deg). The labels follow segments.pcd: per
/// scan point 0 none, 1 the table, 2.. the segments.
#include <cstdint>
#include <vector>

#include "s2g/core/types.h"

namespace s2g::bench {

std::vector<std::uint32_t> PclEuclideanSegments(const core::PointCloud& scan);
std::vector<std::uint32_t> PclLccpSegments(const core::PointCloud& scan);

}  // namespace s2g::bench
