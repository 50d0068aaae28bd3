#pragma once
/// Grasp quality in wrench space: the Ferrari–Canny L1 measure ε, the grasp-wrench-space volume and
/// the minimum-friction score.
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// A contact between a finger and the object, world frame.
struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< p_WC, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, pointing INTO the object
  /// Radius of the pad's contact patch (a disk about `position` in the tangent plane), metres.
  /// Used by the soft and pad contact models; point contacts ignore it.
  double patch_radius_m = 0.0;
};

/// How a finger's contact transmits wrenches.
enum class ContactModel {
  /// Coulomb point contact: the friction cone, linearised by `cone_edges` edges. Two point
  /// contacts cannot resist a torque about the line through them (ε = 0).
  kPoint,
  /// Soft contact with the friction (limit-surface) ellipsoid of Howe & Cutkosky: tangential force
  /// f_t and torsion τ_n about the normal obey |f_t|²/μ² + τ_n²/γ² <= f_n², γ = (2/3) μ r for a disk
  /// patch of radius r under uniform pressure. Linearised by points of the ellipsoid's surface at
  /// unit normal force: `cone_edges` on the equator (pure friction), `cone_edges`/2 + 2 on each of
  /// the ±45° latitude rings (20 in all at 8 cone edges, as GraspIt's soft contact), and the two
  /// pure-torsion wrenches ±γ kept as separate primitives.
  kSoft,
  /// A pad as several point contacts: `pad_points` points evenly spaced on the patch's rim, each
  /// with its own friction cone (torsion then comes from the points' tangential forces).
  kPad,
};

/// Torsional friction coefficient of a pad whose contact patch is a disk of radius `radius_m`
/// under uniform pressure: (2/3) μ r, in metres.
double SoftContactTorsionalFriction(double friction, double radius_m);

struct QualityOptions {
  double friction = 0.5;  ///< Coulomb coefficient μ between finger and object (cone half-angle atan μ)
  int cone_edges = 8;     ///< edges of the polyhedral friction cone (Ferrari & Canny; Dex-Net: 8)
  ContactModel model = ContactModel::kSoft;
  int pad_points = 4;     ///< points per pad of the kPad model
  bool volume = false;    ///< also compute the grasp-wrench-space volume (Qhull FA; slower)
  /// Always take the 6-D Qhull hull, even for two soft contacts, where ε has a closed form over
  /// pairs of the contacts' facets (quality.cc) that gives the same value ~100x faster. For
  /// cross-checks and the benchmark's peer.
  bool use_qhull = false;
  core::Status Validate() const;
};

struct GraspQuality {
  double epsilon = 0.0;        ///< Ferrari–Canny L1 ε (dimensionless: unit total normal force)
  double volume = 0.0;         ///< volume of the primitive wrenches' hull (when asked for)
  bool force_closed = false;   ///< ε > 0: the origin is strictly inside the wrench hull
  int rank = 0;                ///< rank of the primitive wrench set (6 for a full-dimensional hull)
  core::Status status;         ///< ok, or why Qhull failed on a full-rank wrench set
};

/// The primitive wrenches of the contacts (6 × m, force over torque / torque_scale_m), as
/// `options.model` linearises them. The tangent basis of a contact is t1 = core::AnyOrthogonal(n),
/// t2 = n × t1; a friction-cone edge at angle θ is f = n + μ (cos θ t1 + sin θ t2), θ = 2πj/edges.
Eigen::MatrixXd PrimitiveWrenches(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                                  double torque_scale_m, const QualityOptions& options);

/// Ferrari–Canny L1 ε: radius of the largest ball around the origin inside the convex hull of the
/// primitive contact wrenches (PrimitiveWrenches). `center` is normally the object's centroid and
/// `torque_scale_m` its max radius (largest distance from the centroid to the surface), which
/// makes torques commensurate with forces and ε invariant to the object's scale. The hull is
/// computed by reentrant Qhull. Throws core::Error on invalid options, a non-positive torque scale,
/// an empty contact list or a non-unit normal.
GraspQuality FerrariCannyL1(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                            double torque_scale_m, const QualityOptions& options);

/// The friction values the minimum-friction score tries, smallest first: 0.2, 0.3, ..., 1.2.
std::vector<double> MinFrictionLadder();

/// The minimum-friction score: the smallest μ of MinFrictionLadder() at which the contacts are
/// force-closed (ε > 0; a soft contact's torsion γ grows with μ too), or a negative value when
/// they are not force-closed at any of them. `options.friction` is ignored.
double MinForceClosureFriction(const std::vector<Contact>& contacts, const Eigen::Vector3d& center,
                               double torque_scale_m, const QualityOptions& options);

}  // namespace s2g::grasp
