#pragma once
/// Physics trial of a grasp (Bullet): place the open gripper, close under a force limit, lift, hold.
#include <cstdint>
#include <optional>
#include <string>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/grasp/gripper.h"
#include "s2g/grasp/planner.h"

namespace s2g::grasp {

struct TrialOptions {
  double lift_m = 0.10;          ///< lift height along the support normal
  double lift_speed_mps = 0.10;
  double hold_s = 1.0;           ///< hold time after the lift
  double settle_s = 0.3;         ///< object settles on the support before the gripper appears
  double close_speed_mps = 0.10;  ///< finger closing speed
  double max_close_s = 0.8;      ///< closing phase ends when both fingers stall or after this
  double grip_force_n = -1.0;    ///< motor force limit per finger; < 0 uses the gripper's max
  /// Effective Coulomb μ of finger/object and object/support pairs. (Bullet combines the friction
  /// of two bodies as the product μ1·μ2: the object gets μ, fingers and support 1.)
  double friction = 0.5;
  double time_step_s = 1.0 / 240.0;
  int solver_iterations = 50;
  double placement_noise_m = 0.0;    ///< σ of a random gripper position error (seeded)
  double placement_noise_rad = 0.0;  ///< σ of a random gripper rotation error (seeded)
  /// The object counts as held when it rose at least this fraction of lift_m.
  double min_lift_fraction = 0.5;
  core::Status Validate() const;
};

struct TrialResult {
  bool success = false;        ///< object lifted and still touching both fingers after the hold
  double object_lift_m = 0.0;  ///< rise of the object's centre of mass along the support normal
  double final_opening_m = 0.0;  ///< distance between the pads at the end
  bool touching_a = false, touching_b = false;  ///< object touches finger a / b at the end
  /// World-frame pad centre of finger a / b at the step it first touched the object while closing
  /// (a contact closer than 0.5 mm), if it did: where the simulated grasp met the object.
  std::optional<Eigen::Vector3d> pad_a_at_touch, pad_b_at_touch;
  std::string message;
  core::Status status;         ///< ok when the simulation ran (whatever the outcome)
};

/// Runs the grasp on the ground-truth object (closed mesh, world frame, resting on `support`) of
/// the given mass (uniform density). Convex objects (mesh volume within 1% of its convex hull's)
/// become a convex hull shape; concave ones (bowls, mugs) a GImpact triangle mesh. All shapes use a
/// 1 mm collision margin. Bullet is linked in double precision. `seed` drives the placement noise;
/// the same inputs and seed give the same result.
/// Throws core::Error on invalid options, gripper, mass or an empty mesh.
TrialResult RunGraspTrial(const core::TriangleMesh& ground_truth_object, double object_mass_kg,
                          const core::Plane& support, const GripperModel& gripper,
                          const Grasp& grasp, const TrialOptions& options, std::uint64_t seed);

}  // namespace s2g::grasp
