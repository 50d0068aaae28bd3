#pragma once
/// Verification against the free space the sensor saw (the single-view modeling paper's check of
/// its models, Sec. IV): a model surface point that lies in front of what the sensor measured along
/// the same ray sits in space the sensor saw through, so a model with many such points is wrong.
/// For organized scans the test is made in the image: the scan's own pinhole is recovered from its
/// points (u = fx x/z + cx, v = fy y/z + cy by least squares), each model sample is projected to its
/// pixel, and compared with the nearest depth measured in the pixel's 3 x 3 neighbourhood. Pixels
/// without a return say nothing. Unorganized scans have no image: their rays label a voxel grid over
/// a region of interest (OccupancyGrid), and a model sample is in free space when the voxels along
/// its ray are free up to the margin beyond it.
#include <optional>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/occupancy.h"

namespace s2g::modeling {

class FreeSpace {
 public:
  /// Organized scans: the image test; fails (status) when the scan's points do not follow a
  /// pinhole to within max_rms_px (3 px leaves room for a sensor's lateral noise, such as the
  /// simulated Kinect's 0.8 px and more at grazing incidence). Unorganized scans: an OccupancyGrid
  /// over `roi` (world frame, metres) at the default voxel size, its rays traced from
  /// scan.X_WS.translation() (of a merged multi-view scan, view 0's rays; the other views' returns
  /// only mark their voxels occupied); fails when roi is empty (the default) or too large.
  explicit FreeSpace(const core::PointCloud& scan, const Eigen::AlignedBox3d& roi = Eigen::AlignedBox3d(),
                     double max_rms_px = 3.0);
  const core::Status& status() const { return status_; }

  /// samples: model samples that project onto a pixel with a return (image) or fall inside the
  /// grid's region (grid); free: those in observed free space beyond the margin.
  using Check = FreeSpaceCheck;
  /// Samples n points of the mesh's surface (world frame) and counts those in observed free space:
  /// more than margin_m in front of the measured depth (image), or with free voxels all along its
  /// ray to margin_m beyond it (grid, OccupancyGrid::Test).
  Check Test(const core::TriangleMesh& mesh, double margin_m, std::size_t n, core::Rng& rng) const;

  /// The grid the unorganized scan was checked with; null for the image test.
  const OccupancyGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
  /// The recovered pinhole (image test only; 0 with the grid).
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }

 private:
  const core::PointCloud* scan_ = nullptr;
  core::Pose X_SW_ = core::Pose::Identity();
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  /// Per pixel, the nearest depth (z, sensor frame) measured in its 3 x 3 neighbourhood; NaN where
  /// the pixel has no return.
  std::vector<float> depth_;
  std::optional<OccupancyGrid> grid_;
  core::Status status_;
};

}  // namespace s2g::modeling
