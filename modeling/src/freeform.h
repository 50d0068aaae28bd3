#pragma once
// The paper's fallback (Sec. IV, step iii): when no primitive explains a cluster plausibly, its
// visible surface is triangulated. Internal to modeling.
#include <vector>

#include "s2g/core/types.h"

namespace s2g::modeling::internal {

/// The triangulated surface of the scan points `scan_index` (indices into the organized `scan`) on
/// the image grid: every `stride`-th row and column, two triangles per grid cell whose corners all
/// belong to the cluster and whose edges are shorter than `max_edge_m` (no bridges over depth
/// jumps), facing the sensor. Open (the back side is not seen); empty for an unorganized scan.
core::TriangleMesh TriangulateOnGrid(const core::PointCloud& scan, const std::vector<int>& scan_index, int stride,
                                     double max_edge_m);

}  // namespace s2g::modeling::internal
