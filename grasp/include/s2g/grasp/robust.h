#pragma once
/// Robust grasp quality: the expected Ferrari–Canny ε under pose and friction uncertainty, in the
/// manner of Dex-Net (Mahler et al. 2016/2017): the grasp is perturbed, the jaws close again on
/// the object, and ε is evaluated on the contacts found, with a sampled friction coefficient.
#include <array>
#include <functional>
#include <optional>
#include <vector>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"
#include "s2g/grasp/quality.h"

namespace s2g::grasp {

/// The range sampled friction coefficients are truncated to (Dex-Net's, for μ ~ N(0.5, 0.1)); the
/// trials draw theirs from it too.
constexpr double kMinSampledFriction = 0.1, kMaxSampledFriction = 1.0;

/// Perturbation model of the robust ε. Defaults are Dex-Net's: gripper pose σ 5 mm / 0.05 rad,
/// object pose σ 10 mm / 0.05 rad, μ ~ N(0.5, 0.1) truncated to [0.1, 1], 25 samples.
struct RobustQualityOptions {
  int samples = 25;
  double gripper_sigma_m = 0.005;
  double gripper_sigma_rad = 0.05;
  double object_sigma_m = 0.010;
  double object_sigma_rad = 0.05;
  double friction_mean = 0.5;
  double friction_sigma = 0.1;
  double friction_min = kMinSampledFriction;
  double friction_max = kMaxSampledFriction;
  core::Status Validate() const;
};

/// A rigid motion with Gaussian translation (σ per axis, metres) and rotation vector (σ per axis,
/// radians), drawn in that order: three normals each.
core::Pose DrawRigidMotion(double sigma_m, double sigma_rad, core::Rng& rng);

/// N(mean, σ) truncated to [lo, hi], by rejection; after 100 misses (a range far in the tail) the
/// last draw is clamped.
double TruncatedNormal(double mean, double sigma, double lo, double hi, core::Rng& rng);

/// The contacts two parallel jaws make when they close along G's x axis from `opening_m` apart:
/// a line from each jaw's pad centre, (∓opening/2, 0, 0) in G, towards the other jaw; the first
/// surface each meets from outside, with that face's inward normal and the given patch radius.
/// Empty when a jaw meets nothing, or starts inside the object.
std::optional<std::array<Contact, 2>> CloseJaws(const core::AabbTree& object, const core::Pose& X_WG,
                                                double opening_m, double patch_radius_m);

/// The contacts a gripper makes when it closes at X_WG on the object (empty: none, or it starts
/// inside it).
using CloseGripper = std::function<std::optional<std::vector<Contact>>(const core::Pose& X_WG)>;

/// Mean ε over `robust.samples` draws: each perturbs the gripper pose X_WG (in G) and the object's
/// pose (about `center`), closes the gripper with `close` and evaluates FerrariCannyL1 with a drawn
/// μ (`quality.friction` is replaced). A draw that finds no contacts scores 0.
double RobustEpsilon(const CloseGripper& close, const Eigen::Vector3d& center, double torque_scale_m,
                     const core::Pose& X_WG, const QualityOptions& quality, const RobustQualityOptions& robust,
                     core::Rng& rng);

/// Parallel jaws: mean ε over `robust.samples` draws: each perturbs the gripper pose X_WG (in G) and the object's
/// pose (about `center`), closes the jaws (CloseJaws) and evaluates FerrariCannyL1 with a drawn μ
/// (`quality.friction` is replaced). A draw whose jaws find no contact scores 0. The torque scale
/// and centre are the object's. The same rng state and inputs give the same value.
double RobustEpsilon(const core::AabbTree& object, const Eigen::Vector3d& center, double torque_scale_m,
                     const core::Pose& X_WG, double opening_m, double patch_radius_m,
                     const QualityOptions& quality, const RobustQualityOptions& robust, core::Rng& rng);

}  // namespace s2g::grasp
