// Candidate: an upright cylinder standing on the support (the paper's cylinder fit, Sec. IV-C), its
// base on the support and its top at the top cap, or at the highest points when no cap was seen.
#include "../candidates.h"

namespace s2g::modeling::internal {

std::optional<Candidate> FitCylinderCandidate(const CandidateInput& in, core::Rng& rng) {
  CylinderFitOptions co;
  co.inlier_threshold_m = in.threshold_m;
  co.axis_prior = in.support.normal;
  const CylinderFit cf = FitCylinder(in.points, co, rng);
  if (!cf.status.ok()) return std::nullopt;
  core::Cylinder c = cf.cylinder;
  if (c.axis.dot(in.support.normal) < 0) c.axis = -c.axis;
  const Eigen::Vector3d base = OnSupport(c.center, c.axis, in.support);
  double top;
  if (const auto cap = TopCapHeight(in.points, base, c.axis, in.threshold_m)) {
    top = *cap;
  } else {
    std::vector<double> h;
    for (Eigen::Index i = 0; i < in.points.p.cols(); ++i) h.push_back((in.points.p.col(i) - base).dot(c.axis));
    top = TopHeight(std::move(h));
  }
  c.height = std::max(top, 1e-3);
  c.center = base + 0.5 * c.height * c.axis;
  Candidate out;
  out.params = c;
  out.mesh = core::MakeCylinderMesh(c, in.mesh_segments);
  out.distance = [c](const Eigen::Vector3d& p) { return DistanceToCylinder(c, p); };
  // The side's radius, or flat where the nearest surface is a cap.
  out.surface_radius = [c](const Eigen::Vector3d& p) {
    const Eigen::Vector3d v = p - c.center;
    const double h = v.dot(c.axis), r = (v - h * c.axis).norm();
    return std::abs(r - c.radius) <= std::abs(std::abs(h) - 0.5 * c.height) ? c.radius : kFlat;
  };
  out.parameters = 6; // axis 4, radius, height
  return out;
}

}  // namespace s2g::modeling::internal
