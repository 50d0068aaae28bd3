#pragma once
/// Grasp quality in wrench space: the Ferrari–Canny L1 measure ε.
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// A contact between a finger and the object, world frame.
///
/// Two point contacts can never resist a torque about the line through them, so their wrench set
/// is flat (ε = 0). A finger pad is therefore modelled as a soft contact (as in Dex-Net): besides the
/// friction cone it can resist a torsional moment about the contact normal of up to
/// `torsional_friction_m` × (normal force).
struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< p_WC, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, pointing INTO the object
  double torsional_friction_m = 0.0;  ///< max torsion / normal force, metres; 0 = point contact
};

/// Torsional friction coefficient of a pad whose contact patch is a disk of radius `radius_m`
/// under uniform pressure: (2/3) μ r, in metres.
double SoftContactTorsionalFriction(double friction, double radius_m);

struct QualityOptions {
  double friction = 0.5;  ///< Coulomb coefficient μ between finger and object (cone half-angle atan μ)
  int cone_edges = 8;     ///< edges of the polyhedral friction cone
  core::Status Validate() const;
};

struct GraspQuality {
  double epsilon = 0.0;        ///< Ferrari–Canny L1 ε (dimensionless: unit total normal force)
  bool force_closed = false;   ///< ε > 0: the origin is strictly inside the wrench hull
  int rank = 0;                ///< rank of the primitive wrench set (6 for a full-dimensional hull)
  core::Status status;         ///< ok, or why Qhull failed on a full-rank wrench set
};

/// Ferrari–Canny L1 ε: radius of the largest ball around the origin inside the convex hull of the
/// primitive contact wrenches. Each contact contributes `cone_edges` unit-normal-force cone edges
/// f = n + μ (cos θ t1 + sin θ t2), with torque (p - center) × f / torque_scale_m, each twice for a
/// soft contact with an added torsion ± torsional_friction_m · n / torque_scale_m. The tangent basis
/// is t1 = core::AnyOrthogonal(n), t2 = n × t1. `center` is normally the object's centroid and
/// `torque_scale_m` its max radius (largest distance from the centroid to the surface), which
/// makes torques commensurate with forces. The hull is computed by reentrant Qhull.
/// Throws core::Error on invalid options, a non-positive torque scale or an empty contact list.
GraspQuality FerrariCannyL1(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                            double torque_scale_m, const QualityOptions& options);

}  // namespace s2g::grasp
