#include "s2g/grasp/planner.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>

#include "collision_scene.h"
#include "hand.h"
#include "s2g/core/mesh.h"
#include "s2g/grasp/quality.h"

namespace s2g::grasp {
namespace {

using internal::CollisionScene;
using internal::PlanQuality;
using internal::QualityFrame;

/// The volume a finger sweeps while closing from `open_m` to `closed_m` (pad openings), in W.
core::Box SweptFinger(const GripperModel& gripper, const core::Pose& X_WG, double side,
                      double open_m, double closed_m) {
  const double inner = 0.5 * closed_m;
  const double outer = 0.5 * open_m + gripper.finger_thickness_m;
  const double tip_z = 0.5 * gripper.pad_length_m;
  core::Box box;
  box.size = Eigen::Vector3d(outer - inner, gripper.finger_width_m, gripper.finger_length_m);
  box.center = X_WG * Eigen::Vector3d(side * 0.5 * (inner + outer), 0,
                                      tip_z - 0.5 * gripper.finger_length_m);
  box.rotation = X_WG.linear();
  return box;
}

bool GraspCollides(const CollisionScene& scene, const GripperModel& gripper,
                   const core::Pose& X_WG, double width, double tolerance, double approach_m) {
  const double open = gripper.max_opening_m;
  // The open gripper on its approach from approach_m back must meet nothing.
  for (const core::Box& box : GripperBoxes(gripper, open, X_WG)) {
    const core::Box swept = internal::SweptBack(box, X_WG.linear().col(2), approach_m);
    if (scene.HitsAny(swept)) return true;
  }
  for (double side : {-1.0, 1.0}) {
    // Nothing but the pad contact may be touched while closing: the sweep up to `tolerance` in
    // front of the contact must be clear of the object, and the whole sweep clear of the rest.
    if (scene.HitsWorld(SweptFinger(gripper, X_WG, side, open, width))) return true;
    if (scene.HitsObject(SweptFinger(gripper, X_WG, side, open, width + 2.0 * tolerance)))
      return true;
  }
  return false;
}

/// True when the object's surface lies under both pads over their length along the approach z: at
/// each pad's two ends it is within `tolerance` of the contact's plane. A pad hanging over a rim or
/// an edge holds the object on a strip of itself, which cannot bear the moment of its weight about
/// the pad's plane: tabletop/mixed's bowls pinched at the top of the modelled rim turned out of
/// the pads and slipped 20-30 mm in Bullet. ε, quasi-static with point-like soft contacts, does not
/// see it.
bool PadsOnSurface(const core::AabbTree& tree, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                   const Eigen::Vector3d& x, const Eigen::Vector3d& z, double pad_length, double tolerance) {
  for (double end : {-0.5, 0.5}) {
    const Eigen::Vector3d along = end * pad_length * z;
    if (!tree.Raycast(p + along - tolerance * x, x, 0.0, 2.0 * tolerance)) return false;
    if (!tree.Raycast(q + along + tolerance * x, -x, 0.0, 2.0 * tolerance)) return false;
  }
  return true;
}

/// Sorts a plan's grasps (GraspPlan::grasps) and counts them; fails it when none is good.
void FinishPlan(GraspPlan& plan, const core::Plane& support, const std::string& what) {
  auto good = [](const Grasp& g) { return g.collision_free && g.epsilon > 0; };
  const Eigen::Vector3d down = -support.normal;
  std::stable_sort(plan.grasps.begin(), plan.grasps.end(), [&](const Grasp& a, const Grasp& b) {
    if (good(a) != good(b)) return good(a);
    if (a.robust_epsilon != b.robust_epsilon) return a.robust_epsilon > b.robust_epsilon;
    if (a.epsilon != b.epsilon) return a.epsilon > b.epsilon;
    return a.X_WG.linear().col(2).dot(down) > b.X_WG.linear().col(2).dot(down);
  });
  plan.sampled = static_cast<int>(plan.grasps.size());
  for (const Grasp& g : plan.grasps) {
    plan.collision_free += g.collision_free ? 1 : 0;
    plan.force_closed += good(g) ? 1 : 0;
  }
  if (plan.force_closed == 0) {
    plan.status = core::Status::Fail(
        "no collision-free, force-closed grasp among " + std::to_string(plan.sampled) +
        " candidates (" + what + ", " +
        std::to_string(plan.collision_free) + " collision-free)");
  }
}

}  // namespace

core::Status GraspPlanOptions::Validate() const {
  std::ostringstream err;
  if (num_candidates < 1) err << "num_candidates must be >= 1 (got " << num_candidates << "); ";
  if (min_good_grasps < 0) err << "min_good_grasps must be >= 0 (got " << min_good_grasps << "); ";
  if (max_candidates < num_candidates)
    err << "max_candidates must be >= num_candidates (got " << max_candidates << " < " << num_candidates << "); ";
  if (max_surface_samples < 1)
    err << "max_surface_samples must be >= 1 (got " << max_surface_samples << "); ";
  if (!(friction > 0) || !std::isfinite(friction))
    err << "friction must be finite and > 0 (got " << friction << "); ";
  if (cone_edges < 3) err << "cone_edges must be >= 3 (got " << cone_edges << "); ";
  if (approach_samples < 1) err << "approach_samples must be >= 1 (got " << approach_samples << "); ";
  if (!(axis_cone_fraction >= 0 && axis_cone_fraction <= 1))
    err << "axis_cone_fraction must be in [0, 1] (got " << axis_cone_fraction << "); ";
  if (!(pad_contact_radius_m >= 0))
    err << "pad_contact_radius_m must be >= 0 (got " << pad_contact_radius_m << "); ";
  if (!(support_clearance_m >= 0))
    err << "support_clearance_m must be >= 0 (got " << support_clearance_m << "); ";
  if (!(closing_tolerance_m >= 0))
    err << "closing_tolerance_m must be >= 0 (got " << closing_tolerance_m << "); ";
  if (!(hand_standoff_m >= 0)) err << "hand_standoff_m must be >= 0 (got " << hand_standoff_m << "); ";
  if (hand_spread_fractions.empty()) err << "hand_spread_fractions must not be empty; ";
  for (double f : hand_spread_fractions)
    if (!(f >= 0 && f <= 1)) err << "hand_spread_fractions must lie in [0, 1] (got " << f << "); ";
  if (!(approach_m >= 0) || !std::isfinite(approach_m)) err << "approach_m must be finite and >= 0 (got " << approach_m << "); ";
  if (auto st = robust.Validate(); !st.ok()) err << st.message() << "; ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("GraspPlanOptions: " + s);
}

double EpsilonOn(const core::TriangleMesh& object, const Grasp& grasp, const GripperModel& gripper,
                 const GraspPlanOptions& options) {
  if (object.empty()) throw core::Error("EpsilonOn: empty object mesh");
  if (gripper.kind == GripperKind::kFlexingFingers) return internal::HandEpsilonOn(object, grasp, gripper, options);
  const core::MassProperties mass = QualityFrame(object);
  const core::AabbTree tree(object);
  const auto jaws = CloseJaws(tree, grasp.X_WG, gripper.max_opening_m, options.pad_contact_radius_m);
  if (!jaws) return 0.0;
  return FerrariCannyL1({(*jaws)[0], (*jaws)[1]}, mass.centroid, mass.max_radius, PlanQuality(options)).epsilon;
}

bool GripperInCollision(const core::TriangleMesh& object, const core::Plane& support,
                        const GripperModel& gripper, const core::Pose& X_WG, double opening_m,
                        double support_clearance_m) {
  if (auto st = gripper.Validate(); !st.ok()) throw core::Error(st.message());
  if (object.empty()) throw core::Error("GripperInCollision: empty object mesh");
  const CollisionScene scene(object, support, {}, support_clearance_m);
  for (const core::Box& box : GripperBoxes(gripper, opening_m, X_WG))
    if (scene.HitsAny(box)) return true;
  return false;
}

GraspPlan PlanGrasps(const core::TriangleMesh& object, const core::Plane& support,
                     const GripperModel& gripper, const GraspPlanOptions& options, core::Rng& rng) {
  return PlanGrasps(object, support, {}, gripper, options, rng);
}

GraspPlan PlanGrasps(const core::TriangleMesh& object, const core::Plane& support,
                     const std::vector<const core::TriangleMesh*>& obstacles, const GripperModel& gripper,
                     const GraspPlanOptions& options, core::Rng& rng) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (auto st = gripper.Validate(); !st.ok()) throw core::Error(st.message());
  if (object.empty()) throw core::Error("PlanGrasps: empty object mesh");
  object.CheckConsistent();
  if (gripper.kind == GripperKind::kFlexingFingers) {
    GraspPlan plan = internal::PlanHandGrasps(object, support, obstacles, gripper, options, rng);
    FinishPlan(plan, support, std::to_string(plan.grasps.size()) + " hand poses touching the object");
    return plan;
  }

