#pragma once
// The planning world in FCL (OBBRSS BVHs): the object, the other modelled objects and the support.
// Internal to the grasp module (FCL stays out of the public headers).
#include <memory>
#include <optional>
#include <vector>

#include "s2g/core/mesh.h"
#include "s2g/core/types.h"
#include "s2g/grasp/planner.h"
#include "s2g/grasp/quality.h"

namespace fcl {
template <typename S>
class CollisionObject;
}

namespace s2g::grasp::internal {

/// A mesh for FCL with its AABB tree for containment and closest points.
struct MeshCollider {
  explicit MeshCollider(const core::TriangleMesh& mesh);
  ~MeshCollider();
  core::AabbTree tree;
  bool closed = true;  ///< an open mesh (a partial view) has no inside
  std::unique_ptr<fcl::CollisionObject<double>> object;
};

/// Checks boxes against the object and the rest of the planning world.
class CollisionScene {
 public:
  /// `clearance`: the support's solid is raised by this much (n·p + d <= clearance collides).
  CollisionScene(const core::TriangleMesh& object, const core::Plane& support,
                 const std::vector<const core::TriangleMesh*>& obstacles, double clearance);
  /// The object alone: no support, no obstacles.
  explicit CollisionScene(const core::TriangleMesh& object);
  ~CollisionScene();

  bool HitsObject(const core::Box& box) const;
  /// The support or any other modelled object.
  bool HitsWorld(const core::Box& box) const;
  bool HitsAny(const core::Box& box) const { return HitsWorld(box) || HitsObject(box); }
  /// The point of the object nearest to the box (FCL distance), when they do not overlap.
  std::optional<Eigen::Vector3d> NearestObjectPoint(const core::Box& box) const;
  const core::AabbTree& object_tree() const { return object_.tree; }

 private:
  MeshCollider object_;
  std::vector<std::unique_ptr<MeshCollider>> obstacles_;
  std::unique_ptr<fcl::CollisionObject<double>> support_;  ///< null: no support
};

/// `box`, whose z axis is `approach`, stretched back along it by `back`: the volume it sweeps on
/// an approach from `back` behind.
core::Box SweptBack(const core::Box& box, const Eigen::Vector3d& approach, double back);

/// The quality options a plan's ε is taken with.
QualityOptions PlanQuality(const GraspPlanOptions& options);

/// The centre and torque scale of ε: a closed mesh's centroid and max radius; for an open one (a
/// surface seen from one side) the area-weighted centroid of its surface and the largest vertex
/// distance from it.
core::MassProperties QualityFrame(const core::TriangleMesh& mesh);

}  // namespace s2g::grasp::internal
