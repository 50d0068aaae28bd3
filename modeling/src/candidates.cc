#include "candidates.h"

#include <cmath>

#include "robust_stats.h"

namespace s2g::modeling::internal {

const std::vector<CandidateFitter>& CandidateFitters() {
  static const std::vector<CandidateFitter> fitters{
      {"box", FitBoxCandidate},
      {"cylinder", FitCylinderCandidate},
      {"rotational", FitRotationalCandidate},
  };
  return fitters;
}

// Top caps: normals within 20 deg of the axis, at least 30 of them, within 3 thresholds of the
// highest points (below that: the inside of a bowl's or a mug's bottom); all assumed.
constexpr double kCapNormalDeg = 20.0;
constexpr std::size_t kCapMinPoints = 30;
constexpr double kCapBelowTop = 3.0;

std::optional<double> TopCapHeight(const OrientedPoints& pts, const Eigen::Vector3d& base, const Eigen::Vector3d& axis,
                                   double threshold_m) {
  std::vector<double> cap, all;
  const double cos_cap = std::cos(kCapNormalDeg * M_PI / 180);
  for (Eigen::Index i = 0; i < pts.p.cols(); ++i) {
    const double h = (pts.p.col(i) - base).dot(axis);
    all.push_back(h);
    if (pts.n.col(i).dot(axis) > cos_cap) cap.push_back(h);
  }
  const auto at = PlanarFacePosition(std::move(cap), kCapMinPoints, threshold_m);
  if (at && *at < TopHeight(std::move(all)) - kCapBelowTop * threshold_m) return std::nullopt;
  return at;
}

double TopHeight(std::vector<double> heights) { return RobustExtreme(std::move(heights), true); }

Eigen::Vector3d OnSupport(const Eigen::Vector3d& point, const Eigen::Vector3d& axis, const core::Plane& support) {
  return point - (support.SignedDistance(point) / axis.dot(support.normal)) * axis;
}

}  // namespace s2g::modeling::internal
