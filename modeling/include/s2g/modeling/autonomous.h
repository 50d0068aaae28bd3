#pragma once
/// The autonomous single-view modeling pipeline (the single-view modeling paper, Sec. III-IV, in its
/// first, minimal form): normals, support plane, large structural planes, Euclidean clusters above
/// the support, and per cluster the better of a cylinder and an oriented box standing on the support,
/// completed to closed primitives.
#include "s2g/core/rng.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling {

struct AutonomousOptions {
  std::uint64_t seed = 0;
  int normal_neighbours = 30;        ///< k nearest neighbours for PCL normal estimation
  double support_threshold_m = 0.01; ///< support plane RANSAC inlier distance
  /// The up direction (against gravity) in the cloud's frame: world +z for s2g scans; for clouds in a
  /// camera frame, e.g. -y for a level camera (x right, y down, z forward).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double support_max_tilt_deg = 15;  ///< the support is horizontal (normal within this of `up`)
  /// Points this far above the support belong to objects (below: to the support).
  double above_support_m = 0.008;
  double cluster_tolerance_m = 0.015;  ///< Euclidean clustering distance
  int min_cluster_points = 150;
  int max_cluster_points = 400000;
  /// A plane among the non-support points is world structure (a wall), not an object, when its
  /// inliers span at least this much in both directions.
  double structure_plane_min_extent_m = 0.5;
  int structure_plane_min_points = 3000;
  /// Fit inlier threshold = max(this, 3 x the noise measured on the support plane).
  double min_inlier_threshold_m = 0.005;
  core::Status Validate() const;
};

struct ModelingResult {
  WorldModel world;
  core::PointCloud segments;  ///< the input cloud with label = segment (same size and order)
  double noise_sigma_m = 0.0; ///< robust residual of the support plane
  double seconds = 0.0;
  core::Status status;
};

/// Models a scan (organized or not, NaN = no return; `options.up` is up).
ModelingResult ModelScan(const core::PointCloud& scan, const AutonomousOptions& options);

}  // namespace s2g::modeling
