#pragma once
// The paper's fallback (Sec. IV, step iii): when no primitive explains a cluster plausibly, its
// visible surface is triangulated. Internal to modeling.
#include <vector>

#include "s2g/core/types.h"
#include "s2g/modeling/fitting.h"

namespace s2g::modeling::internal {

/// The triangulated surface of the scan points `scan_index` (indices into the organized `scan`) on
/// the image grid: every `stride`-th row and column, two triangles per grid cell whose corners all
/// belong to the cluster and whose edges are shorter than `max_edge_m` (no bridges over depth
/// jumps), facing the sensor. Open (the back side is not seen); empty for an unorganized scan.
core::TriangleMesh TriangulateOnGrid(const core::PointCloud& scan, const std::vector<int>& scan_index, int stride,
                                     double max_edge_m);

/// The same for points without an image grid (an unorganized scan): PCL's greedy projection
/// triangulation (the "greedy projection") of `points.p.col(idx[k])` with their normals,
/// thinned first to one point per cube of `stride` x their median nearest-neighbour spacing (the
/// grid's density at that stride); no edge longer than `max_edge_m`. Each face turned to agree with
/// its corners' normals. Open; empty when fewer than 3 points are left.
core::TriangleMesh TriangulatePoints(const OrientedPoints& points, const std::vector<int>& idx, int stride,
                                     double max_edge_m);

/// TriangulateOnGrid on an organized scan, else TriangulatePoints (`points` are the scan's points
/// `scan_index[k]`, with normals).
core::TriangleMesh TriangulateSurface(const core::PointCloud& scan, const std::vector<int>& scan_index,
                                      const OrientedPoints& points, const std::vector<int>& idx, int stride,
                                      double max_edge_m);

}  // namespace s2g::modeling::internal
