#pragma once
/// Physics trial of a grasp (Bullet) in the whole ground-truth world: the gripper starts at a
/// pre-grasp pose back along the approach, approaches, closes under its force limit, lifts,
/// shakes and holds; the trial records how and when it failed.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/grasp/gripper.h"
#include "s2g/grasp/planner.h"

namespace s2g::grasp {

/// One body of a trial's world: dynamic (mass > 0) or static (mass 0: terrain, fixed clutter).
struct TrialBody {
  std::string name;
  core::TriangleMesh mesh;  ///< closed, world frame
  double mass_kg = 0.0;
};

/// The ground-truth world of a trial: every object, and the static boxes it stands in (the support
/// with its real extent, shelves, walls).
struct TrialScene {
  std::vector<TrialBody> bodies;
  std::size_t target = 0;  ///< index into bodies of the object grasped (must be dynamic)
  std::vector<std::pair<std::string, core::Box>> static_boxes;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< against gravity; the lift goes this way
  core::Status Validate() const;
};

/// A world of one object resting on `support`, a 4 m x 4 m x 0.1 m slab under that plane.
TrialScene SingleObjectScene(const core::TriangleMesh& object, double mass_kg, const core::Plane& support);

struct TrialOptions {
  double pre_grasp_m = kPreGraspM;  ///< the gripper starts this far back along the approach
  // Durations and speeds are chosen (the issue names the phases, not their pace): a Panda-like
  // 0.2 m/s, a 1 s shake at 2 Hz; the whole protocol simulates about 2.6 s.
  double approach_speed_mps = 0.20;
  double lift_m = 0.10;            ///< lift height along `up`
  double lift_speed_mps = 0.20;
  double shake_amplitude_m = 0.02;  ///< shake: ± this along the gripper's y (across the fingers)
  int shake_cycles = 2;
  double shake_s = 1.0;            ///< duration of the shake (2 cycles at 2 Hz: peaks of 3.2 m/s², 0.32 g)
  double hold_s = 0.5;             ///< hold time after the shake
  double settle_s = 0.2;           ///< the world settles before the gripper appears
  double close_speed_mps = 0.10;   ///< finger closing speed
  double max_close_s = 0.8;        ///< closing ends when the fingers stall or after this
  double grip_force_n = -1.0;      ///< motor force limit per finger; < 0 uses the gripper's max
  /// Coulomb μ of every pair with an object (Bullet multiplies the two bodies' friction: objects
  /// get μ, fingers and statics 1). Each trial draws μ ~ N(friction, friction_sigma) truncated to
  /// [0.1, 1] (friction_sigma 0: exactly `friction`).
  double friction = 0.5;
  double friction_sigma = 0.0;
  double time_step_s = 1.0 / 240.0;
  int solver_iterations = 100;
  double placement_noise_m = 0.0;    ///< σ of a random gripper position error, per axis (seeded)
  double placement_noise_rad = 0.0;  ///< σ of a random gripper rotation error, per axis (seeded)
  /// Success needs the object to have risen at least this fraction of lift_m...
  double min_lift_fraction = 0.5;
  /// ...and its centre of mass to have moved less than this relative to the gripper from the end of
  /// closing to the end of the hold. A rim pinch lets a mug or a bowl swing about the grasp axis in
  /// the shake, moving its centre of mass 10-17 mm while it stays held (measured on tabletop/mixed);
  /// 2 cm keeps those, while objects sliding out of the pads move 40-100 mm.
  double max_slip_m = 0.02;
  core::Status Validate() const;
};

/// Why a trial failed.
enum class TrialFailure { kNone, kPreGraspCollision, kApproachCollision, kMissed, kDropped, kSlipped };
/// "held", "pre-grasp collision", "approach collision", "missed", "dropped", "slipped".
std::string TrialFailureName(TrialFailure failure);

struct TrialResult {
  bool success = false;
  TrialFailure failure = TrialFailure::kNone;
  std::string collided_with;     ///< the body (or "palm"/"finger" side) hit before closing, if any
  double object_lift_m = 0.0;    ///< rise of the target's centre of mass along `up`
  double final_opening_m = 0.0;  ///< distance between the pads at the end
  bool touching_a = false, touching_b = false;  ///< the target touches finger a / b (the first two) at the end
  int fingers_touching = 0;  ///< fingers touching the target at the end (held needs >= 2)
  /// World-frame pad centre of finger a / b at the step it first touched the target while closing
  /// (a contact closer than 0.5 mm), if it did: where the simulated grasp met the object.
  std::optional<Eigen::Vector3d> pad_a_at_touch, pad_b_at_touch;
  double slip_m = 0.0;           ///< the target's displacement in the gripper frame, end of closing to end
  /// Seconds after the lift began at which the target stopped touching both fingers, if it did.
  std::optional<double> drop_time_s;
  double friction = 0.0;         ///< the μ this trial drew
  std::string message;
  core::Status status;           ///< ok when the simulation ran (whatever the outcome)
};

/// Runs the grasp on the scene's target. Convex bodies (mesh volume within 1% of its convex
/// hull's) become convex hull shapes; concave dynamic ones (bowls, mugs) GImpact meshes; static
/// meshes BVH triangle meshes. All shapes use a 1 mm collision margin. Bullet is linked in double
/// precision. `seed` drives the placement noise and the friction draw; the same inputs and seed
/// give the same result. Throws core::Error on invalid options, gripper or scene.
TrialResult RunGraspTrial(const TrialScene& scene, const GripperModel& gripper, const Grasp& grasp,
                          const TrialOptions& options, std::uint64_t seed);

/// The single-object form: RunGraspTrial(SingleObjectScene(object, mass, support), ...).
TrialResult RunGraspTrial(const core::TriangleMesh& ground_truth_object, double object_mass_kg,
                          const core::Plane& support, const GripperModel& gripper,
                          const Grasp& grasp, const TrialOptions& options, std::uint64_t seed);

/// Runs grasps[i] with seeds[i] in parallel (TBB, one Bullet world per trial; `threads` 0 = all
/// cores). Results do not depend on the thread count.
std::vector<TrialResult> RunGraspTrials(const TrialScene& scene, const GripperModel& gripper,
                                        const std::vector<Grasp>& grasps, const TrialOptions& options,
                                        const std::vector<std::uint64_t>& seeds, int threads = 0);

}  // namespace s2g::grasp
