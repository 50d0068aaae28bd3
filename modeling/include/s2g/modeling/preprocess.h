#pragma once
/// Pre-processing of the single-view modeling paper (Sec. III-IV-A): veiling points at jump edges
/// removed from organized scans; then, per object cluster, "the points in sparse regions are removed
/// based on statistical analysis, then they are smoothed, and at each point the surface normal ... is
/// estimated" by moving least squares (MLS) with a 3rd-order bivariate polynomial (Sec. IV-A).
#include <limits>
#include <vector>

#include "s2g/core/types.h"
#include "s2g/modeling/fitting.h"

namespace s2g::modeling {

/// Veiling points (mixed pixels) of an organized scan: returns between a near and a far surface at a
/// jump edge. A pixel is one when, along some line through it in the image (its left and right, upper
/// and lower, or diagonal neighbours), each neighbour either has no return or lies along the pixel's
/// ray, within `max_angle_deg`, and farther than `min_jump_share` of the pixel's range (and at least
/// one does): such a point is on no surface that the sensor could see at less than 90 - max_angle_deg
/// from its normal. A silhouette point keeps its neighbours on the near surface beside it. The jump's
/// minimum keeps range noise from passing for a jump: 3% of the range is 3 sigma of the noisiest
/// sensor here, the UTM-30LX (1 cm) at 1 m (assumed). Empty (none) for unorganized scans.
constexpr double kMinJumpShare = 0.03;
std::vector<bool> JumpEdgePoints(const core::PointCloud& scan, double max_angle_deg,
                                 double min_jump_share = kMinJumpShare);

struct CleanOptions {
  /// Statistical outlier removal (as PCL's StatisticalOutlierRemoval): a point goes when its mean
  /// distance to its `outlier_neighbours` nearest exceeds the set's mean by `outlier_std_mul` standard
  /// deviations (infinity: none). Assumed values (the paper gives none): the normals' 30 neighbours,
  /// 3 deviations.
  int outlier_neighbours = 30;
  double outlier_std_mul = 3.0;
  /// Smooth by MLS. Off: the points stay as measured and get no normals here (NaN; the caller's,
  /// e.g. normals.h). Off in the pipeline for now: on the simulated Kinect the MLS normals and
  /// projections measured no better than PCA's there, and moved the face counts of boxes and the joins
  /// of far pipe pieces (issue 6 note, 2026-12-15); modeling_Mls shows what it does on its own.
  bool mls = true;
  /// MLS neighbourhood of an organized scan: the pixels of the point's object within
  /// `mls_window_px` rows and columns of it, every `mls_window_stride`-th (9 x 9 samples over 17 x 17
  /// pixels: about 3 cm across at 1 m on a Kinect, which spans several of its disparity steps; smaller
  /// neighbourhoods let the cubic follow the steps and tilt its normal). Unorganized: the
  /// `mls_neighbours` nearest points. Weights exp(-d^2 / h^2), h the distance to the farthest. Assumed
  /// values, measured on the simulated Kinect (issue 6 note).
  int mls_window_px = 8;
  int mls_window_stride = 2;
  int mls_neighbours = 100;
  /// Order of the polynomial the points are projected onto: 3 (the paper's), 2, 1 (the tangent plane)
  /// or 0 (none: the points as measured).
  int mls_order = 3;
  /// The order of the fit whose slopes give the normals (equation (1)): 2. A cubic's slope estimates
  /// are about 3 times noisier (on a sphere with 1 mm noise, 100 neighbours: 3.3 deg median normal
  /// error against 1.1 for a quadratic and 1.1 for PCA; 400 neighbours: 0.81, 0.34, 0.50;
  /// modeling_Mls.NormalsOfTheQuadraticBeatTheCubicsUnderNoise); 3 gives the paper's; 0 or 1 the
  /// tangent plane's (the weighted neighbourhood's PCA).
  int mls_normal_order = 2;
  core::Status Validate() const;
};

struct Cleaned {
  OrientedPoints points;  ///< the kept points, projected onto the MLS surface, with its normals
  std::vector<int> kept;  ///< positions (in idx) of the kept points, beside `points`
  double outlier_distance_m = 0.0;  ///< the mean neighbour distance above which points were removed
  /// The removed points (positions in idx) and, beside each, its nearest kept point (or -1): the
  /// object a removed point belongs to, though the fits do not use it.
  std::vector<int> removed, removed_near;
};

/// Where the points lie in an organized scan's image: `pixel` (row * width + column) beside idx.
struct ImagePixels {
  int width = 0, height = 0;
  std::vector<int> pixel;
};

/// Cleans the points P.col(idx[i]): statistical outliers removed, the rest smoothed by MLS; normals
/// from the polynomial (equation (1)), turned towards `viewpoint`. With `image`, the MLS
/// neighbourhoods are image windows. Throws core::Error on invalid options; fewer than 3 points come
/// back unchanged with no normals (NaN).
Cleaned CleanPoints(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Vector3d& viewpoint,
                    const CleanOptions& options, const ImagePixels* image = nullptr);

}  // namespace s2g::modeling
