// Candidate: an oriented box standing on the support (the paper's box fit, Sec. IV-C).
#include "../candidates.h"

namespace s2g::modeling::internal {

std::optional<Candidate> FitBoxCandidate(const CandidateInput& in, core::Rng& rng) {
  BoxFitOptions bo;
  bo.inlier_threshold_m = in.threshold_m;
  const BoxFit bf = FitBoxOnPlane(in.points, in.support, bo, rng);
  if (!bf.status.ok()) return std::nullopt;
  Candidate c;
  c.params = bf.box;
  c.mesh = core::MakeBoxMesh(bf.box);
  c.distance = [box = bf.box](const Eigen::Vector3d& p) { return DistanceToBox(box, p); };
  c.surface_radius = [](const Eigen::Vector3d&) { return kFlat; };  // flat faces (the edges are not weighed)
  c.parameters = 6; // on the support: position 2, yaw 1, size 3
  return c;
}

}  // namespace s2g::modeling::internal
