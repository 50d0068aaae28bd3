// Candidate: a surface of revolution standing on the support (the paper's Sec. IV-D): the axis and
// contour of FitRotational, sampled into a profile from the support up. The top is a flat cap when
// one was seen; when instead the far inner wall of a cavity was seen through the opening (a bowl, a
// mug), the model is an open shell whose wall thickness is measured on that inner wall; otherwise it
// is closed flat at its highest points.
#include "../candidates.h"
#include "../robust_stats.h"
#include "s2g/modeling/rotational_fit.h"

namespace s2g::modeling::internal {
namespace {
// A cavity is seen when at least kCavityMinPoints, and kCavityMinShare of the cluster, lie on its
// inner wall; the wall is at least kMinWallM thick; the inside of the bottom has normals within
// kFloorNormalDeg of the axis (all assumed).
constexpr std::size_t kCavityMinPoints = 30;
constexpr double kCavityMinShare = 0.03;
constexpr double kMinWallM = 0.002;
constexpr double kFloorNormalDeg = 20.0;

}  // namespace

std::optional<Candidate> FitRotationalCandidate(const CandidateInput& in, core::Rng& rng) {
  RotationalFitOptions ro;
  ro.inlier_threshold_m = in.threshold_m;
  ro.axis_prior = in.support.normal;
  ro.upright = true;
  const RotationalFit rf = FitRotational(in.points, ro, rng);
  if (!rf.status.ok()) return std::nullopt;
  core::Rotational shape;
  shape.axis = rf.axis;
  shape.base = OnSupport(rf.base, rf.axis, in.support);
  const double h0 = (shape.base - rf.base).dot(rf.axis);  // contour height of the support
  const Contour& ct = rf.contour;
  // A cavity's inner wall seen (a closed top has no inward-facing points): an open top; its rim
  // (whose normals also face up) is no cap.
  const bool cavity = rf.inner_contour &&
                      rf.inner.size() >= std::max(kCavityMinPoints, static_cast<std::size_t>(
                                                                        kCavityMinShare * static_cast<double>(in.points.size())));
  const auto cap = cavity ? std::nullopt : TopCapHeight(in.points, shape.base, shape.axis, in.threshold_m);
  const double rim = cavity ? std::max(ct.h_hi, rf.inner_contour->h_hi) : ct.h_hi;
  const double top = std::max(cap.value_or(rim - h0), 1e-3);
  const int k_max = ro.profile_samples - 1;
  auto outer_at = [&](double h) { return std::max(ct.Radius(h + h0), ro.min_radius_m); };
  for (int k = 0; k <= k_max; ++k) shape.profile.emplace_back(outer_at(top * k / k_max), top * k / k_max);
  if (cavity) {
    const Contour& inner = *rf.inner_contour;
    // The wall: how far inside the outer contour the inner wall's points lie, along its normal.
    std::vector<double> gap;
    for (int i : rf.inner) {
      const Eigen::Vector3d d = in.points.p.col(i) - rf.base;
      const double h = d.dot(rf.axis), s = ct.Slope(h);
      gap.push_back((ct.Radius(h) - (d - h * rf.axis).norm()) / std::sqrt(1 + s * s));
    }
    const double wall = std::max(Median(std::move(gap)), kMinWallM);
    // The inside of the bottom, if seen: a flat face inside the inner wall. If not, the cavity is
    // assumed to reach down to one wall's thickness above the support.
    std::vector<double> floor;
    const double cos_cap = std::cos(kFloorNormalDeg * M_PI / 180);
    for (Eigen::Index i = 0; i < in.points.p.cols(); ++i) {
      const Eigen::Vector3d d = in.points.p.col(i) - shape.base;
      const double h = d.dot(shape.axis);
      if (in.points.n.col(i).dot(shape.axis) > cos_cap && (d - h * shape.axis).norm() < inner.Radius(h + h0)) floor.push_back(h);
    }
    const double bottom = std::clamp(PlanarFacePosition(std::move(floor), kCavityMinPoints, in.threshold_m).value_or(wall),
                                     kMinWallM, top - kMinWallM);
    // Down the inner wall where it was seen, and one wall inside the outer one below that.
    auto inner_at = [&](double h) {
      const double c = h + h0, s = ct.Slope(c);
      const double r = c >= inner.h_lo && c <= inner.h_hi ? inner.Radius(c) : ct.Radius(c) - wall * std::sqrt(1 + s * s);
      return std::clamp(r, 0.0, outer_at(h) - kMinWallM);
    };
    for (int k = k_max; k >= 0; --k) {
      const double h = bottom + (top - bottom) * k / k_max;
      shape.profile.emplace_back(inner_at(h), h);
    }
    shape.profile.emplace_back(0.0, bottom);
  }
  Candidate c;
  c.params = shape;
  c.mesh = core::MakeRotationalMesh(shape, 0.0, in.mesh_segments);
  // Axis position 2, height 1, and the coefficients of each wall's contour.
  c.parameters = 3 + static_cast<int>(ct.c.size()) + (cavity ? static_cast<int>(rf.inner_contour->c.size()) + 1 : 0);
  c.distance = [shape](const Eigen::Vector3d& p) { return DistanceToRotational(shape, p); };
  // The wall nearest to p (the outer one, or a cavity's), or flat where the top or the bottom is nearer.
  const Contour inner_wall = cavity ? *rf.inner_contour : Contour{};
  const double bottom_h = shape.profile.back().y();  // the cavity's floor, or the top when closed
  c.surface_radius = [shape, ct, cavity, inner_wall, h0, top, bottom_h](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - shape.base;
    const double h = d.dot(shape.axis), r = (d - h * shape.axis).norm();
    double to_flat = std::min(std::abs(h), std::abs(h - top));
    if (cavity) to_flat = std::min(to_flat, std::abs(h - bottom_h));
    const double to_outer = std::abs(r - ct.Radius(h + h0));
    const double to_inner = cavity ? std::abs(r - inner_wall.Radius(h + h0)) : kFlat;
    if (to_flat < std::min(to_outer, to_inner)) return kFlat;
    return (to_outer <= to_inner ? ct : inner_wall).SmallerPrincipalRadius(h + h0);
  };
  return c;
}

}  // namespace s2g::modeling::internal
