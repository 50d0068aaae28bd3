#include "s2g/grasp/gripper.h"

#include <cmath>
#include <sstream>

namespace s2g::grasp {

GripperModel GripperModel::Panda() {
  // Franka Emika Panda hand. Sources (approximate; the real fingers are not boxes):
  // - Franka datasheet: stroke 80 mm (40 mm per finger), continuous grip force 70 N.
  // - franka_description (panda_hand URDF): finger joints 0.0584 m below the hand flange, TCP
  //   0.1034 m below it, i.e. the pad centre ~0.045 m beyond the palm; fingers ~0.02 m wide.
  // - Hand body ~0.20 m across the closing direction, ~0.06 m deep and 0.0584 m tall.
  GripperModel g;
  g.max_opening_m = 0.08;
  g.finger_thickness_m = 0.012;
  g.finger_width_m = 0.02;
  g.pad_length_m = 0.02;
  g.finger_length_m = 0.045 + 0.5 * g.pad_length_m;
  g.palm_size_m = Eigen::Vector3d(0.20, 0.06, 0.0584);
  g.max_grip_force_n = 70.0;
  g.finger_mass_kg = 0.05;
  return g;
}

core::Status GripperModel::Validate() const {
  std::ostringstream err;
  if (!(max_opening_m > 0)) err << "max_opening_m must be > 0 (got " << max_opening_m << "); ";
  if (!(finger_thickness_m > 0)) err << "finger_thickness_m must be > 0 (got " << finger_thickness_m << "); ";
  if (!(finger_width_m > 0)) err << "finger_width_m must be > 0 (got " << finger_width_m << "); ";
  if (!(pad_length_m > 0) || !(finger_length_m >= pad_length_m))
    err << "need 0 < pad_length_m <= finger_length_m (got " << pad_length_m << ", "
        << finger_length_m << "); ";
  if (!(palm_size_m.minCoeff() > 0)) err << "palm_size_m must be positive; ";
  if (!(palm_size_m.x() >= max_opening_m + 2 * finger_thickness_m))
    err << "palm_size_m.x (" << palm_size_m.x() << ") must span the open fingers ("
        << max_opening_m + 2 * finger_thickness_m << "); ";
  if (!(max_grip_force_n > 0)) err << "max_grip_force_n must be > 0 (got " << max_grip_force_n << "); ";
  if (!(finger_mass_kg > 0)) err << "finger_mass_kg must be > 0 (got " << finger_mass_kg << "); ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("GripperModel: " + s);
}

std::array<core::Box, 3> GripperBoxes(const GripperModel& gripper, double opening_m,
                                      const core::Pose& X_WG) {
  const Eigen::Matrix3d R = X_WG.linear();
  const double tip_z = 0.5 * gripper.pad_length_m;
  const double palm_face_z = tip_z - gripper.finger_length_m;
  std::array<core::Box, 3> boxes;
  boxes[0].size = gripper.palm_size_m;
  boxes[0].center = X_WG * Eigen::Vector3d(0, 0, palm_face_z - 0.5 * gripper.palm_size_m.z());
  const Eigen::Vector3d finger_size(gripper.finger_thickness_m, gripper.finger_width_m,
                                    gripper.finger_length_m);
  const double finger_x = 0.5 * opening_m + 0.5 * gripper.finger_thickness_m;
  const double finger_z = tip_z - 0.5 * gripper.finger_length_m;
  boxes[1].size = finger_size;
  boxes[1].center = X_WG * Eigen::Vector3d(-finger_x, 0, finger_z);
  boxes[2].size = finger_size;
  boxes[2].center = X_WG * Eigen::Vector3d(finger_x, 0, finger_z);
  for (auto& b : boxes) b.rotation = R;
  return boxes;
}

std::array<Eigen::Vector3d, 8> BoxCorners(const core::Box& box) {
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    corners[i] = box.center + box.rotation * s.cwiseProduct(box.size);
  }
  return corners;
}

}  // namespace s2g::grasp