  const core::MassProperties mass = QualityFrame(object);
  const CollisionScene scene(object, support, obstacles, options.support_clearance_m);
  const core::AabbTree& tree = scene.object_tree();
  const double cos_cone = std::cos(std::atan(options.friction));
  const QualityOptions quality = PlanQuality(options);
  QualityOptions with_volume = quality;
  with_volume.volume = true;
  // The robust ε of pair k draws from its own stream of a seed taken from a copy of rng (the
  // candidates' own draws stay as they were), so it does not depend on which other pairs needed one.
  const std::uint64_t robust_seed = core::Rng(rng).NextU64();
  const double max_width = gripper.max_opening_m - 2.0 * options.closing_tolerance_m;

  GraspPlan plan;
  const Eigen::Matrix3Xd samples =
      core::SampleSurface(object, static_cast<std::size_t>(options.max_surface_samples), rng);
  int pairs = 0;
  int good = 0;
  auto more = [&] {
    return pairs < options.num_candidates || (good < options.min_good_grasps && pairs < options.max_candidates);
  };
  for (Eigen::Index i = 0; i < samples.cols() && more(); ++i) {
    // Every sample consumes the same random numbers, accepted or not, so a plan depends only on
    // the rng state and the inputs.
    const double r_offset = options.axis_cone_fraction * options.friction * std::sqrt(rng.Uniform());
    const double phi_offset = 2.0 * M_PI * rng.Uniform();
    const double phi_approach = 2.0 * M_PI * rng.Uniform();

    const core::AabbTree::Closest closest = tree.ClosestPoint(samples.col(i));
    const Eigen::Vector3d p = closest.point;
    const Eigen::Vector3d n_p = tree.FaceNormal(closest.face);
    const Eigen::Vector3d t1 = core::AnyOrthogonal(n_p), t2 = n_p.cross(t1);
    const Eigen::Vector3d axis =
        (-n_p + r_offset * (std::cos(phi_offset) * t1 + std::sin(phi_offset) * t2)).normalized();
    const auto hit = tree.Raycast(p + 1e-7 * axis, axis, 0.0, max_width);
    if (!hit) continue;
    const Eigen::Vector3d n_q = tree.FaceNormal(hit->face);
    const double width = (hit->point - p).norm();
    if (width < 1e-4 || width > max_width) continue;
    // Antipodal: the line between the contacts lies inside both friction cones.
    if (axis.dot(-n_p) < cos_cone || axis.dot(n_q) < cos_cone) continue;
    ++pairs;

    const Eigen::Vector3d q = hit->point;
    const std::vector<Contact> contacts = {{p, -n_p, options.pad_contact_radius_m},
                                           {q, -n_q, options.pad_contact_radius_m}};
    const GraspQuality gq = FerrariCannyL1(contacts, mass.centroid, mass.max_radius, with_volume);
    const double min_friction =
        MinForceClosureFriction(contacts, mass.centroid, mass.max_radius, quality);
    const std::size_t first = plan.grasps.size();

    const Eigen::Vector3d x = (q - p) / width;
    const Eigen::Vector3d u = core::AnyOrthogonal(x), v = x.cross(u);
    for (int k = 0; k < options.approach_samples; ++k) {
      const double phi = phi_approach + 2.0 * M_PI * k / options.approach_samples;
      const Eigen::Vector3d z = std::cos(phi) * u + std::sin(phi) * v;
      if (!PadsOnSurface(tree, p, q, x, z, gripper.pad_length_m, options.closing_tolerance_m)) continue;
      Grasp g;
      g.X_WG.linear().col(0) = x;
      g.X_WG.linear().col(1) = z.cross(x);
      g.X_WG.linear().col(2) = z;
      g.X_WG.translation() = 0.5 * (p + q);
      g.width_m = width;
      g.contact_a = p;
      g.contact_b = q;
      g.normal_a = n_p;
      g.normal_b = n_q;
      g.epsilon = gq.epsilon;
      g.wrench_volume = gq.volume;
      g.min_friction = min_friction;
      g.collision_free =
          !GraspCollides(scene, gripper, g.X_WG, width, options.closing_tolerance_m, options.approach_m);
      plan.grasps.push_back(g);
    }
    const auto free = std::find_if(plan.grasps.begin() + static_cast<std::ptrdiff_t>(first),
                                   plan.grasps.end(), [](const Grasp& g) { return g.collision_free; });
    if (gq.force_closed && free != plan.grasps.end()) {
      core::Rng pair_rng(robust_seed, static_cast<std::uint64_t>(pairs));
      const double robust =
          RobustEpsilon(tree, mass.centroid, mass.max_radius, free->X_WG, gripper.max_opening_m,
                        options.pad_contact_radius_m, quality, options.robust, pair_rng);
      for (auto it = plan.grasps.begin() + static_cast<std::ptrdiff_t>(first); it != plan.grasps.end(); ++it) {
        it->robust_epsilon = robust;
        good += it->collision_free && it->epsilon > 0 ? 1 : 0;
      }
    }
  }

  FinishPlan(plan, support, std::to_string(pairs) + " antipodal pairs");
  return plan;
}

}  // namespace s2g::grasp
