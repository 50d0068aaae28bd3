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
/// Where hit(t) first holds in (lo, hi], stepping by `step` from lo: the last free parameter and the
/// first hitting one, refined by bisection; nullopt when it holds nowhere.
struct Bracket {
  double free, hit;
};
template <class Hit>
std::optional<Bracket> FirstHit(double lo, double hi, double step, Hit&& hit) {
  Bracket b{lo, lo};
  for (double t = lo + step;; t = std::min(hi, t + step)) {
    if (hit(t)) {
      b.hit = t;
      for (int k = 0; k < kBisections; ++k) {
        const double m = 0.5 * (b.free + b.hit);
        (hit(m) ? b.hit : b.free) = m;
      }
      return b;
    }
    b.free = t;
    if (t >= hi) return std::nullopt;
  }
}

bool AnyHit(const CollisionScene& scene, const std::vector<core::Box>& boxes) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const core::Box& b) { return scene.HitsAny(b); });
}

bool HitsObject(const CollisionScene& scene, const std::vector<core::Box>& boxes) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const core::Box& b) { return scene.HitsObject(b); });
}

/// The contacts of the hand closed at X_WG on the scene's object alone; empty when the open hand
/// starts inside it or fewer than two fingers meet it.
std::optional<std::vector<Contact>> HandContacts(const CollisionScene& scene, const GripperModel& gripper,
                                                 const core::Pose& X_WG, double spread_rad, double patch_radius_m) {
  if (HitsObject(scene, OpenHandBoxes(gripper, X_WG, spread_rad))) return std::nullopt;
  std::vector<Contact> c = CloseHand(scene, gripper, X_WG, spread_rad, patch_radius_m, false).Touching();
  if (c.size() < 2) return std::nullopt;
  return c;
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
    // One walk: the finger stops at whatever it meets first, the object or (with check_world) the world.
    const auto stop = FirstHit(0.0, gripper.max_flex_rad, kFlexStepRad, [&](double t) {
      const core::Box b = box(t);
      return scene.HitsObject(b) || (check_world && scene.HitsWorld(b));
    });
    std::optional<Contact> contact;
    if (stop && scene.HitsObject(box(stop->hit))) {
      if (const auto q = scene.NearestObjectPoint(box(stop->free))) {
        const core::AabbTree::Closest c = tree.ClosestPoint(*q);
        contact = Contact{c.point, -tree.FaceNormal(c.face), patch_radius_m};
      }
    } else if (stop) {
      closure.world_hit = true;
    }
    closure.flex_rad.push_back(stop ? stop->free : gripper.max_flex_rad);
    closure.contacts.push_back(contact);
  }
  return closure;
}

double HandEpsilonOn(const core::TriangleMesh& object, const Grasp& grasp, const GripperModel& gripper,
                     const GraspPlanOptions& options) {
  const CollisionScene scene(object);
  const auto contacts = HandContacts(scene, gripper, grasp.X_WG, grasp.spread_rad, options.pad_contact_radius_m);
  if (!contacts) return 0.0;
  const core::MassProperties mass = QualityFrame(object);
  return FerrariCannyL1(*contacts, mass.centroid, mass.max_radius, PlanQuality(options)).epsilon;
}

GraspPlan PlanHandGrasps(const core::TriangleMesh& object, const core::Plane& support,
                         const std::vector<const core::TriangleMesh*>& obstacles, const GripperModel& gripper,
                         const GraspPlanOptions& options, core::Rng& rng) {
  const core::MassProperties mass = QualityFrame(object);
  const CollisionScene scene(object, support, obstacles, options.support_clearance_m);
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
    const auto touch = FirstHit(0.0, reach, kApproachStepM,
                                [&](double s) { return AnyHit(scene, OpenHandBoxes(gripper, at(reach - s), spread)); });
    if (!touch) continue;  // the palm reached the sample without touching: not a surface point
    const double back = std::min(reach, reach - touch->free + options.hand_standoff_m);

    Grasp g;
    g.X_WG = at(back);
    g.spread_rad = spread;
    const HandClosure closure = CloseHand(scene, gripper, g.X_WG, spread, options.pad_contact_radius_m, true);
    g.flex_rad = closure.flex_rad;
    g.contacts = closure.Touching();
    std::vector<core::Box> swept = OpenHandBoxes(gripper, g.X_WG, spread);
    for (core::Box& b : swept) b = SweptBack(b, z, options.approach_m);
    g.collision_free = !closure.world_hit && !AnyHit(scene, swept);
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
        const CloseGripper close = [&](const core::Pose& Y) {
          return HandContacts(scene, gripper, Y, spread, options.pad_contact_radius_m);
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
