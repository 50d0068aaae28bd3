#pragma once
// Mass properties of a closed triangle mesh (uniform density). Internal to s2g_grasp.
#include <Eigen/Core>

#include "s2g/core/types.h"

namespace s2g::grasp::internal {

struct MassProperties {
  double volume = 0.0;                                   ///< m³
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();    ///< world frame
  Eigen::Matrix3d inertia_per_density = Eigen::Matrix3d::Zero();  ///< about the centroid, m⁵
  double max_radius = 0.0;  ///< largest distance from the centroid to a vertex
};

/// Throws core::Error when the volume is not positive (open or inside-out mesh).
MassProperties ComputeMassProperties(const core::TriangleMesh& mesh);

}  // namespace s2g::grasp::internal
