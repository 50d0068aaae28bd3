#pragma once
/// Primitive fitting on point clouds with normals: planes, cylinders (sample consensus on point +
/// normal pairs as in the single-view modeling paper, Sec. IV-C, refined with a geometric residual),
/// and oriented boxes standing on a support plane (the paper's box fit on side-face normals).
#include <optional>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::modeling {

/// Points (3 x N) and unit normals (3 x N) of one segment, world frame, and optionally each point's
/// minimal surface radius (the RSD's r_min, rsd.h), which the box and rotational fits use as the
/// paper's Sec. III-B prefers points for them (FitBoxOnPlane, FitRotational).
struct OrientedPoints {
  Eigen::Matrix3Xd p;
  Eigen::Matrix3Xd n;
  /// Empty (no RSD: every fitter behaves as without it), or N radii in metres, at most r_cap_m (planes
  /// are capped there); NaN where the RSD had no neighbour.
  Eigen::VectorXd r_min;
  double r_cap_m = 0.0;  ///< the cap r_min was estimated with (RsdOptions::plane_radius_m)
  std::size_t size() const { return static_cast<std::size_t>(p.cols()); }
  bool has_rsd() const { return r_min.size() > 0 && r_min.size() == p.cols() && r_cap_m > 0; }
  /// The points at `idx` (in that order) with their normals and radii.
  template <class Indices>
  OrientedPoints Select(const Indices& idx) const {
    return {p(Eigen::all, idx), n(Eigen::all, idx), has_rsd() ? Eigen::VectorXd(r_min(idx)) : Eigen::VectorXd(), r_cap_m};
  }
  /// These points followed by `other`'s; the radii only when both have them.
  OrientedPoints Append(const OrientedPoints& other) const;
};

struct PlaneFitOptions {
  double inlier_threshold_m = 0.01;  ///< max distance from the plane for an inlier
  int max_iterations = 500;
  /// If set, only planes whose normal is within `max_angle_deg` of this direction are accepted.
  std::optional<Eigen::Vector3d> normal_prior;
  double max_angle_deg = 10.0;
  /// RANSAC with normals (3 x N, beside the points; PCL's SACSegmentationFromNormals idea): a point
  /// is an inlier only when its normal is also within `normal_threshold_deg` of the plane's
  /// (orientation ignored; NaN normals never are). Null: distance alone.
  const Eigen::Matrix3Xd* normals = nullptr;
  double normal_threshold_deg = 20.0;
  core::Status Validate() const;
};
struct PlaneFit {
  core::Plane plane;          ///< least-squares refined on the inliers; normal towards +prior if given
  std::vector<int> inliers;
  double rms_m = 0.0;
  core::Status status;
};
/// RANSAC plane on 3 x N points (NaN-free), refined by least squares (PCA) on its inliers.
PlaneFit FitPlane(const Eigen::Matrix3Xd& points, const PlaneFitOptions& options, core::Rng& rng);
/// The refinement alone, from `start`: twice, the inliers (by the options' threshold, and normals if
/// given) and their least-squares plane; normal towards +prior if given.
PlaneFit RefinePlane(const Eigen::Matrix3Xd& points, const core::Plane& start, const PlaneFitOptions& options);

struct CylinderFitOptions {
  double inlier_threshold_m = 0.005;  ///< max distance from the surface for an inlier
  double normal_threshold_deg = 25.0;  ///< max angle between a point normal and the surface normal
  int max_iterations = 500;
  /// Adaptive stop (the standard RANSAC bound): after at least min_iterations, stop once a sample of
  /// two inliers has been drawn with this confidence, at the best candidate's inlier ratio w:
  /// iterations >= log(1 - confidence) / log(1 - w^2).
  double confidence = 0.999;
  int min_iterations = 50;
  double min_radius_m = 0.005;
  double max_radius_m = 0.5;
  /// Axis direction prior (e.g. the support normal, for upright objects). The sample consensus then
  /// fits circles in the plane orthogonal to it; the refinement frees the axis again.
  std::optional<Eigen::Vector3d> axis_prior;
  int refine_iterations = 30;
  core::Status Validate() const;
};
struct CylinderFit {
  core::Cylinder cylinder;  ///< axis through `center`; height/center are set from the inliers' extent
  std::vector<int> inliers;
  double rms_m = 0.0;
  core::Status status;
};
/// Sample consensus on pairs of points with normals (the two normal lines of a cylinder meet its axis),
/// then Levenberg-Marquardt on the geometric residual |dist(p, axis) - r| over 5 parameters (axis
/// direction 2, axis position 2, radius 1). Unbiased, unlike PCL 1.13's 7-parameter refinement of
/// dist^2 - r^2 (DESIGN.md traps).
CylinderFit FitCylinder(const OrientedPoints& points, const CylinderFitOptions& options, core::Rng& rng);
/// The refinement step alone, from an initial cylinder; updates axis, centre and radius.
core::Cylinder RefineCylinder(const Eigen::Matrix3Xd& points, const core::Cylinder& initial, int iterations);

struct BoxFitOptions {
  double inlier_threshold_m = 0.005;
  double normal_threshold_deg = 15.0;  ///< face normals parallel/perpendicular within this angle
  int max_iterations = 200;
  int min_face_points = 30;  ///< a face is "seen" with at least this many points
  core::Status Validate() const;
};
struct BoxFit {
  core::Box box;
  std::vector<int> inliers;  ///< points within the threshold of the box surface
  double rms_m = 0.0;
  core::Status status;
};
/// An oriented box standing on `support` (one box axis along the support normal): the yaw comes from
/// sample consensus on side-face normals, the faces from the median of the points that see them, and
/// unseen faces from the extent of the other points (the back side a single view cannot see). With
/// the points' RSD (r_min), the yaw's samples are drawn, and its inliers and refinement weighted, by
/// r_min / r_cap_m (the paper, Sec. IV-C); without it, uniformly.
BoxFit FitBoxOnPlane(const OrientedPoints& points, const core::Plane& support, const BoxFitOptions& options,
                     core::Rng& rng);

/// The position of a planar face from the coordinates (along the face normal) of the points whose
/// normals face that way: their median, if there are at least `min_points` and they lie in a slab
/// (robust spread 1.4826 MAD <= max_spread_m). Noisy normals on a curved or far surface also point
/// that way now and then, but those points spread over the whole object and are no face.
std::optional<double> PlanarFacePosition(std::vector<double> coords, std::size_t min_points,
                                         double max_spread_m);

/// Unsigned distance from p to the surface of a box / a closed cylinder.
double DistanceToBox(const core::Box& box, const Eigen::Vector3d& p);
double DistanceToCylinder(const core::Cylinder& c, const Eigen::Vector3d& p);

}  // namespace s2g::modeling
