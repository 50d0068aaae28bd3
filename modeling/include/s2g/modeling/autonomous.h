#pragma once
/// The autonomous single-view modeling pipeline (the single-view modeling paper, Sec. III-IV), as
/// named stages: up (given or detected), support plane and its noise by range, shelves (more
/// horizontal supports), large structural planes, normals and Euclidean clusters above the supports
/// (each standing on the nearest below it), each cluster's statistical outliers
/// removed (preprocess.h; its MLS and the veiling-point filter are options, off by default), per
/// cluster the registered candidates (box and cylinder standing on the support, surface of
/// revolution; their sampling and inliers weighted by each point's minimal radius, the RSD of rsd.h)
/// verified against the free space the sensor saw, pieces joined where one model explains them,
/// stacks split at inner faces, touching objects cut at the folds between them, and the choice (or the
/// triangulated points when nothing explains them), with what the chosen primitive does not explain
/// (a handle, a spout) triangulated beside it and mirrored about the object's plane of symmetry when
/// the mirror passes the free-space check (remainder.h).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/preprocess.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling {

struct AutonomousOptions {
  std::uint64_t seed = 0;
  /// Veiling points: dropped where the neighbours lie within this angle of the ray (JumpEdgePoints;
  /// 10 deg: surfaces seen at more than 80 deg from their normal, assumed); 0 keeps them, the default:
  /// the simulated Kinect has no veiling points, and on its scans the filter took rim points the lathes' fits
  /// needed (tabletop/lathes, seeds 1 and 3, fell past 2.7 mm RMS). On the Hokuyo model it removes 88
  /// of 91 returns over 2.5 sigma off the surfaces (modeling_JumpEdges).
  double jump_edge_max_angle_deg = 0.0;
  /// Per cluster: statistical outliers removed (the box of tabletop/box_can: size errors 3.2-6.4 ->
  /// 0.9-1.9 mm, seeds 1-3), and MLS smoothing with its normals, which is off in the pipeline for now
  /// (CleanOptions::mls says why). Without MLS, normals from the `normal_neighbours` nearest points
  /// above the support (PCL's NormalEstimation; normals.h).
  CleanOptions clean = {.mls = false};
  int normal_neighbours = 30;
  double support_threshold_m = 0.01; ///< support plane RANSAC inlier distance
  /// The up direction (against gravity) in the cloud's frame, when known: world +z for s2g scans;
  /// e.g. -y for a level camera (x right, y down, z forward). Unset: detected from the data, as the
  /// normal of the dominant plane below the sensor (see DetectUp).
  std::optional<Eigen::Vector3d> up;
  /// Up detection: planes are found on at most this many points (an even subsample of the scan)...
  int up_sample_points = 20000;
  double up_plane_threshold_m = 0.02;  ///< ...at this inlier distance,
  double up_min_plane_fraction = 0.05; ///< ...down to this share of the sample,
  int up_max_planes = 4;
  /// ...and the support is the largest within this angle of the image's up direction (the sensor
  /// frame's -y), or else the one nearest to it.
  double up_max_from_image_up_deg = 60.0;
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
  /// Support planes per scan: the dominant one and up to max_supports - 1 shelves, planes parallel to
  /// it (within 5 deg) below the sensor, of structure_plane_min_points points, 0.1 m deep and at
  /// least this long (assumed: a shelf is as long as a wall is wide; the built-in tabletop objects
  /// are at most 0.2 m long).
  int max_supports = 4;
  double shelf_min_length_m = 0.5;
  /// Fit inlier threshold = max(this, 3 x the noise measured on the support plane).
  double min_inlier_threshold_m = 0.005;
  int mesh_segments = 64;  ///< mesh density: segments around the axis of cylinders and surfaces of revolution
  /// Mesh density of triangulated surfaces (objects no primitive explains, and the remainders beside
  /// primitives, such as handles): every n-th pixel of the organized scan; 4 gives a 5000-point
  /// cluster about 600 faces (assumed).
  int freeform_stride = 4;
  core::Status Validate() const;
};

/// The up direction of a scan without one: planes are extracted one after another by RANSAC on an
/// even subsample; each normal is turned towards the sensor (`X_WS`, the cloud's VIEWPOINT), and the
/// support is the largest plane within `up_max_from_image_up_deg` of the image's up direction
/// (X_WS applied to -y), or the one nearest to it when none is. Fails when no plane holds
/// `up_min_plane_fraction` of the points.
struct UpDetection {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  core::Status status;
};
/// The angle (degrees) between a direction and the image's up direction (X_WS applied to -y).
double AngleFromImageUp(const Eigen::Vector3d& direction, const core::Pose& X_WS);
UpDetection DetectUp(const Eigen::Matrix3Xd& points, const core::Pose& X_WS, const AutonomousOptions& options,
                     core::Rng& rng);

struct ModelingResult {
  WorldModel world;
  core::PointCloud segments;  ///< the input cloud with label = segment (same size and order)
  double seconds = 0.0;
  /// Wall-clock seconds of the pipeline's stages, in order (`s2g model --timings`).
  std::vector<std::pair<std::string, double>> timings;
  core::Status status;
};

/// Models a scan (organized or not, NaN = no return; up is `options.up`, or detected). The scan is
/// taken by value, as it becomes the result's segments: a caller done with it moves it in (a
/// 10-million-point scan is 1.5 s to copy on this machine).
ModelingResult ModelScan(core::PointCloud scan, const AutonomousOptions& options);

}  // namespace s2g::modeling
