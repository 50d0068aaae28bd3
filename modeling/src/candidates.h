#pragma once
// Candidate models of one cluster (internal to modeling). Each kind of model is one fitter in its own
// file under candidates/, registered once in CandidateFitters(); the pipeline scores every candidate
// the same way (points within the inlier threshold of its surface) and chooses among them.
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling::internal {

/// What a fitter gets: one cluster's points with normals (world frame), the support it stands on,
/// the inlier threshold for this cluster, and the mesh density (segments around an axis).
struct CandidateInput {
  const OrientedPoints& points;
  const core::Plane& support;
  double threshold_m;
  int mesh_segments;
};

/// A closed model of a cluster, completed on its unseen side (back, bottom) by construction.
struct Candidate {
  ObjectParams params;
  core::TriangleMesh mesh;
  std::function<double(const Eigen::Vector3d&)> distance;  ///< unsigned distance to the model's surface
  /// The model's minimal surface radius (1 / the largest principal curvature) at the surface point
  /// nearest to p, what the RSD's r_min measures there; +infinity on flat faces. Unset: flat everywhere.
  std::function<double(const Eigen::Vector3d&)> surface_radius;
  int parameters = 0;         ///< its free parameters: a richer model must explain clearly more
  std::size_t inliers = 0;    ///< cluster points within the threshold of the surface
  /// The inliers, each weighted by how well its minimal radius fits the model (the choice's; equal to
  /// inliers without the RSD).
  double weighted_inliers = 0.0;
  double rms = 0.0;           ///< of the inliers' distances
  double plausibility = 1.0;  ///< 1 - its share of surface in observed free space
};

/// Candidate::surface_radius of a flat face.
inline constexpr double kFlat = std::numeric_limits<double>::infinity();

/// A fitter proposes at most one candidate.
struct CandidateFitter {
  const char* name;
  std::optional<Candidate> (*fit)(const CandidateInput& input, core::Rng& rng);
};
/// The registered fitters, in the paper's order (Sec. IV: boxes and cylinders, then surfaces of
/// revolution).
const std::vector<CandidateFitter>& CandidateFitters();

std::optional<Candidate> FitBoxCandidate(const CandidateInput& input, core::Rng& rng);
std::optional<Candidate> FitCylinderCandidate(const CandidateInput& input, core::Rng& rng);
std::optional<Candidate> FitRotationalCandidate(const CandidateInput& input, core::Rng& rng);

/// The height along `axis` (pointing away from the support) of a flat top cap: the median height of
/// the points whose normal is within kCapNormalDeg of the axis, if they form a slab (PlanarFacePosition
/// with at least kCapMinPoints within `threshold_m`) near the top (TopHeight); heights are measured
/// from `base`.
std::optional<double> TopCapHeight(const OrientedPoints& points, const Eigen::Vector3d& base,
                                   const Eigen::Vector3d& axis, double threshold_m);
/// The free-space verification's bounds (autonomous.cc and the remainder's mirror, remainder.cc): a
/// model is plausible with at most kPlausibleFreeFraction of its surface in observed free space, a
/// sample being in it when it lies more than kFreeMargin inlier thresholds in front of the measured
/// depth. Assumed: correct models of the real mOSD objects keep 80-99% of their surface out of free
/// space.
constexpr double kPlausibleFreeFraction = 0.25;
constexpr double kFreeMargin = 2.0;

/// The highest of `heights`, ignoring a few stray values (RobustExtreme).
double TopHeight(std::vector<double> heights);
/// Where an axis through `point` meets the support plane.
Eigen::Vector3d OnSupport(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, const core::Plane& support);

}  // namespace s2g::modeling::internal
