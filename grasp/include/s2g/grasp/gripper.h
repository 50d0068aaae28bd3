#pragma once
/// Parallel-jaw gripper geometry.
///
/// Gripper frame G: origin midway between the two finger-pad centres, x = closing direction (finger
/// a sits at -x, finger b at +x and they move towards each other along x), z = approach direction
/// (from the palm towards the object), y = z × x. Metres throughout.
#include <array>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// How far back along the approach a grasp starts (the trial's pre-grasp pose, and the approach the
/// planner checks): 5 cm, issue 8's protocol.
constexpr double kPreGraspM = 0.05;

/// Dimensions of a two-finger parallel-jaw gripper, in metres (and newtons, kilograms), as a
/// gripper file gives them (grasp/grippers/*.yaml; LoadGripper).
/// Each finger is a box: `finger_thickness_m` along x, `finger_width_m` along y, `finger_length_m`
/// along z; its pad is the inner face's last `pad_length_m` towards the tip. The pad centre is the
/// point of G's x axis at x = ±opening/2, so a finger spans z ∈ [pad_length/2 - finger_length,
/// pad_length/2] in G. The palm is a box of `palm_size_m` centred on G's z axis whose face towards
/// the object lies at z = pad_length/2 - finger_length. The two fingers are mirrored (one drive).
struct GripperModel {
  std::string name;
  double max_opening_m = 0.0;      ///< largest distance between the pads
  double finger_thickness_m = 0.0;
  double finger_width_m = 0.0;     ///< along y
  double finger_length_m = 0.0;    ///< along z, palm face to finger tip
  double pad_length_m = 0.0;       ///< along z, the part of the inner face that grasps
  Eigen::Vector3d palm_size_m = Eigen::Vector3d::Zero();  ///< x (closing), y, z (approach) extents
  /// Continuous grip force: the squeeze between the pads.
  double max_grip_force_n = 0.0;
  double finger_mass_kg = 0.0;

  /// The Franka Emika Panda hand: LoadGripper("panda") (grasp/grippers/panda.yaml, with its sources).
  static GripperModel Panda();
  core::Status Validate() const;
};

/// Parses a gripper file (YAML: name, max_opening_m, max_grip_force_n, palm_size_m [x, y, z],
/// finger {thickness_m, width_m, length_m, pad_length_m, mass_kg}). Unknown keys, missing keys, wrong
/// types and non-positive sizes fail with "source:line: key: problem".
core::Result<GripperModel> ParseGripper(const std::string& yaml_text, const std::string& source);
/// Loads a built-in gripper by name ("panda", "robotiq_2f85") or a gripper file by path.
core::Result<GripperModel> LoadGripper(const std::string& name_or_path);
/// Names of the built-in grippers (the files of grasp/grippers/), sorted.
std::vector<std::string> BuiltinGripperNames();

/// The three boxes of the gripper at the given opening (distance between the pads), posed in the
/// world by X_WG: [0] palm, [1] finger a (at -x), [2] finger b (at +x).
std::array<core::Box, 3> GripperBoxes(const GripperModel& gripper, double opening_m,
                                      const core::Pose& X_WG);

/// The 8 corners of a box, world frame.
std::array<Eigen::Vector3d, 8> BoxCorners(const core::Box& box);

}  // namespace s2g::grasp
