#pragma once
// The fraction of a model's surface that the scan observed (internal to modeling): ModeledObject::
// visible_fraction of the autonomous and the supervised modellers.
#include <Eigen/Core>
#include <cstdint>

#include "s2g/core/mesh.h"

namespace s2g::modeling::internal {

/// The fraction of 2000 points sampled on the mesh (seeded) within `radius` of an observed point.
double VisibleFraction(const core::TriangleMesh& mesh, const Eigen::Matrix3Xd& observed, double radius, std::uint64_t seed);

}  // namespace s2g::modeling::internal
