#pragma once
/// Parallel-jaw gripper geometry.
///
/// Gripper frame G: origin midway between the two finger-pad centres, x = closing direction (finger
/// a sits at -x, finger b at +x and they move towards each other along x), z = approach direction
/// (from the palm towards the object), y = z × x. Metres throughout.
#include <array>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// How far back along the approach a grasp starts (the trial's pre-grasp pose, and the approach the
/// planner checks): 5 cm, issue 8's protocol.
constexpr double kPreGraspM = 0.05;

/// Dimensions of a two-finger parallel-jaw gripper, in metres (and newtons, kilograms).
/// Each finger is a box: `finger_thickness_m` along x, `finger_width_m` along y, `finger_length_m`
/// along z; its pad is the inner face's last `pad_length_m` towards the tip. The pad centre is the
/// point of G's x axis at x = ±opening/2, so a finger spans z ∈ [pad_length/2 - finger_length,
/// pad_length/2] in G. The palm is a box of `palm_size_m` centred on G's z axis whose face towards
/// the object lies at z = pad_length/2 - finger_length.
struct GripperModel {
  double max_opening_m = 0.08;     ///< largest distance between the pads
  double finger_thickness_m = 0.012;
  double finger_width_m = 0.02;    ///< along y
  double finger_length_m = 0.054;  ///< along z, palm face to finger tip
  double pad_length_m = 0.02;      ///< along z, the part of the inner face that grasps
  Eigen::Vector3d palm_size_m{0.20, 0.06, 0.06};  ///< x (closing), y, z (approach) extents
  /// Continuous grip force: the squeeze between the pads (each finger drive is limited to it).
  double max_grip_force_n = 70.0;
  double finger_mass_kg = 0.05;

  /// Franka Emika Panda hand (approximate; see gripper.cc for the sources).
  static GripperModel Panda();
  core::Status Validate() const;
};

/// The three boxes of the gripper at the given opening (distance between the pads), posed in the
/// world by X_WG: [0] palm, [1] finger a (at -x), [2] finger b (at +x).
std::array<core::Box, 3> GripperBoxes(const GripperModel& gripper, double opening_m,
                                      const core::Pose& X_WG);

/// The 8 corners of a box, world frame.
std::array<Eigen::Vector3d, 8> BoxCorners(const core::Box& box);

}  // namespace s2g::grasp
