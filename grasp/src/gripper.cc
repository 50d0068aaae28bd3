#include "s2g/grasp/gripper.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "s2g/core/yaml_reader.h"

#ifndef S2G_GRIPPER_LIBRARY
#error "S2G_GRIPPER_LIBRARY must name the built-in gripper folder"
#endif

namespace s2g::grasp {

GripperModel GripperModel::Panda() {
  static const GripperModel panda = LoadGripper("panda").value();
  return panda;
}

core::Result<GripperModel> ParseGripper(const std::string& text, const std::string& source) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) return core::Status::Fail(source + ": empty gripper file");
    const core::YamlReader r(source);
    GripperModel g;
    std::string type = "parallel_jaw";
    if (root["type"]) type = r.NonEmptyString(root["type"], "type");
    if (type == "parallel_jaw") {
      r.CheckKeys(root, "gripper", {"name", "type", "max_opening_m", "max_grip_force_n", "palm_size_m", "finger"});
      g.max_opening_m = r.Positive(r.Required(root, "max_opening_m", "gripper"), "max_opening_m");
    } else if (type == "flexing_fingers") {
      r.CheckKeys(root, "gripper", {"name", "type", "max_grip_force_n", "palm_size_m", "finger", "fingers",
                                    "max_spread_deg", "max_flex_deg"});
      g.kind = GripperKind::kFlexingFingers;
      g.max_spread_rad = r.NonNegative(r.Required(root, "max_spread_deg", "gripper"), "max_spread_deg") * M_PI / 180;
      g.max_flex_rad = r.Positive(r.Required(root, "max_flex_deg", "gripper"), "max_flex_deg") * M_PI / 180;
      const YAML::Node list = r.Required(root, "fingers", "gripper");
      if (!list.IsSequence() || list.size() < 2) r.Fail(list, "fingers", "must be a list of at least 2 fingers");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = "fingers[" + std::to_string(i) + "]";
        r.CheckKeys(list[i], where, {"base_m", "direction_deg", "spread_sign"});
        FlexFinger f;
        f.base_m = r.Vector(r.Required(list[i], "base_m", where), where + ".base_m", 2);
        f.direction_rad = r.Number(r.Required(list[i], "direction_deg", where), where + ".direction_deg") * M_PI / 180;
        f.spread_sign = list[i]["spread_sign"] ? r.Integer(list[i]["spread_sign"], where + ".spread_sign") : 0;
        if (f.spread_sign < -1 || f.spread_sign > 1) r.Fail(list[i]["spread_sign"], where + ".spread_sign", "must be -1, 0 or 1");
        g.fingers.push_back(f);
      }
    } else {
      r.Fail(root["type"], "type", "must be parallel_jaw or flexing_fingers, got '" + type + "'");
    }
    g.name = r.NonEmptyString(r.Required(root, "name", "gripper"), "name");
    g.max_grip_force_n = r.Positive(r.Required(root, "max_grip_force_n", "gripper"), "max_grip_force_n");
    const YAML::Node palm = r.Required(root, "palm_size_m", "gripper");
    g.palm_size_m = r.Vector(palm, "palm_size_m", 3);
    for (int i = 0; i < 3; ++i)
      if (!(g.palm_size_m[i] > 0)) r.Fail(palm[i], "palm_size_m[" + std::to_string(i) + "]", "must be positive, got " + palm[i].Scalar());
    const YAML::Node f = r.Required(root, "finger", "gripper");
    r.CheckKeys(f, "finger", {"thickness_m", "width_m", "length_m", "pad_length_m", "mass_kg"});
    g.finger_thickness_m = r.Positive(r.Required(f, "thickness_m", "finger"), "finger.thickness_m");
    g.finger_width_m = r.Positive(r.Required(f, "width_m", "finger"), "finger.width_m");
    g.finger_length_m = r.Positive(r.Required(f, "length_m", "finger"), "finger.length_m");
    g.pad_length_m = r.Positive(r.Required(f, "pad_length_m", "finger"), "finger.pad_length_m");
    g.finger_mass_kg = r.Positive(r.Required(f, "mass_kg", "finger"), "finger.mass_kg");
    if (auto st = g.Validate(); !st.ok()) return core::Status::Fail(source + ": " + st.message());
    return g;
  } catch (const core::YamlError& e) {
    return core::Status::Fail(e.message);
  } catch (const YAML::Exception& e) {
    return core::Status::Fail(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::filesystem::path BuiltinGripperDir() { return std::filesystem::path(S2G_GRIPPER_LIBRARY); }

std::vector<std::string> BuiltinGripperNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(BuiltinGripperDir(), ec))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

core::Result<GripperModel> LoadGripper(const std::string& name_or_path) {
  std::filesystem::path file = name_or_path;
  const std::filesystem::path builtin = BuiltinGripperDir() / (name_or_path + ".yaml");
  // The non-throwing exists: a name the file system cannot take (too long, say) is just not there
  // (fuzz_experiment found the throwing one's uncaught filesystem_error).
  auto exists = [](const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::exists(p, ec);
  };
  if (!exists(file) && exists(builtin)) file = builtin;
  if (!exists(file)) {
    std::string list;
    for (const auto& n : BuiltinGripperNames()) list += (list.empty() ? "" : ", ") + n;
    return core::Status::Fail("gripper '" + name_or_path + "': no such file nor built-in gripper (built-in: " + list + ")");
  }
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) return core::Status::Fail(file.string() + ": cannot read the gripper file");
  return ParseGripper(text.str(), file.string());
}

