#pragma once
/// Free space in 3-D: a voxel grid over a region of interest, labelled by traversing each of the
/// sensor's rays from its origin to its return (3-D DDA, Amanatides & Woo 1987, "A fast voxel
/// traversal algorithm for ray tracing"). The voxels a ray crosses before its return are free, the
/// voxel holding a return is occupied (whichever ray crossed it), and voxels no ray reached, or only
/// behind a return, are unknown (occluded or never observed). It needs no image structure, so it
/// verifies models of unorganized scans (merged views, a user's unorganized PCD) the way FreeSpace's
/// image test does for organized ones.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::modeling {

/// The outcome of testing a model against observed free space (FreeSpace and OccupancyGrid).
struct FreeSpaceCheck {
  std::size_t samples = 0;  ///< model samples the test could judge
  std::size_t free = 0;     ///< ...of which lie in space the sensor saw through, beyond the margin
  double free_fraction() const {
    return samples ? static_cast<double>(free) / static_cast<double>(samples) : 0.0;
  }
};

/// Default voxel edge, metres (assumed): at the Kinect v1's 580 px focal length a pixel covers
/// 1.7 mm at 1 m and 3.4 mm at 2 m, so up to 2 m every voxel of a surface facing the sensor holds
/// returns (no gaps for neighbouring rays to mark free), and a 0.6 x 0.6 x 0.4 m region is 1.15 M
/// voxels (1.15 MB).
constexpr double kDefaultVoxelM = 0.005;
/// Default bound on the grid's voxels (one byte each, and one more per thread while building):
/// 64 M, a 2 m cube at 5 mm (assumed: memory a tabletop never needs).
constexpr std::size_t kDefaultMaxVoxels = std::size_t{1} << 26;

struct OccupancyOptions {
  /// World-frame region to label, metres; the caller bounds it (e.g. the objects and a margin) so
  /// that memory stays bounded. Rays are clipped to it; outside it every point is unknown.
  Eigen::AlignedBox3d roi;
  double voxel_m = kDefaultVoxelM;  ///< voxel edge, metres
  std::size_t max_voxels = kDefaultMaxVoxels;
  /// Sensor origin of each view (world frame), indexed by the cloud's `view` field (view 0 for a
  /// cloud without one). Empty: the cloud carries no per-view poses (core::PointCloud keeps only
  /// view 0's X_WS; a multi-view scan's sidecar has the others), so the points of view 0 (all points
  /// when there is no `view` field) are traced from X_WS.translation() and the points of other
  /// views only mark their voxels occupied.
  std::vector<Eigen::Vector3d> view_origins;
  /// Fails naming the field: an empty or non-finite roi, voxel_m <= 0, or more than max_voxels.
  core::Status Validate() const;
};

class OccupancyGrid {
 public:
  enum class Label : std::uint8_t {
    kUnknown = 0,   ///< occluded (behind a return) or never observed
    kFree = 1,      ///< crossed by a ray before its return
    kOccupied = 2,  ///< holds a return
  };

  /// Labels options.roi from the scan's rays (invalid points, NaN, carry no ray and are skipped).
  /// Deterministic: the labels do not depend on the thread count or scheduling. Fails (status) when
  /// the options do not validate or a point's `view` has no entry in options.view_origins.
  static core::Result<OccupancyGrid> Build(const core::PointCloud& scan, const OccupancyOptions& options);

  /// The label of the voxel holding p_world; kUnknown outside the region.
  Label At(const Eigen::Vector3d& p_world) const;

  /// Samples n points of the mesh's surface (world frame, seeded) and counts, of those inside the
  /// region, the ones the sensor saw through: for some ray origin, every voxel from where the ray
  /// through the sample enters the region to margin_m beyond the sample is free, and no voxel next
  /// to the sample's (of the 27 round it) is unknown. The meaning of FreeSpace::Test in voxels: the
  /// return along the sample's ray lies more than the margin beyond it, so a model point just in
  /// front of a measured surface is not counted, nor one on the far side of an object (its ray
  /// crosses the object's front); the neighbours play the part of the image test's 3 x 3 pixels,
  /// for a voxel that straddles a silhouette, crossed by the rays passing beside the object.
  FreeSpaceCheck Test(const core::TriangleMesh& mesh, double margin_m, std::size_t n, core::Rng& rng) const;

  const Eigen::AlignedBox3d& roi() const { return roi_; }
  double voxel_m() const { return voxel_m_; }
  const Eigen::Vector3i& dims() const { return dims_; }  ///< voxels along x, y, z
  std::size_t rays() const { return rays_; }             ///< rays traced (that entered the region or not)
  /// Voxels with the given label.
  std::size_t Count(Label label) const;

 private:
  OccupancyGrid() = default;
  // Whether any of the 27 voxels round v (itself included) is unknown or outside the grid.
  bool NextToUnknown(const Eigen::Vector3i& v) const;
  // The voxel index of p along each axis (may lie outside [0, dims)).
  Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p_world) const;
  bool Inside(const Eigen::Vector3i& v) const {
    return (v.array() >= 0).all() && (v.array() < dims_.array()).all();
  }
  std::size_t Linear(const Eigen::Vector3i& v) const {
    return static_cast<std::size_t>(v.x()) +
           static_cast<std::size_t>(dims_.x()) *
               (static_cast<std::size_t>(v.y()) + static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(v.z()));
  }

  Eigen::AlignedBox3d roi_;  // the grid's extent: options.roi's min corner, whole voxels
  double voxel_m_ = kDefaultVoxelM;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<Label> labels_;  // x fastest, then y, then z
  std::vector<Eigen::Vector3d> origins_;  // the rays' origins (world frame)
  std::size_t rays_ = 0;
};

}  // namespace s2g::modeling
