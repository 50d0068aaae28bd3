#pragma once
// Shared steps of the supervised operations (internal to modeling): the paper's "primed" coordinate
// systems, seeds snapped to the data, nearest points of a seed, and its least-squares plane
// (../shared/papers/supervised-world-modeling-with-primitives.md, sections 3.1-3.2).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling::internal {

/// A rotated coordinate system: p' = R (p - origin); the rows of R are the primed axes in the world.
struct Primed {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// z' along `z` (unit), x' horizontal (orthogonal to the world z) unless z lies within 30 degrees
  /// of vertical, when x' is `fallback_x` made orthogonal to z.
  static Primed Along(const Eigen::Vector3d& z, const Eigen::Vector3d& origin, const Eigen::Vector3d& fallback_x);
  Eigen::Vector3d To(const Eigen::Vector3d& p) const { return R * (p - origin); }
  Eigen::Vector3d From(const Eigen::Vector3d& q) const { return R.transpose() * q + origin; }
  Eigen::Vector3d Axis(int k) const { return R.row(k).transpose(); }
};

/// The column of data nearest to p.
int NearestColumn(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& p);
/// The k columns of data nearest to p, nearest first.
std::vector<int> NearestColumns(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& p, int k);

/// The least-squares plane of the points (3 x M, M >= 3), normal towards +`toward` (a direction).
/// Section 3.1's form z = -a x - b y + d (c = 1), solved by the normal equations, for planes within 30°
/// of horizontal; otherwise (steep and vertical planes, where z = f(x, y) is ill-conditioned or does
/// not exist) the total-least-squares plane (the smallest principal axis). nullopt when the points are
/// collinear.
std::optional<core::Plane> LeastSquaresPlane(const Eigen::Matrix3Xd& points, const Eigen::Vector3d& toward);

/// The scan's noise about the local surface at the points pts (columns of data): the median, over the
/// points, of the spread of each one's `k` nearest among pts about their total-least-squares plane
/// (scaled by sqrt(k / (k - 3)) for the three parameters fitted). Small patches of a smooth surface
/// are flat, so this is the noise alone, whatever the surface's shape at a larger scale.
double LocalNoiseSigma(const Eigen::Matrix3Xd& data, const std::vector<int>& pts, int k = 10);

/// The root mean square of the values, their mean, and their root mean square about that mean (0
/// for none).
double Rms(const std::vector<double>& v);
double Mean(const std::vector<double>& v);
double RmsAboutMean(const std::vector<double>& v);

/// Spreads (sigma_z, sigma_r) never fall below this, so that a noise-free scan still has a band
/// (assumed: a tenth of the Sandia scanner's 4 mm noise).
constexpr double kMinSigmaM = 4e-4;

/// "12.3 mm" (from metres) and "9.87 degrees", for messages.
std::string Mm(double m);
std::string Deg(double deg);

/// Distance of p from the cylinder's axis minus its radius.
double RadialResidual(const core::Cylinder& c, const Eigen::Vector3d& p);

/// The one-seed methods' check of the paper's caveat: the seed's nearest points lie on the surface
/// found when at least o.min_neighbour_inlier_fraction of them are among its inliers (`inside` of them
/// are), their mean distance from it (`found`) is at most o.max_neighbour_offset_sigmas times its
/// inliers' robust sigma (`sigma`), and their distances less that mean are at most
/// o.max_neighbour_residual_ratio times as large (RMS) as those from their own best fit (`own`). The mean goes into its own bound: a Kinect's table lies up to 1.9 sigma off
/// its plane here and there (measured on the mOSD scans), and two misregistered views lie apart,
/// without the points leaving the surface. Fails naming `what` ("plane", "cylinder") and the figures.
core::Status NeighboursOnSurface(const std::string& what, const std::vector<double>& found, const std::vector<double>& own,
                                 double sigma, std::size_t inside, const SupervisedOptions& o);
/// How many of `columns` are in `sorted_inliers`.
std::size_t CountIn(const std::vector<int>& columns, const std::vector<int>& sorted_inliers);

/// 1.4826 x the median absolute value: a robust standard deviation of residuals about zero.
double RobustSigma(std::vector<double> residuals);

}  // namespace s2g::modeling::internal
