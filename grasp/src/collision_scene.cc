#include "collision_scene.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace s2g::grasp::internal {
namespace {

using BvhModel = fcl::BVHModel<fcl::OBBRSSd>;

fcl::Transform3d BoxTransform(const core::Box& box) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = box.rotation;
  T.translation() = box.center;
  return T;
}

fcl::CollisionObjectd BoxObject(const core::Box& box) {
  return fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(box.size), BoxTransform(box));
}

bool Collide(const fcl::CollisionObjectd& a, const core::Box& box) {
  const fcl::CollisionObjectd b = BoxObject(box);
  // Only a yes/no answer is needed here, so the default request (1 contact, no contact info)
  // is enough; friction-cone normals come from the object's own surface, not from FCL.
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

bool Hits(const MeshCollider& m, const core::Box& box) {
  // A box wholly inside the mesh touches no triangle: test containment of its centre too.
  if (m.closed && m.tree.Contains(box.center)) return true;
  return Collide(*m.object, box);
}

}  // namespace

MeshCollider::MeshCollider(const core::TriangleMesh& mesh) : tree(mesh), closed(mesh.IsWatertight()) {
  auto model = std::make_shared<BvhModel>();
  std::vector<fcl::Vector3d> vertices(mesh.num_vertices());
  for (std::size_t i = 0; i < vertices.size(); ++i) vertices[i] = mesh.vertices.col(i);
  std::vector<fcl::Triangle> triangles(mesh.num_faces());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    triangles[f] = fcl::Triangle(mesh.faces(0, f), mesh.faces(1, f), mesh.faces(2, f));
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  object = std::make_unique<fcl::CollisionObjectd>(model, fcl::Transform3d::Identity());
}
MeshCollider::~MeshCollider() = default;

CollisionScene::CollisionScene(const core::TriangleMesh& object, const core::Plane& support,
                               const std::vector<const core::TriangleMesh*>& obstacles, double clearance)
    : object_(object) {
  for (const core::TriangleMesh* m : obstacles)
    if (m && !m->empty()) obstacles_.push_back(std::make_unique<MeshCollider>(*m));
  auto half = std::make_shared<fcl::Halfspaced>(support.normal, clearance - support.d);
  support_ = std::make_unique<fcl::CollisionObjectd>(half, fcl::Transform3d::Identity());
}
CollisionScene::CollisionScene(const core::TriangleMesh& object) : object_(object) {}
CollisionScene::~CollisionScene() = default;

bool CollisionScene::HitsObject(const core::Box& box) const { return Hits(object_, box); }

bool CollisionScene::HitsWorld(const core::Box& box) const {
  if (support_ && Collide(*support_, box)) return true;
  for (const auto& o : obstacles_)
    if (Hits(*o, box)) return true;
  return false;
}

std::optional<Eigen::Vector3d> CollisionScene::NearestObjectPoint(const core::Box& box) const {
  const fcl::CollisionObjectd b = BoxObject(box);
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  fcl::DistanceResultd result;
  fcl::distance(object_.object.get(), &b, request, result);
  if (!(result.min_distance >= 0)) return std::nullopt;
  return Eigen::Vector3d(result.nearest_points[0]);
}

/// The quality options a plan's ε is taken with.
core::Box SweptBack(const core::Box& box, const Eigen::Vector3d& approach, double back) {
  core::Box swept = box;
  swept.size.z() += back;
  swept.center -= 0.5 * back * approach;
  return swept;
}

QualityOptions PlanQuality(const GraspPlanOptions& options) {
  QualityOptions q;
  q.friction = options.friction;
  q.cone_edges = options.cone_edges;
  q.model = options.contact_model;
  return q;
}

/// The centre and torque scale of ε: a closed mesh's centroid and max radius; for an open one (a
/// surface seen from one side) the area-weighted centroid of its surface and the largest vertex
/// distance from it.
core::MassProperties QualityFrame(const core::TriangleMesh& mesh) {
  if (mesh.IsWatertight()) return core::ComputeMassProperties(mesh);
  core::MassProperties mp;
  double area = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f)), b = mesh.vertices.col(mesh.faces(1, f)),
                          c = mesh.vertices.col(mesh.faces(2, f));
    const double w = 0.5 * (b - a).cross(c - a).norm();
    area += w;
    mp.centroid += w * (a + b + c) / 3.0;
  }
  if (!(area > 0)) throw core::Error("PlanGrasps: the mesh has no area");
  mp.centroid /= area;
  mp.max_radius = (mesh.vertices.colwise() - mp.centroid).colwise().norm().maxCoeff();
  return mp;
}

}  // namespace s2g::grasp::internal
