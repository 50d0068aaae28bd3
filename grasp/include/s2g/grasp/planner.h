#pragma once
/// Grasp planning on a triangle mesh: antipodal contact pairs for parallel jaws; approach to
/// contact and close-until-contact for hands of flexing fingers.
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/grasp/gripper.h"
#include "s2g/grasp/quality.h"
#include "s2g/grasp/robust.h"

namespace s2g::grasp {

/// One grasp candidate, world frame, metres.
struct Grasp {
  core::Pose X_WG = core::Pose::Identity();  ///< gripper frame G (see gripper.h) in the world
  double width_m = 0.0;                      ///< distance between the two contacts
  Eigen::Vector3d contact_a = Eigen::Vector3d::Zero();  ///< under finger a (at -x of G)
  Eigen::Vector3d contact_b = Eigen::Vector3d::Zero();  ///< under finger b (at +x of G)
  Eigen::Vector3d normal_a = Eigen::Vector3d::Zero();   ///< outward unit surface normal at a
  Eigen::Vector3d normal_b = Eigen::Vector3d::Zero();   ///< outward unit surface normal at b
  double epsilon = 0.0;         ///< Ferrari–Canny L1 ε at the planned contacts and μ (quality.h)
  double robust_epsilon = 0.0;  ///< mean ε under pose and friction perturbations (robust.h)
  double wrench_volume = 0.0;   ///< grasp-wrench-space volume at the planned contacts and μ
  /// Smallest μ of MinFrictionLadder() (0.2 … 1.2) at which the contacts are force-closed; < 0 when
  /// none is.
  double min_friction = -1.0;
  bool collision_free = false;  ///< approach, closing fingers and palm clear of the planning world
  /// Flexing-finger hands: the spread; per finger the flex angle at which it met the object
  /// (max_flex when it met nothing); the contacts of the fingers that met it, in finger order
  /// (contact_a/b and normal_a/b repeat the first two).
  double spread_rad = 0.0;
  std::vector<double> flex_rad;
  std::vector<Contact> contacts;
};

struct GraspPlanOptions {
  int num_candidates = 100;   ///< antipodal contact pairs to find (each gives approach_samples grasps)
  /// Parallel jaws: past num_candidates pairs, sampling goes on until this many grasps are
  /// collision-free and force-closed (4: the experiment runs the best 2). A thin rim (a bowl's, a
  /// mug's) gives few: of 800 candidates on tabletop/mixed's modelled bowl 2 were (the palm meets
  /// the table or the finger the curved wall on the rest).
  int min_good_grasps = 4;
  /// ... but stops at this many pairs (each costs approach_samples FCL checks, about 1 ms each).
  int max_candidates = 800;
  int max_surface_samples = 4000;  ///< surface points tried before giving up
  /// Coulomb friction μ between pad and object, used for antipodality and ε. 0.5 is a typical
  /// rubber-pad-on-cardboard/plastic value (Dex-Net uses 0.5 as well).
  double friction = 0.5;
  int cone_edges = 8;          ///< friction-cone edges for ε
  ContactModel contact_model = ContactModel::kSoft;  ///< how the pads transmit wrenches (quality.h)
  RobustQualityOptions robust;  ///< perturbations of the robust ε, which ranks the grasps
  int approach_samples = 8;    ///< approach directions (rotations about the grasp axis) per pair
  /// The grasp axis at a sampled point deviates from the inward normal by a random tangent offset
  /// of at most this fraction of μ (1 = the whole friction cone, as Dex-Net samples). Larger tilts
  /// rarely pass the pad check on flat faces: the pad's edge touches before its centre.
  double axis_cone_fraction = 0.25;
  /// Radius of the pad's contact patch: the soft contact's torsion (quality.h).
  double pad_contact_radius_m = 0.005;
  double support_clearance_m = 0.002;  ///< the gripper must stay this far above the support plane
  /// How far in front of its contact a closing finger may first touch the object and still count
  /// as a pad contact (the rest of the finger must not hit anything before the pad does).
  double closing_tolerance_m = 0.002;
  /// The open gripper's approach, from this far back along G's z, must be clear too (the trial's
  /// pre-grasp distance, TrialOptions::pre_grasp_m).
  double approach_m = kPreGraspM;
  /// Flexing-finger hands: the open hand moves in along the approach until it touches the object
  /// or the world, then backs off this much before the fingers close.
  double hand_standoff_m = 0.002;
  /// Flexing-finger hands: the spreads tried, as fractions of the gripper's max spread (a BH8 at
  /// 0 wraps two fingers against the thumb; at 1/3 of 180° the three are 120° apart).
  std::vector<double> hand_spread_fractions = {0.0, 1.0 / 6.0, 1.0 / 3.0, 0.5};
  core::Status Validate() const;
};

struct GraspPlan {
  /// All grasps, best first: collision-free and force-closed by decreasing robust ε (ties: ε, then
  /// approach most against the support normal first), then the rest.
  std::vector<Grasp> grasps;
  int sampled = 0;          ///< grasps evaluated (antipodal pairs × approach samples)
  int collision_free = 0;
  int force_closed = 0;     ///< collision-free and ε > 0
  core::Status status;      ///< fails when no collision-free, force-closed grasp was found
};

/// Parallel jaws: samples antipodal contact pairs on `object` (world frame; closed, or open such as a partial view
/// triangulated as seen, whose ε is taken about its surface's centroid), scores them by ε, the
/// robust ε (computed once per pair, on pairs with a collision-free approach: its perturbations are
/// isotropic, so the approach about the grasp axis does not change it), the wrench-space volume and
/// the minimum friction, tries
/// `approach_samples` approach directions each and checks the gripper with FCL against the object
/// and the support. `support` is the table plane (normal up, the object above it); no part of the
/// gripper may go below it. Same rng state and inputs give identical plans.
/// Flexing-finger hands (GraspIt's approach-to-contact): `num_candidates` poses, each an approach
/// against the normal of a surface sample (tilted by up to axis_cone_fraction × atan μ), a random
/// roll and a spread of hand_spread_fractions; the open hand moves in to contact and backs off
/// hand_standoff_m, each finger flexes until it meets the object (FCL, 3° steps refined to 0.1°),
/// and ε is taken over the contacts (Qhull, soft contacts). A finger that meets the world first,
/// or an approach that is not clear, makes the grasp not collision-free.
/// Throws core::Error on invalid options/gripper or an empty mesh.
GraspPlan PlanGrasps(const core::TriangleMesh& object, const core::Plane& support,
                     const GripperModel& gripper, const GraspPlanOptions& options, core::Rng& rng);

/// The same, with the rest of the planning world: `obstacles` are the other modelled objects (closed
/// meshes, world frame). The open gripper on its approach, the closing fingers and the palm must be
/// clear of them too.
GraspPlan PlanGrasps(const core::TriangleMesh& object, const core::Plane& support,
                     const std::vector<const core::TriangleMesh*>& obstacles, const GripperModel& gripper,
                     const GraspPlanOptions& options, core::Rng& rng);

/// ε of a planned grasp re-evaluated on another mesh (the ground truth): the jaws close at X_WG
/// (CloseJaws, robust.h), or the hand's fingers flex at its spread, on `object` and ε is taken with `object`'s own centroid and max radius.
/// 0 when the jaws meet nothing or start inside it.
double EpsilonOn(const core::TriangleMesh& object, const Grasp& grasp, const GripperModel& gripper,
                 const GraspPlanOptions& options);

/// FCL check of the gripper posed at X_WG with the given pad opening against the object and the
/// solid below `support` (shrunk by `support_clearance_m`). True when anything collides, or a
/// gripper box lies inside the object.
bool GripperInCollision(const core::TriangleMesh& object, const core::Plane& support,
                        const GripperModel& gripper, const core::Pose& X_WG, double opening_m,
                        double support_clearance_m = 0.0);

}  // namespace s2g::grasp
