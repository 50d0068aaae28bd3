#pragma once
/// Gripper geometry: parallel jaws (two mirrored prismatic fingers) or a hand of N fingers hinged
/// on the palm that flex towards it (a three-finger hand in the manner of the Barrett BH8).
///
/// Parallel jaws, gripper frame G: origin midway between the two finger-pad centres, x = closing
/// direction (finger a sits at -x, finger b at +x and they move towards each other along x), z =
/// approach direction (from the palm towards the object), y = z × x.
/// Flexing fingers, gripper frame G: origin at the centre of the palm's face, z = approach (out of
/// the palm, along the straight fingers), x and y in the palm face. Metres throughout.
#include <array>
#include <string>
#include <vector>

#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::grasp {

/// How far back along the approach a grasp starts (the trial's pre-grasp pose, and the approach the
/// planner checks): 5 cm, issue 8's protocol.
constexpr double kPreGraspM = 0.05;

enum class GripperKind { kParallelJaw, kFlexingFingers };

/// A finger of a flexing-finger hand: one rigid link (a box finger_thickness × finger_width ×
/// finger_length) hinged on the palm face. Straight (flex 0) it points along G's z; flexing by θ
/// turns its tip towards `direction` (a unit vector of the palm plane), so the link's axis is
/// cos θ z + sin θ d. Its inner face (towards d) passes through the hinge line; the pad is the
/// inner face's last pad_length_m towards the tip. (Simplified kinematics: the BH8's two coupled
/// links per finger are one link here.)
struct FlexFinger {
  Eigen::Vector2d base_m = Eigen::Vector2d::Zero();  ///< hinge centre in the palm face (G's x, y)
  double direction_rad = 0.0;  ///< flex direction at spread 0, angle from G's x about z
  /// The spread turns the finger about the palm normal through its base by spread_sign × spread
  /// (-1, 0 or +1; 0 = a fixed finger, the BH8's F3).
  int spread_sign = 0;
};

/// Dimensions of a gripper, in metres (and newtons, kilograms), as a
/// gripper file gives them (grasp/grippers/*.yaml; LoadGripper).
/// Each finger is a box: `finger_thickness_m` along x, `finger_width_m` along y, `finger_length_m`
/// along z; its pad is the inner face's last `pad_length_m` towards the tip. The pad centre is the
/// point of G's x axis at x = ±opening/2, so a finger spans z ∈ [pad_length/2 - finger_length,
/// pad_length/2] in G. The palm is a box of `palm_size_m` centred on G's z axis whose face towards
/// the object lies at z = pad_length/2 - finger_length. The two fingers are mirrored (one drive).
struct GripperModel {
  std::string name;
  GripperKind kind = GripperKind::kParallelJaw;
  double max_opening_m = 0.0;      ///< parallel jaws: largest distance between the pads
  double finger_thickness_m = 0.0;
  double finger_width_m = 0.0;     ///< along y
  double finger_length_m = 0.0;    ///< along z, palm face to finger tip
  double pad_length_m = 0.0;       ///< along z, the part of the inner face that grasps
  Eigen::Vector3d palm_size_m = Eigen::Vector3d::Zero();  ///< x (closing), y, z (approach) extents
  /// Continuous grip force: the squeeze between the pads (flexing fingers: each finger's force at
  /// its pad centre; its hinge torque is this × the hinge-to-pad-centre distance).
  double max_grip_force_n = 0.0;
  double finger_mass_kg = 0.0;
  // Flexing fingers only:
  std::vector<FlexFinger> fingers;
  double max_spread_rad = 0.0;
  double max_flex_rad = 0.0;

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

/// Flexing fingers: the unit flex direction of finger `i` at the given spread, in G.
Eigen::Vector3d FingerDirection(const GripperModel& gripper, std::size_t i, double spread_rad);
/// Flexing fingers: finger `i`'s link at spread and flex angle θ, posed in the world by X_WG (box
/// axes: inner normal, hinge axis z × d, link axis).
core::Box FlexFingerBox(const GripperModel& gripper, std::size_t i, double spread_rad, double flex_rad,
                        const core::Pose& X_WG);
/// Flexing fingers: the palm box, behind the palm face.
core::Box PalmBox(const GripperModel& gripper, const core::Pose& X_WG);
/// Flexing fingers: the hinge-to-pad-centre distance along a finger.
double PadLever(const GripperModel& gripper);

/// The 8 corners of a box, world frame.
std::array<Eigen::Vector3d, 8> BoxCorners(const core::Box& box);

}  // namespace s2g::grasp
