#pragma once
/// The convex hull of a point set as a closed, outward-oriented triangle mesh (Qhull), e.g. of the
/// points a sensor saw of an object: the naive "hull" model of the grasp-transfer benchmark.
#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// Fails (Qhull's message) on fewer than 4 points or a flat set.
core::Result<core::TriangleMesh> ConvexHullMesh(const Eigen::Matrix3Xd& points);

}  // namespace s2g::grasp
