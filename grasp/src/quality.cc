#include "s2g/grasp/quality.h"

#include <Eigen/SVD>
#include <cmath>
#include <sstream>

#include "qhull_util.h"

namespace s2g::grasp {

double SoftContactTorsionalFriction(double friction, double radius_m) {
  return 2.0 / 3.0 * friction * radius_m;
}

core::Status QualityOptions::Validate() const {
  std::ostringstream err;
  if (!(friction >= 0) || !std::isfinite(friction))
    err << "friction must be finite and >= 0 (got " << friction << "); ";
  if (cone_edges < 3) err << "cone_edges must be >= 3 (got " << cone_edges << "); ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("QualityOptions: " + s);
}

GraspQuality FerrariCannyL1(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                            double torque_scale_m, const QualityOptions& options) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (!(torque_scale_m > 0))
    throw core::Error("FerrariCannyL1: torque_scale_m must be > 0 (got " +
                      std::to_string(torque_scale_m) + ")");
  if (contacts.empty()) throw core::Error("FerrariCannyL1: no contacts");

  int count = 0;
  for (const Contact& c : contacts) count += options.cone_edges * (c.torsional_friction_m > 0 ? 2 : 1);
  Eigen::MatrixXd wrenches(6, count);
  int col = 0;
  for (const Contact& c : contacts) {
    const double norm = c.normal.norm();
    if (!(std::abs(norm - 1.0) < 1e-6))
      throw core::Error("FerrariCannyL1: contact normal is not unit (norm " + std::to_string(norm) + ")");
    if (c.torsional_friction_m < 0)
      throw core::Error("FerrariCannyL1: negative torsional_friction_m");
    const Eigen::Vector3d n = c.normal;
    const Eigen::Vector3d t1 = core::AnyOrthogonal(n);
    const Eigen::Vector3d t2 = n.cross(t1);
    const Eigen::Vector3d r = c.position - center;
    for (int j = 0; j < options.cone_edges; ++j) {
      const double theta = 2.0 * M_PI * j / options.cone_edges;
      const Eigen::Vector3d f =
          n + options.friction * (std::cos(theta) * t1 + std::sin(theta) * t2);
      const Eigen::Vector3d tau = r.cross(f) / torque_scale_m;
      if (c.torsional_friction_m > 0) {
        const Eigen::Vector3d torsion = c.torsional_friction_m / torque_scale_m * n;
        wrenches.col(col).head<3>() = f;
        wrenches.col(col++).tail<3>() = tau + torsion;
        wrenches.col(col).head<3>() = f;
        wrenches.col(col++).tail<3>() = tau - torsion;
      } else {
        wrenches.col(col).head<3>() = f;
        wrenches.col(col++).tail<3>() = tau;
      }
    }
  }

  GraspQuality q;
  // A wrench set of rank < 6 spans a flat hull: the origin cannot be interior, ε = 0. Checking
  // the rank first also keeps Qhull away from its "initial simplex is flat" error.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(wrenches);
  svd.setThreshold(1e-9);
  q.rank = static_cast<int>(svd.rank());
  if (q.rank < 6) return q;

  const internal::HullSummary hull = internal::ComputeHull(wrenches);
  if (!hull.status.ok()) {
    q.status = hull.status;
    return q;
  }
  if (hull.min_inner_distance > 0) {
    q.epsilon = hull.min_inner_distance;
    q.force_closed = true;
  }
  return q;
}

}  // namespace s2g::grasp