core::Status GripperModel::Validate() const {
  std::ostringstream err;
  const bool jaws = kind == GripperKind::kParallelJaw;
  if (jaws && !(max_opening_m > 0)) err << "max_opening_m must be > 0 (got " << max_opening_m << "); ";
  if (!(finger_thickness_m > 0)) err << "finger_thickness_m must be > 0 (got " << finger_thickness_m << "); ";
  if (!(finger_width_m > 0)) err << "finger_width_m must be > 0 (got " << finger_width_m << "); ";
  if (!(pad_length_m > 0) || !(finger_length_m >= pad_length_m))
    err << "need 0 < pad_length_m <= finger_length_m (got " << pad_length_m << ", "
        << finger_length_m << "); ";
  if (!(palm_size_m.minCoeff() > 0)) err << "palm_size_m must be positive; ";
  if (jaws && !(palm_size_m.x() >= max_opening_m + 2 * finger_thickness_m))
    err << "palm_size_m.x (" << palm_size_m.x() << ") must span the open fingers ("
        << max_opening_m + 2 * finger_thickness_m << "); ";
  if (!(max_grip_force_n > 0)) err << "max_grip_force_n must be > 0 (got " << max_grip_force_n << "); ";
  if (!(finger_mass_kg > 0)) err << "finger_mass_kg must be > 0 (got " << finger_mass_kg << "); ";
  if (jaws && !fingers.empty()) err << "parallel jaws have no flexing fingers; ";
  if (!jaws) {
    if (fingers.size() < 2) err << "a flexing-finger hand needs at least 2 fingers (got " << fingers.size() << "); ";
    if (!(max_spread_rad >= 0 && max_spread_rad <= M_PI)) err << "max_spread must be in [0, 180] degrees; ";
    if (!(max_flex_rad > 0 && max_flex_rad <= M_PI)) err << "max_flex must be in (0, 180] degrees; ";
    for (const FlexFinger& f : fingers)
      if (std::abs(f.base_m.x()) > 0.5 * palm_size_m.x() || std::abs(f.base_m.y()) > 0.5 * palm_size_m.y())
        err << "a finger base (" << f.base_m.x() << ", " << f.base_m.y() << ") lies outside the palm face; ";
  }
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("GripperModel: " + s);
}

std::array<core::Box, 3> GripperBoxes(const GripperModel& gripper, double opening_m,
                                      const core::Pose& X_WG) {
  if (gripper.kind != GripperKind::kParallelJaw)
    throw core::Error("GripperBoxes: '" + gripper.name + "' is not a parallel-jaw gripper");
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

Eigen::Vector3d FingerDirection(const GripperModel& gripper, std::size_t i, double spread_rad) {
  const FlexFinger& f = gripper.fingers.at(i);
  const double a = f.direction_rad + f.spread_sign * spread_rad;
  return Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
}

core::Box FlexFingerBox(const GripperModel& gripper, std::size_t i, double spread_rad, double flex_rad,
                        const core::Pose& X_WG) {
  const Eigen::Vector3d d = FingerDirection(gripper, i, spread_rad), z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d link = std::cos(flex_rad) * z + std::sin(flex_rad) * d;
  const Eigen::Vector3d inner = std::cos(flex_rad) * d - std::sin(flex_rad) * z;
  const Eigen::Vector3d base(gripper.fingers[i].base_m.x(), gripper.fingers[i].base_m.y(), 0.0);
  core::Box box;
  box.size = Eigen::Vector3d(gripper.finger_thickness_m, gripper.finger_width_m, gripper.finger_length_m);
  box.center = X_WG * (base + 0.5 * gripper.finger_length_m * link - 0.5 * gripper.finger_thickness_m * inner);
  box.rotation.col(0) = X_WG.linear() * inner;
  box.rotation.col(1) = X_WG.linear() * z.cross(d);
  box.rotation.col(2) = X_WG.linear() * link;
  return box;
}

core::Box PalmBox(const GripperModel& gripper, const core::Pose& X_WG) {
  core::Box box;
  box.size = gripper.palm_size_m;
  box.center = X_WG * Eigen::Vector3d(0, 0, -0.5 * gripper.palm_size_m.z());
  box.rotation = X_WG.linear();
  return box;
}

double PadLever(const GripperModel& gripper) { return gripper.finger_length_m - 0.5 * gripper.pad_length_m; }

std::array<Eigen::Vector3d, 8> BoxCorners(const core::Box& box) {
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    corners[i] = box.center + box.rotation * s.cwiseProduct(box.size);
  }
  return corners;
}

}  // namespace s2g::grasp
