#pragma once
/// Parameter errors of fitted primitives against their ground truth. Signed errors are model − gt.
#include <Eigen/Core>

#include "s2g/core/types.h"

namespace s2g::eval {

struct CylinderError {
  double radius_m = 0.0;        ///< model.radius − gt.radius (metres, signed)
  double height_m = 0.0;        ///< model.height − gt.height (metres, signed)
  double axis_angle_deg = 0.0;  ///< angle between the axes as lines, in [0, 90] (sign-invariant)
  double center_m = 0.0;        ///< distance between the axis midpoints (metres)
};

/// Errors of a model cylinder against the gt cylinder. Axes need not be unit (they are normalised);
/// throws core::Error when an axis is zero or not finite.
CylinderError CompareCylinders(const core::Cylinder& model, const core::Cylinder& gt);

struct BoxError {
  /// model − gt edge length along each gt box axis (metres, signed), after matching each model axis
  /// to the gt axis it is most nearly parallel to.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double max_abs_size_m = 0.0;  ///< max |size_m|
  /// Angle (degrees, at most about 62.8) of the smallest rotation taking the model box frame onto
  /// the gt box frame over every relabelling of the model's axes (signed permutation), i.e. modulo
  /// the 24 rotations of the cube group, which contains every box's symmetries. Differences that a
  /// relabelling absorbs (a box turned 90 degrees about an axis) show up in `size_m` instead.
  double rotation_deg = 0.0;
  double center_m = 0.0;  ///< distance between the centres (metres)
};

/// Errors of a model box against the gt box. Throws core::Error when a rotation is not orthonormal
/// (tolerance 1e-6) or a size is not finite; left-handed rotations are accepted (the axes are
/// relabelled into a right-handed match).
BoxError CompareBoxes(const core::Box& model, const core::Box& gt);

struct SphereError {
  double radius_m = 0.0;  ///< model.radius − gt.radius (metres, signed)
  double center_m = 0.0;  ///< distance between the centres (metres)
};

SphereError CompareSpheres(const core::Sphere& model, const core::Sphere& gt);

/// The outer radius of a surface of revolution at a height above its base: the largest radius at
/// which its profile (as MakeRotationalMesh revolves it) crosses that height; 0 where it does not.
double OuterRadiusAt(const core::Rotational& shape, double height);
/// A cylinder as a surface of revolution (base at the bottom cap, profile up its side).
core::Rotational AsRotational(const core::Cylinder& cylinder);

struct ProfileError {
  /// RMS and largest |model - gt| of the outer radius (OuterRadiusAt, each about its own axis and from
  /// its own base) at kProfileHeights heights evenly over the ground truth's height (metres).
  double rms_m = 0.0;
  double max_m = 0.0;
  double axis_angle_deg = 0.0;  ///< angle between the axes as lines, in [0, 90]
  /// Distance of the model's axis line from the ground truth's axis point at half its height.
  double axis_offset_m = 0.0;
};
/// Profile errors of a model surface of revolution (or a cylinder, via AsRotational) against the
/// ground truth's (the "profile RMS" of lathes). Throws core::Error for an empty profile.
ProfileError CompareProfiles(const core::Rotational& model, const core::Rotational& gt);

}  // namespace s2g::eval
