#pragma once
/// The Radius-based Surface Descriptor (RSD) of the single-view modeling paper (Sec. III-B): at each
/// point, the smallest and largest radius of the curves through it, from the distance d to each
/// neighbour within a radius and the angle alpha between their undirected normals. On a circle of
/// radius r, d = sqrt(2) r sqrt(1 - cos alpha) (the paper's eq. 2) = r alpha + r alpha^3 / 24 + ...
/// (eq. 3); the paper takes d = r alpha and finds r by regression through the origin: the minimal
/// radius from the largest angle in each distance interval, the maximal radius from the smallest.
/// The regression's Taylor remainder puts r below the true radius by about alpha^2 / 24 (weighted):
/// 1.1% on a 5 cm sphere and 1.7% on a 4 cm cylinder with the default options (rsd_test); eq. 2 taken
/// exactly would not, but this is the paper's estimator. Planes (parallel normals) have an infinite
/// radius and are reported at a cap. PCL's RSDEstimation implements the same idea; this one differs
/// where noted in rsd.cc. Neighbours are found on a uniform grid of cell radius_m.
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::modeling {

struct RsdOptions {
  /// Neighbourhood radius. The paper gives none; 3 cm spans about ten point spacings of a Kinect-like
  /// scan at 1 m (2-3 mm), enough to fill every distance interval, and stays below the radius of
  /// household objects (cans 3.3 cm). Radii below about radius_m / sqrt(2) are not measured
  /// faithfully: their normals turn by more than 90 degrees within the neighbourhood, undirected
  /// angles fold back, and the Taylor remainder grows (exact spheres at 3 cm, measured: 2 cm gives
  /// 1.86 / 1.90 cm, 1 cm gives 1.09 / 1.75 cm).
  double radius_m = 0.03;
  /// Distance intervals of [0, radius_m] (PCL's nr_subdiv default).
  int distance_bins = 5;
  /// Radii above this (planes) are reported as this (PCL's default 0.2 m; the paper's Fig. 4 caps at
  /// 0.1 m for display). It must be set explicitly in PCL too (DESIGN.md traps).
  double plane_radius_m = 0.2;
  core::Status Validate() const;
};

struct Rsd {
  /// Per entry of idx, metres, in (0, plane_radius_m], r_min <= r_max; NaN where the point or its
  /// normal is not finite (or the normal is zero), or no other point with a normal lies within radius_m.
  Eigen::VectorXd r_min, r_max;
  core::Status status;  ///< fails only when idx is empty
};

/// RSD of the points P.col(idx[i]) with neighbours among them; `normals` is 3 x idx.size() (the
/// normal of P.col(idx[i]) in column i, e.g. from EstimateNormals; orientation is ignored, NaN
/// columns are skipped). Throws core::Error on invalid options, inconsistent sizes or indices out of
/// range.
Rsd EstimateRsd(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Matrix3Xd& normals,
                const RsdOptions& options);

}  // namespace s2g::modeling
