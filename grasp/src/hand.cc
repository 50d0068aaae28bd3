#include "hand.h"

#include <algorithm>
#include <cmath>

#include "s2g/core/mesh.h"
#include "s2g/grasp/robust.h"

namespace s2g::grasp::internal {
namespace {

constexpr double kFlexStepRad = 3.0 * M_PI / 180.0;  // closing steps (refined by bisection)
constexpr int kBisections = 5;                        // 3° / 2^5 ≈ 0.1°
constexpr double kApproachStepM = 0.002;              // approach-to-contact steps (refined likewise)
/// The open hand starts its move to contact this far beyond the finger length behind the sample.
constexpr double kApproachStartM = 0.03;
/// A plane far below everything, for closing on an object alone (no world).
const core::Plane kNoSupport{Eigen::Vector3d::UnitZ(), 1e3};

/// The first parameter in [lo, hi] (stepping by `step` from lo) at which hit(t) holds, refined by
/// bisection to the last free value; nullopt when none does.
template <class Hit>
std::optional<double> FirstHit(double lo, double hi, double step, Hit&& hit, double& last_free) {
  double free = lo;
  for (double t = lo + step;; t = std::min(hi, t + step)) {
    if (hit(t)) {
      double a = free, b = t;
      for (int k = 0; k < kBisections; ++k) {
        const double m = 0.5 * (a + b);
        (hit(m) ? b : a) = m;
      }
      last_free = a;
      return b;
    }
    free = t;
    if (t >= hi) break;
  }
  last_free = hi;
  return std::nullopt;
}

bool AnyHit(const CollisionScene& scene, const std::vector<core::Box>& boxes) {
  for (const core::Box& b : boxes)
    if (scene.HitsWorld(b) || scene.HitsObject(b)) return true;
  return false;
}

}  // namespace

std::vector<Contact> HandClosure::Touching() const {
  std::vector<Contact> out;
  for (const auto& c : contacts)
    if (c) out.push_back(*c);
  return out;
}

std::vector<core::Box> OpenHandBoxes(const GripperModel& gripper, const core::Pose& X_WG, double spread_rad) {
  std::vector<core::Box> boxes{PalmBox(gripper, X_WG)};
  for (std::size_t i = 0; i < gripper.fingers.size(); ++i)
    boxes.push_back(FlexFingerBox(gripper, i, spread_rad, 0.0, X_WG));
  return boxes;
}

HandClosure CloseHand(const CollisionScene& scene, const GripperModel& gripper, const core::Pose& X_WG,
                      double spread_rad, double patch_radius_m, bool check_world) {
  HandClosure closure;
  const core::AabbTree& tree = scene.object_tree();
  for (std::size_t i = 0; i < gripper.fingers.size(); ++i) {
    auto box = [&](double flex) { return FlexFingerBox(gripper, i, spread_rad, flex, X_WG); };
    double world_free = gripper.max_flex_rad;
    if (check_world) {
      double free = 0.0;
      if (FirstHit(0.0, gripper.max_flex_rad, kFlexStepRad, [&](double t) { return scene.HitsWorld(box(t)); }, free))
        world_free = free;
    }
    double free = 0.0;
    const auto hit =
        FirstHit(0.0, world_free, kFlexStepRad, [&](double t) { return scene.HitsObject(box(t)); }, free);
    std::optional<Contact> contact;
    if (hit) {
      if (const auto q = scene.NearestObjectPoint(box(free))) {
        const core::AabbTree::Closest c = tree.ClosestPoint(*q);
        contact = Contact{c.point, -tree.FaceNormal(c.face), patch_radius_m};
      }
    } else if (world_free < gripper.max_flex_rad) {
      closure.world_hit = true;
    }
    closure.flex_rad.push_back(hit ? free : world_free);
    closure.contacts.push_back(contact);
  }
  return closure;
}

double HandEpsilonOn(const core::TriangleMesh& object, const Grasp& grasp, const GripperModel& gripper,
                     const GraspPlanOptions& options) {
  const MassProperties mass = QualityFrame(object);
  const CollisionScene scene(object, kNoSupport, {}, 0.0);
  if (AnyHit(scene, OpenHandBoxes(gripper, grasp.X_WG, grasp.spread_rad))) return 0.0;
  const auto contacts =
      CloseHand(scene, gripper, grasp.X_WG, grasp.spread_rad, options.pad_contact_radius_m, false).Touching();
  if (contacts.size() < 2) return 0.0;
  return FerrariCannyL1(contacts, mass.centroid, mass.max_radius, PlanQuality(options)).epsilon;
}

GraspPlan PlanHandGrasps(const core::TriangleMesh& object, const core::Plane& support,
                         const std::vector<const core::TriangleMesh*>& obstacles, const GripperModel& gripper,
                         const GraspPlanOptions& options, core::Rng& rng) {
  const MassProperties mass = QualityFrame(object);
  const CollisionScene scene(object, support, obstacles, options.support_clearance_m);
  const CollisionScene object_only(object, kNoSupport, {}, 0.0);
  const core::AabbTree& tree = scene.object_tree();
  const QualityOptions quality = PlanQuality(options);
  QualityOptions with_volume = quality;
  with_volume.volume = true;
  const std::uint64_t robust_seed = core::Rng(rng).NextU64();
  const double max_tilt = options.axis_cone_fraction * std::atan(options.friction);
  const double reach = gripper.finger_length_m + kApproachStartM;

  GraspPlan plan;
  const Eigen::Matrix3Xd samples =
      core::SampleSurface(object, static_cast<std::size_t>(options.num_candidates), rng);
  for (Eigen::Index i = 0; i < samples.cols(); ++i) {
    // The same draws for every sample, whatever becomes of it.
    const double tilt = max_tilt * std::sqrt(rng.Uniform()), tilt_phi = 2.0 * M_PI * rng.Uniform();
    const double roll = 2.0 * M_PI * rng.Uniform();
    const std::size_t spread_pick = std::min(options.hand_spread_fractions.size() - 1,
                                             static_cast<std::size_t>(rng.Uniform() * options.hand_spread_fractions.size()));
    const double spread = options.hand_spread_fractions[spread_pick] * gripper.max_spread_rad;

    const core::AabbTree::Closest closest = tree.ClosestPoint(samples.col(i));
    const Eigen::Vector3d p = closest.point, n = tree.FaceNormal(closest.face);
    const Eigen::Vector3d t1 = core::AnyOrthogonal(n), t2 = n.cross(t1);
    const Eigen::Vector3d z =
        (-std::cos(tilt) * n + std::sin(tilt) * (std::cos(tilt_phi) * t1 + std::sin(tilt_phi) * t2)).normalized();
    const Eigen::Vector3d u = core::AnyOrthogonal(z), v = z.cross(u);
    core::Pose X = core::Pose::Identity();
    X.linear().col(0) = std::cos(roll) * u + std::sin(roll) * v;
    X.linear().col(1) = z.cross(X.linear().col(0));
    X.linear().col(2) = z;
    auto at = [&](double back) {
      core::Pose Y = X;
      Y.translation() = p - back * z;
      return Y;
    };
    // Approach to contact: the palm face from `reach` behind the sample towards it.
    if (AnyHit(scene, OpenHandBoxes(gripper, at(reach), spread))) continue;
    double free = 0.0;
    const auto contact_at = FirstHit(
        0.0, reach, kApproachStepM,
        [&](double s) { return AnyHit(scene, OpenHandBoxes(gripper, at(reach - s), spread)); }, free);
    if (!contact_at) continue;  // the palm reached the sample without touching: not a surface point
    const double back = std::min(reach, reach - free + options.hand_standoff_m);

    Grasp g;
    g.X_WG = at(back);
    g.spread_rad = spread;
    const HandClosure closure = CloseHand(scene, gripper, g.X_WG, spread, options.pad_contact_radius_m, true);
    g.flex_rad = closure.flex_rad;
    g.contacts = closure.Touching();
    bool approach_clear = true;
    for (const core::Box& b : OpenHandBoxes(gripper, g.X_WG, spread))
      approach_clear = approach_clear && !scene.HitsWorld(SweptBack(b, z, options.approach_m)) &&
                       !scene.HitsObject(SweptBack(b, z, options.approach_m));
    g.collision_free = approach_clear && !closure.world_hit;
    if (g.contacts.size() >= 2) {
      g.contact_a = g.contacts[0].position;
      g.contact_b = g.contacts[1].position;
      g.normal_a = -g.contacts[0].normal;
      g.normal_b = -g.contacts[1].normal;
      for (const Contact& a : g.contacts)
        for (const Contact& b : g.contacts) g.width_m = std::max(g.width_m, (a.position - b.position).norm());
      const GraspQuality gq = FerrariCannyL1(g.contacts, mass.centroid, mass.max_radius, with_volume);
      g.epsilon = gq.epsilon;
      g.wrench_volume = gq.volume;
      g.min_friction = MinForceClosureFriction(g.contacts, mass.centroid, mass.max_radius, quality);
      if (gq.force_closed && g.collision_free) {
        const CloseGripper close = [&](const core::Pose& Y) -> std::optional<std::vector<Contact>> {
          if (AnyHit(object_only, OpenHandBoxes(gripper, Y, spread))) return std::nullopt;  // starts inside
          auto c = CloseHand(object_only, gripper, Y, spread, options.pad_contact_radius_m, false).Touching();
          if (c.size() < 2) return std::nullopt;
          return c;
        };
        core::Rng pair_rng(robust_seed, static_cast<std::uint64_t>(i));
        g.robust_epsilon = RobustEpsilon(close, mass.centroid, mass.max_radius, g.X_WG, quality, options.robust, pair_rng);
      }
    }
    plan.grasps.push_back(g);
  }
  return plan;
}

}  // namespace s2g::grasp::internal
