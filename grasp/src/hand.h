#pragma once
// Hands of flexing fingers (GripperKind::kFlexingFingers): closing on the object and planning.
// Internal to the grasp module.
#include <optional>
#include <vector>

#include "collision_scene.h"
#include "s2g/grasp/gripper.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/quality.h"

namespace s2g::grasp::internal {

/// Where each finger of a hand stopped when it flexed at X_WG.
struct HandClosure {
  bool world_hit = false;  ///< a finger met the world (support, another object) before the object
  std::vector<double> flex_rad;                  ///< per finger: its angle at first contact, or max
  std::vector<std::optional<Contact>> contacts;  ///< per finger: its contact with the object
  /// The contacts of the fingers that met the object, in finger order.
  std::vector<Contact> Touching() const;
};

/// Flexes every finger from straight in 3° steps until its link meets the object (refined by
/// bisection to ~0.1°) or reaches max_flex. The contact is the object's point nearest to the link
/// just before it touches (FCL distance), with the inward normal of the object's own face there.
/// With check_world, a link that meets the world first stops there and sets world_hit.
HandClosure CloseHand(const CollisionScene& scene, const GripperModel& gripper, const core::Pose& X_WG,
                      double spread_rad, double patch_radius_m, bool check_world);

/// The open hand (straight fingers) at X_WG: [0] the palm, then the fingers.
std::vector<core::Box> OpenHandBoxes(const GripperModel& gripper, const core::Pose& X_WG, double spread_rad);

/// PlanGrasps for a hand of flexing fingers (planner.h).
GraspPlan PlanHandGrasps(const core::TriangleMesh& object, const core::Plane& support,
                         const std::vector<const core::TriangleMesh*>& obstacles, const GripperModel& gripper,
                         const GraspPlanOptions& options, core::Rng& rng);

/// ε of a hand's grasp re-closed on `object` (EpsilonOn).
double HandEpsilonOn(const core::TriangleMesh& object, const Grasp& grasp, const GripperModel& gripper,
                     const GraspPlanOptions& options);

}  // namespace s2g::grasp::internal
