#include "s2g/grasp/robust.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace s2g::grasp {
namespace {

constexpr int kMaxTruncatedDraws = 100;

}  // namespace

core::Pose DrawRigidMotion(double sigma_m, double sigma_rad, core::Rng& rng) {
  Eigen::Vector3d t, w;
  for (int i = 0; i < 3; ++i) t[i] = sigma_m * rng.Normal();
  for (int i = 0; i < 3; ++i) w[i] = sigma_rad * rng.Normal();
  core::Pose X = core::Pose::Identity();
  if (w.norm() > 0) X.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}

double TruncatedNormal(double mean, double sigma, double lo, double hi, core::Rng& rng) {
  double v = mean;
  for (int k = 0; k < kMaxTruncatedDraws; ++k) {
    v = mean + sigma * rng.Normal();
    if (v >= lo && v <= hi) break;
  }
  return std::clamp(v, lo, hi);
}

core::Status RobustQualityOptions::Validate() const {
  std::ostringstream err;
  if (samples < 1) err << "samples must be >= 1 (got " << samples << "); ";
  for (auto [name, v] : {std::pair{"gripper_sigma_m", gripper_sigma_m}, {"gripper_sigma_rad", gripper_sigma_rad},
                         {"object_sigma_m", object_sigma_m}, {"object_sigma_rad", object_sigma_rad},
                         {"friction_sigma", friction_sigma}})
    if (!(v >= 0) || !std::isfinite(v)) err << name << " must be finite and >= 0 (got " << v << "); ";
  if (!(friction_min > 0 && friction_min <= friction_max && std::isfinite(friction_max)))
    err << "need 0 < friction_min <= friction_max (got " << friction_min << ", " << friction_max << "); ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("RobustQualityOptions: " + s);
}

std::optional<std::array<Contact, 2>> CloseJaws(const core::AabbTree& object, const core::Pose& X_WG,
                                                double opening_m, double patch_radius_m) {
  std::array<Contact, 2> contacts;
  const Eigen::Vector3d x = X_WG.linear().col(0);
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;
    const Eigen::Vector3d start = X_WG * Eigen::Vector3d(side * 0.5 * opening_m, 0, 0);
    const Eigen::Vector3d dir = -side * x;
    const auto hit = object.Raycast(start, dir, 0.0, opening_m);
    if (!hit || hit->normal.dot(dir) >= 0) return std::nullopt;  // nothing, or the jaw starts inside
    contacts[i] = {hit->point, -hit->normal, patch_radius_m};
  }
  return contacts;
}

double RobustEpsilon(const CloseGripper& close, const Eigen::Vector3d& center, double torque_scale_m,
                     const core::Pose& X_WG, const QualityOptions& quality, const RobustQualityOptions& robust,
                     core::Rng& rng) {
  if (auto st = robust.Validate(); !st.ok()) throw core::Error(st.message());
  QualityOptions q = quality;
  q.volume = false;
  double sum = 0.0;
  for (int s = 0; s < robust.samples; ++s) {
    const core::Pose gripper_error = DrawRigidMotion(robust.gripper_sigma_m, robust.gripper_sigma_rad, rng);
    const core::Pose object_error = DrawRigidMotion(robust.object_sigma_m, robust.object_sigma_rad, rng);
    const double mu =
        TruncatedNormal(robust.friction_mean, robust.friction_sigma, robust.friction_min, robust.friction_max, rng);
    // The object moved by object_error about its centre is the gripper moved by its inverse.
    core::Pose about_center = core::Pose::Identity();
    about_center.translation() = center;
    const core::Pose X_object = about_center * object_error * about_center.inverse();
    const auto contacts = close(X_object.inverse() * X_WG * gripper_error);
    if (!contacts) continue;
    q.friction = mu;
    sum += FerrariCannyL1(*contacts, center, torque_scale_m, q).epsilon;
  }
  return sum / robust.samples;
}

double RobustEpsilon(const core::AabbTree& object, const Eigen::Vector3d& center, double torque_scale_m,
                     const core::Pose& X_WG, double opening_m, double patch_radius_m,
                     const QualityOptions& quality, const RobustQualityOptions& robust, core::Rng& rng) {
  const CloseGripper jaws = [&](const core::Pose& X) -> std::optional<std::vector<Contact>> {
    const auto c = CloseJaws(object, X, opening_m, patch_radius_m);
    if (!c) return std::nullopt;
    return std::vector<Contact>{(*c)[0], (*c)[1]};
  };
  return RobustEpsilon(jaws, center, torque_scale_m, X_WG, quality, robust, rng);
}

}  // namespace s2g::grasp
