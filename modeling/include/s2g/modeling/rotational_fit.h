#pragma once
/// Surfaces of revolution from points with normals (the single-view modeling paper, Sec. IV-D, after
/// its reference [1]): the axis minimises the squared line-to-line distances between itself and the
/// lines through each point along its normal (equation (4)), by Levenberg-Marquardt from several
/// starts on random samples; then a polynomial contour r(h) is fitted to the points in the axis's
/// (height, radius) half-plane and refitted on its inliers until their number stops growing.
#include <optional>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/fitting.h"

namespace s2g::modeling {

struct RotationalFitOptions {
  double inlier_threshold_m = 0.005;  ///< max distance from the contour (in the half-plane) for an inlier
  /// Points whose normal is within this angle of the axis prior lie on caps or on the support; their
  /// normal lines are parallel to the axis and say nothing about where it is (assumed).
  double cap_normal_deg = 30.0;
  int samples = 12;        ///< random samples, each one start of the axis optimisation
  int sample_lines = 40;   ///< normal lines per sample
  int axis_iterations = 30;
  int score_points = 2000;  ///< each start's contour is scored on an even subsample of this many points
  /// Polynomial degree of the contour r(h). The paper does not give one; 5 measured best of 3-5 on
  /// tabletop/lathes and tabletop/mixed (a cubic cannot follow a vase's bulge and neck).
  int profile_degree = 5;
  int max_refits = 20;     ///< contour refits on the inliers (the paper: until they stop growing)
  int profile_samples = 12;  ///< heights at which the fitted contour is written into the profile
  double min_radius_m = 0.005;
  double max_radius_m = 0.5;
  /// Axis direction prior (the support's normal for objects standing on it): the first start of every
  /// sample, and axes more than max_axis_tilt_deg from it are rejected.
  std::optional<Eigen::Vector3d> axis_prior;
  double max_axis_tilt_deg = 20.0;
  /// With a prior: the axis is along it, and only its position is estimated (equation (4) is then
  /// linear in it). The paper enforces the upright position for cylinders on a support, "more
  /// robust, but not mandatory"; on Kinect normals without MLS a free axis tilts by several degrees.
  bool upright = false;
  core::Status Validate() const;
};

/// The contour r(h) = sum_k c_k t^k, t = (h - h_mid) / h_half, over the heights [h_lo, h_hi] (along the
/// axis from `base`) where the inliers lie. Below them (towards the support, where the segmentation
/// cut the points off) it goes on along its chord over the lowest quarter of them; above them it is
/// held at its end value.
struct Contour {
  Eigen::VectorXd c;
  double h_mid = 0.0, h_half = 1.0, h_lo = 0.0, h_hi = 0.0;
  double Radius(double h) const;
  double Slope(double h) const;  ///< dr/dh
  /// The smaller principal radius (1 / the larger principal curvature, in absolute value) of the
  /// surface the contour sweeps, at height h: the smaller of the parallel's normal section,
  /// r sqrt(1 + r'^2), and the meridian's, (1 + r'^2)^1.5 / |r''| (infinite where r'' = 0); what the
  /// RSD's minimal radius measures there. r'' is taken inside [h_lo, h_hi] (the extrapolation's kinks
  /// at the ends are not the surface's).
  double SmallerPrincipalRadius(double h) const;
};

struct RotationalFit {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< a point on the axis (heights are measured from it)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(); ///< unit; towards the prior when one is given
  Contour contour;
  std::vector<int> inliers;  ///< outward-facing points within the threshold of the contour
  /// The contour of a cavity's wall (a bowl's, a mug's), seen through the opening: fitted in the same
  /// way to the inward-facing points (normal towards the axis), when it lies inside the outer one.
  std::optional<Contour> inner_contour;
  std::vector<int> inner;  ///< its inliers
  double rms_m = 0.0;
  core::Status status;
};
/// With the points' RSD (OrientedPoints::r_min), one more start is made from the normal lines of the
/// points whose minimal radius is neither capped nor very small (the paper's preference for rotational
/// models, Sec. III-B); without it, the fit is as it was.
RotationalFit FitRotational(const OrientedPoints& points, const RotationalFitOptions& options, core::Rng& rng);

/// One start of the axis optimisation of equation (4): the axis through a point and along a direction,
/// over the normal lines (points p, directions n) given. Direction tilt (2) and position (2) are the
/// parameters; lines nearly parallel to the axis are skipped.
struct Axis {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};
Axis FitRevolutionAxis(const OrientedPoints& lines, const Axis& start, int iterations);
/// The point of the axis of direction `direction` nearest (in least squares of equation (4)'s
/// distances) to the given normal lines: linear in the point once the direction is fixed.
Eigen::Vector3d NearestAxisPoint(const OrientedPoints& lines, const Eigen::Vector3d& direction,
                                 const Eigen::Vector3d& near);

/// Unsigned distance from p to a surface of revolution: to its profile, as revolved (the open polyline
/// from the axis at the bottom through the profile to the axis at the top, as MakeRotationalMesh
/// closes it), in p's (radius, height) half-plane.
double DistanceToRotational(const core::Rotational& shape, const Eigen::Vector3d& p);

}  // namespace s2g::modeling
