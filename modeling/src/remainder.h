#pragma once
// The remainder beside a primitive (internal to modeling): the paper's hierarchical loop ends by
// triangulating "the remaining free form surfaces" (Sec. IV, step iii), such as a teapot's handle and
// spout beside its surface of revolution. Issue 6 (Build 7) completes them: the triangulated parts
// are mirrored about the object's best plane of symmetry perpendicular to the support when the mirror
// passes the free-space verification; otherwise they are left open, and flagged.
#include <optional>
#include <vector>

#include "candidates.h"
#include "s2g/core/rng.h"
#include "s2g/modeling/free_space.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling::internal {

struct RemainderInput {
  const Candidate& model;              ///< the object's chosen primitive
  const OrientedPoints& points;        ///< its cluster
  const std::vector<int>& scan_index;  ///< each point's index in the scan
  const core::PointCloud& scan;        ///< organized: the parts are triangulated on its image grid (TriangulateSurface)
  const core::Plane& support;
  double threshold_m;           ///< the cluster's inlier threshold
  const FreeSpace* free_space;  ///< null: the mirror cannot be verified, the parts stay open
  int stride;                   ///< mesh density: every stride-th pixel (TriangulateOnGrid)
  double max_edge_m;            ///< no triangle edge longer (no bridges over depth jumps)
};

struct Remainder {
  std::vector<RemainderPart> parts;
  std::vector<int> points;     ///< the parts' points (into RemainderInput::points)
  core::TriangleMesh mesh;     ///< all parts, and their mirror images when the mirror was accepted
  std::optional<Mirror> mirror;  ///< the best plane of symmetry, when the scan could verify one
};

/// The points off the model (more than kRemainderDistance thresholds from its surface, and outside
/// it) that form parts of at least kRemainderMinPoints (Euclidean, kRemainderGapM), triangulated; and
/// the object's best plane of symmetry (SymmetryPlanes, by the median distance of the mirrored points
/// to the observed ones), whose mirror image completes them when it passes the free-space check.
/// Empty when there are no parts.
Remainder ModelRemainder(const RemainderInput& input, core::Rng& rng);

/// The planes of symmetry of a model that are perpendicular to the support (normal `up`): for a
/// cylinder or a surface of revolution, the planes through its axis (every kMirrorStepDeg, and the one
/// through `towards`); for a box, its two vertical mid-planes; none for other models.
std::vector<core::Plane> SymmetryPlanes(const ObjectParams& model, const Eigen::Vector3d& up, const Eigen::Vector3d& towards);

/// The mesh mirrored about a plane, its faces turned so that they still face outwards.
core::TriangleMesh Mirrored(const core::TriangleMesh& mesh, const core::Plane& plane);

}  // namespace s2g::modeling::internal
