#include "s2g/grasp/trial.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

// Bullet is linked in double precision (the -float64 libraries, see grasp/CMakeLists.txt), which
// defines BT_USE_DOUBLE_PRECISION for this file: btScalar is double, matching Eigen's doubles.
#include <btBulletDynamicsCommon.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <BulletCollision/Gimpact/btGImpactCollisionAlgorithm.h>
#include <BulletCollision/Gimpact/btGImpactShape.h>
#include <LinearMath/btConvexHullComputer.h>

#include "qhull_util.h"
#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/grasp/robust.h"

static_assert(sizeof(btScalar) == sizeof(double),
              "s2g_grasp must be built against Bullet's double-precision (-float64) libraries");

namespace s2g::grasp {
namespace {

constexpr double kMargin = 0.001;  // Bullet's default 0.04 m would swallow a 12 mm finger.
constexpr double kTouchM = 0.0005;  // a finger touches the object at a contact closer than this
constexpr double kHoldTouchM = 0.002;
constexpr double kContactM = 1e-9;  // in contact: a contact point at distance <= 0 (a 1 nm tolerance)  // at the end, a finger still holds the object within this
/// Per-trial friction draws are truncated to the robust ε's range (robust.h).
constexpr double kMinFriction = kMinSampledFriction, kMaxFriction = kMaxSampledFriction;
/// A convex hull whose volume the mesh fills to this fraction makes the body a convex hull shape.
constexpr double kConvexVolumeFraction = 0.99;
/// Stalled fingers: closing at less than this fraction of the commanded speed for kStallSteps steps.
constexpr double kStallFraction = 0.05;
constexpr int kStallSteps = 10;
/// Gains of the fingers' mirror coupling (SimGripper::Drive), for ~0.3 kg between 50 g fingers:
/// 10 N per mm of asymmetry, about critically damped.
constexpr double kCouplingNPerM = 1e4, kCouplingNsPerM = 110.0;
/// The object has left the fingers when it touched neither for this long.
constexpr double kDropS = 0.1;
/// The slab under a single object's support plane (SingleObjectScene).
constexpr double kSlabSizeM = 4.0, kSlabThicknessM = 0.1;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btTransform ToBt(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  const btMatrix3x3 m(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                      R(2, 2));
  return btTransform(m, ToBt(t));
}

/// Owns a Bullet world and everything in it; removes bodies and constraints before deleting them.
class PhysicsWorld {
 public:
  PhysicsWorld(const Eigen::Vector3d& gravity, int solver_iterations)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &solver_, &config_) {
    btGImpactCollisionAlgorithm::registerAlgorithm(&dispatcher_);
    world_.setGravity(ToBt(gravity));
    world_.getSolverInfo().m_numIterations = solver_iterations;
    // Two friction directions per contact: with one (along the sliding velocity) a pinched
    // object creeps out of the fingers even far inside the friction cone.
    world_.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  }
  ~PhysicsWorld() {
    for (auto it = constraints_.rbegin(); it != constraints_.rend(); ++it)
      world_.removeConstraint(it->get());
    for (auto it = bodies_.rbegin(); it != bodies_.rend(); ++it) world_.removeRigidBody(it->get());
  }
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  template <class Shape>
  Shape* Own(std::unique_ptr<Shape> shape) {
    Shape* raw = shape.get();
    shapes_.push_back(std::move(shape));
    return raw;
  }
  btRigidBody* AddBody(btCollisionShape* shape, double mass, const btVector3& inertia,
                       const btTransform& X, double friction) {
    motion_states_.push_back(std::make_unique<btDefaultMotionState>(X));
    btRigidBody::btRigidBodyConstructionInfo info(mass, motion_states_.back().get(), shape, inertia);
    info.m_friction = friction;
    info.m_restitution = 0.0;
    bodies_.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = bodies_.back().get();
    body->setActivationState(DISABLE_DEACTIVATION);
    // Friction anchors keep a sticking contact where it started instead of letting it creep,
    // which is what a held object needs.
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world_.addRigidBody(body);
    return body;
  }
  template <class C>
  C* AddConstraint(std::unique_ptr<C> c) {
    C* raw = c.get();
    world_.addConstraint(raw, /*disableCollisionsBetweenLinkedBodies=*/true);
    constraints_.push_back(std::move(c));
    return raw;
  }
  void Step(double dt) { world_.stepSimulation(dt, 0); }
  /// Calls f(body0, body1) for each pair of bodies with a contact point closer than `distance`.
  template <class F>
  void ForEachTouch(double distance, F&& f) {
    for (int i = 0; i < dispatcher_.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher_.getManifoldByIndexInternal(i);
      for (int k = 0; k < m->getNumContacts(); ++k)
        if (m->getContactPoint(k).getDistance() < distance) {
          f(m->getBody0(), m->getBody1());
          break;
        }
    }
  }
  /// True when the two bodies have a contact point closer than `distance`.
  bool Touching(const btCollisionObject* a, const btCollisionObject* b, double distance) {
    for (int i = 0; i < dispatcher_.getNumManifolds(); ++i) {
      const btPersistentManifold* m = dispatcher_.getManifoldByIndexInternal(i);
      if (!((m->getBody0() == a && m->getBody1() == b) || (m->getBody0() == b && m->getBody1() == a)))
        continue;
      for (int k = 0; k < m->getNumContacts(); ++k)
        if (m->getContactPoint(k).getDistance() < distance) return true;
    }
    return false;
  }

  // Triangle data of GImpact shapes must outlive them.
  std::vector<std::unique_ptr<std::vector<int>>> index_buffers;
  std::vector<std::unique_ptr<std::vector<btScalar>>> vertex_buffers;
  std::vector<std::unique_ptr<btTriangleIndexVertexArray>> triangle_arrays;

 private:
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  std::vector<std::unique_ptr<btTypedConstraint>> constraints_;
};

/// Bullet's view of a triangle mesh, its buffers owned by the world (they must outlive the shape).
btTriangleIndexVertexArray* TriangleArray(PhysicsWorld& physics, const Eigen::Matrix3Xd& vertices,
                                          const Eigen::Matrix3Xi& faces) {
  auto indices = std::make_unique<std::vector<int>>(faces.data(), faces.data() + faces.size());
  auto coords = std::make_unique<std::vector<btScalar>>(vertices.data(), vertices.data() + vertices.size());
  auto array = std::make_unique<btTriangleIndexVertexArray>(
      static_cast<int>(faces.cols()), indices->data(), 3 * static_cast<int>(sizeof(int)),
      static_cast<int>(vertices.cols()), coords->data(), 3 * static_cast<int>(sizeof(btScalar)));
  physics.index_buffers.push_back(std::move(indices));
  physics.vertex_buffers.push_back(std::move(coords));
  physics.triangle_arrays.push_back(std::move(array));
  return physics.triangle_arrays.back().get();
}

/// The convex hull shape of a set of points, built from the hull's vertices only (Bullet's
/// btConvexHullComputer): the support mapping GJK calls scans these points, and a mesh has many
/// more vertices than its hull (every point inside or on a face of the hull is dropped; the
/// shape is the same).
std::unique_ptr<btConvexHullShape> MakeHullShape(const Eigen::Matrix3Xd& vertices) {
  btConvexHullComputer computer;
  computer.compute(vertices.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(vertices.cols()), 0.0, 0.0);
  auto hull = std::make_unique<btConvexHullShape>();
  // The input points themselves (the computer's vertices are rounded to its integer grid).
  for (int i = 0; i < computer.original_vertex_index.size(); ++i)
    hull->addPoint(ToBt(vertices.col(computer.original_vertex_index[i])), false);
  hull->recalcLocalAabb();
  hull->setMargin(kMargin);
  // Polyhedral features make Bullet clip faces against faces (a contact patch under a finger
  // pad) instead of accumulating single GJK points, which lets pinched objects slip out.
  hull->initializePolyhedralFeatures();
  return hull;
}

/// GImpact shape of a concave dynamic object in its principal body frame B.
btCollisionShape* MakeGImpactShape(PhysicsWorld& physics, const Eigen::Matrix3Xd& vertices_B,
                                   const Eigen::Matrix3Xi& faces) {
  auto shape = std::make_unique<btGImpactMeshShape>(TriangleArray(physics, vertices_B, faces));
  shape->setMargin(kMargin);
  shape->updateBound();
  return physics.Own(std::move(shape));
}

/// A static concave mesh: Bullet's BVH triangle mesh (world frame).
btCollisionShape* MakeStaticMeshShape(PhysicsWorld& physics, const core::TriangleMesh& mesh) {
  auto shape = std::make_unique<btBvhTriangleMeshShape>(TriangleArray(physics, mesh.vertices, mesh.faces), true);
  shape->setMargin(kMargin);
  return physics.Own(std::move(shape));
}

btBoxShape* MakeBox(PhysicsWorld& physics, const Eigen::Vector3d& size) {
  auto box = std::make_unique<btBoxShape>(ToBt(0.5 * size));
  box->setMargin(kMargin);  // btBoxShape keeps its outer size when the margin changes
  box->initializePolyhedralFeatures();
  return physics.Own(std::move(box));
}

/// The bodies of the world in Bullet, by name.
struct NamedBody {
  const btRigidBody* body;
  std::string name;
};

/// Mass properties in the principal frame B and the shape of one trial body.
struct BodyModel {
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  ///< principal moments
  bool convex = true;
  /// The shape's vertices: in B for a dynamic body, in the world for a static one.
  Eigen::Matrix3Xd vertices;
};

BodyModel ModelBody(const TrialBody& body) {
  BodyModel m;
  const core::MassProperties mp = core::ComputeMassProperties(body.mesh);
  const internal::HullSummary hull = internal::ComputeHull(body.mesh.vertices, /*volume=*/true);
  if (!hull.status.ok())
    throw core::Error("RunGraspTrial: convex hull of '" + body.name + "' failed: " + hull.status.message());
  m.convex = mp.volume >= kConvexVolumeFraction * hull.volume;
  m.centroid = mp.centroid;
  if (body.mass_kg > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia_per_density * (body.mass_kg / mp.volume));
    m.R_WB = eig.eigenvectors();
    if (m.R_WB.determinant() < 0) m.R_WB.col(2) *= -1.0;
    m.inertia = eig.eigenvalues();
    m.vertices = m.R_WB.transpose() * (body.mesh.vertices.colwise() - m.centroid);
  } else {
    m.vertices = body.mesh.vertices;
  }
  return m;
}

/// What the trials of one scene share, computed once (RunGraspTrials) instead of per trial: the
/// scene checked, each body's mass properties, convexity test (a Qhull hull) and vertices, and
/// the convex bodies' hull shapes. The trials' worlds (one per thread) share those shapes: Bullet
/// only reads a convex hull shape and its polyhedron while it simulates.
struct PreparedScene {
  std::vector<BodyModel> bodies;
  std::vector<std::unique_ptr<btConvexHullShape>> hulls;  ///< per body; null for a concave one
};

PreparedScene PrepareScene(const TrialScene& scene) {
  if (auto st = scene.Validate(); !st.ok()) throw core::Error(st.message());
  PreparedScene prepared;
  for (const TrialBody& b : scene.bodies) {
    b.mesh.CheckConsistent();
    prepared.bodies.push_back(ModelBody(b));
    const BodyModel& m = prepared.bodies.back();
    prepared.hulls.push_back(m.convex ? MakeHullShape(m.vertices) : nullptr);
  }
  return prepared;
}

/// The gripper in Bullet: a kinematic palm and its fingers, two on motorised sliders (parallel
/// jaws) or N on motorised hinges (flexing fingers).
struct SimGripper {
  GripperKind kind = GripperKind::kParallelJaw;
  btRigidBody* palm = nullptr;
  std::vector<btRigidBody*> fingers;
  std::vector<Eigen::Vector3d> p_FPad;  ///< each finger's pad centre in its body frame
  std::vector<btSliderConstraint*> sliders;  ///< parallel jaws
  std::vector<btHingeConstraint*> hinges;    ///< flexing fingers
  core::Pose X_WG = core::Pose::Identity();  ///< the (perturbed) grasp pose
  Eigen::Vector3d palm_center_at_grasp = Eigen::Vector3d::Zero();
  double half_thickness = 0.0;  ///< parallel jaws
  double lever = 0.0;           ///< flexing fingers: hinge to pad centre
  double max_flex = 0.0;
  double last_asym = 0.0;

  /// Moves the palm to the grasp pose offset by `offset` (world).
  void MovePalm(const Eigen::Vector3d& offset) const {
    const btTransform X = ToBt(X_WG.linear(), palm_center_at_grasp + offset);
    palm->getMotionState()->setWorldTransform(X);
    palm->setWorldTransform(X);
  }
  double Position(int i) const {
    btSliderConstraint* s = sliders[static_cast<std::size_t>(i)];
    s->calculateTransforms(s->getRigidBodyA().getCenterOfMassTransform(), s->getRigidBodyB().getCenterOfMassTransform());
    return s->getLinearPos() - half_thickness;
  }
  Eigen::Vector3d Pad(std::size_t i) const { return ToEigen(fingers[i]->getCenterOfMassTransform() * ToBt(p_FPad[i])); }
  /// The distance between the pads: the jaws' opening; for a hand the largest pad-to-pad distance.
  double Opening() const {
    if (kind == GripperKind::kParallelJaw) return Position(0) + Position(1);
    double widest = 0.0;
    for (std::size_t i = 0; i < fingers.size(); ++i)
      for (std::size_t j = i + 1; j < fingers.size(); ++j) widest = std::max(widest, (Pad(i) - Pad(j)).norm());
    return widest;
  }
  /// The pads' remaining closing travel, summed over the fingers (metres): it shrinks by
  /// fingers × speed × dt per step while every finger closes freely.
  double Travel() const {
    if (kind == GripperKind::kParallelJaw) return Opening();
    double left = 0.0;
    for (btHingeConstraint* h : hinges) left += lever * (max_flex - h->getHingeAngle());
    return left;
  }
  /// Drives the fingers closed at pad speed `speed` under the pad force `force`.
  /// Parallel jaws are mirrored as the Panda's and the Robotiq's fingers are (one drive): a PD
  /// term on the asymmetry shifts force from the inner finger to the outer one, so a pinched object
  /// is held at the centre. (Two equal force-limited motors alone leave it free to drift along the
  /// closing axis: 14 mm in a shake, measured.) Flexing fingers each have their own motor (the
  /// BH8's), torque-limited to force × lever.
  void Drive(double speed, double force, double dt) {
    if (kind == GripperKind::kFlexingFingers) {
      for (btHingeConstraint* h : hinges) h->enableAngularMotor(true, speed / lever, force * lever * dt);
      return;
    }
    const double asym = 0.5 * (Position(0) - Position(1));
    const double rate = (asym - last_asym) / dt;
    last_asym = asym;
    const double shift = std::clamp(kCouplingNPerM * asym + kCouplingNsPerM * rate, -force, force);
    sliders[0]->setTargetLinMotorVelocity(-speed);
    sliders[1]->setTargetLinMotorVelocity(-speed);
    sliders[0]->setMaxLinMotorForce(force + shift);
    sliders[1]->setMaxLinMotorForce(force - shift);
  }
  std::vector<std::pair<const btCollisionObject*, std::string>> Parts() const {
    std::vector<std::pair<const btCollisionObject*, std::string>> parts{{palm, "palm"}};
    for (std::size_t i = 0; i < fingers.size(); ++i)
      parts.push_back({fingers[i], kind == GripperKind::kParallelJaw ? (i == 0 ? "finger a" : "finger b")
                                                                      : "finger " + std::to_string(i + 1)});
    return parts;
  }
};

/// The gripper's kinematic palm: `box` shifted by `offset` (world).
btRigidBody* AddPalm(PhysicsWorld& physics, const core::Box& box, const Eigen::Vector3d& offset) {
  btRigidBody* palm = physics.AddBody(MakeBox(physics, box.size), 0.0, btVector3(0, 0, 0), ToBt(box.rotation, box.center + offset), 1.0);
  palm->setCollisionFlags(palm->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  return palm;
}

/// Adds parallel jaws open at `X_WG` shifted by `offset` (world), their sliders' motors idle.
SimGripper AddJaws(PhysicsWorld& physics, const GripperModel& gripper, const core::Pose& X_WG,
                   const Eigen::Vector3d& offset, double grip_force) {
  SimGripper g;
  g.X_WG = X_WG;
  g.half_thickness = 0.5 * gripper.finger_thickness_m;
  const Eigen::Matrix3d R_WG = X_WG.linear();
  const auto boxes = GripperBoxes(gripper, gripper.max_opening_m, X_WG);
  g.palm_center_at_grasp = boxes[0].center;
  const Eigen::Vector3d p_GPalm = X_WG.inverse() * boxes[0].center;
  g.palm = AddPalm(physics, boxes[0], offset);
  btBoxShape* finger_shape = MakeBox(physics, boxes[1].size);
  btVector3 finger_inertia;
  finger_shape->calculateLocalInertia(gripper.finger_mass_kg, finger_inertia);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p_GFinger = X_WG.inverse() * boxes[1 + i].center;
    const Eigen::Vector3d p_FPad = Eigen::Vector3d(i == 0 ? g.half_thickness : -g.half_thickness, 0.0, 0.0) -
                                   Eigen::Vector3d(0.0, p_GFinger.y(), p_GFinger.z());
    g.p_FPad.push_back(p_FPad);
    g.fingers.push_back(physics.AddBody(finger_shape, gripper.finger_mass_kg, finger_inertia,
                                        ToBt(R_WG, boxes[1 + i].center + offset), 1.0));
    // Slider frames: x along the finger's outward direction, on G's x axis: at G's origin on the
    // palm and at the finger's centre line level with its pad centre on the finger (a slider holds
    // its two frames on one line; with the finger's own centre there, 17 mm behind the pad along
    // the approach, the fingers were pulled that much deeper than planned). The slider position is
    // then the distance from G's origin to the finger's centre line (opening/2 + thickness/2).
    const Eigen::Matrix3d R_out = i == 0 ? Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))
                                         : Eigen::Matrix3d::Identity();
    const btTransform frame_palm = ToBt(R_out, -p_GPalm);
    const btTransform frame_finger = ToBt(R_out, Eigen::Vector3d(0.0, p_FPad.y(), p_FPad.z()));
    auto slider = std::make_unique<btSliderConstraint>(*g.palm, *g.fingers.back(), frame_palm, frame_finger, true);
    slider->setLowerLinLimit(g.half_thickness + 0.0005);
    slider->setUpperLinLimit(0.5 * gripper.max_opening_m + g.half_thickness);
    slider->setLowerAngLimit(0.0);
    slider->setUpperAngLimit(0.0);
    slider->setPoweredLinMotor(true);
    slider->setTargetLinMotorVelocity(0.0);
    slider->setMaxLinMotorForce(grip_force);
    g.sliders.push_back(physics.AddConstraint(std::move(slider)));
  }
  return g;
}

/// Adds a hand of flexing fingers, straight, at `X_WG` shifted by `offset` (world); each finger on
/// a hinge at its base (limits 0 … max flex), its motor holding it straight.
SimGripper AddHand(PhysicsWorld& physics, const GripperModel& gripper, const core::Pose& X_WG,
                   const Eigen::Vector3d& offset, double spread, double grip_force, double dt) {
  SimGripper g;
  g.kind = GripperKind::kFlexingFingers;
  g.X_WG = X_WG;
  g.lever = PadLever(gripper);
  g.max_flex = gripper.max_flex_rad;
  const core::Box palm = PalmBox(gripper, X_WG);
  g.palm_center_at_grasp = palm.center;
  g.palm = AddPalm(physics, palm, offset);
  const double t = gripper.finger_thickness_m, L = gripper.finger_length_m;
  btBoxShape* finger_shape = MakeBox(physics, Eigen::Vector3d(t, gripper.finger_width_m, L));
  btVector3 finger_inertia;
  finger_shape->calculateLocalInertia(gripper.finger_mass_kg, finger_inertia);
  // Finger body frame: its box's axes (inner normal d, hinge axis h = z × d, link z) at flex 0.
  // Hinge frames (x = d, y = z, z = -h): on the palm at the finger's base, on the finger at the
  // same point. Bullet's hinge angle is minus the rotation about the frames' z (atan2 of B's y on
  // A's x and y) and its motor drives that angle up, so with z = -h a positive angle and motor
  // turn the link's tip towards d.
  Eigen::Matrix3d R_FHinge;
  R_FHinge << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  for (std::size_t i = 0; i < gripper.fingers.size(); ++i) {
    const core::Box box = FlexFingerBox(gripper, i, spread, 0.0, X_WG);
    g.fingers.push_back(physics.AddBody(finger_shape, gripper.finger_mass_kg, finger_inertia,
                                        ToBt(box.rotation, box.center + offset), 1.0));
    // The hinge keeps a finger from colliding with the palm; neighbouring fingers may overlap
    // where they turn about their bases.
    for (std::size_t j = 0; j < i; ++j) g.fingers.back()->setIgnoreCollisionCheck(g.fingers[j], true);
    g.p_FPad.push_back(Eigen::Vector3d(0.5 * t, 0.0, 0.5 * L - 0.5 * gripper.pad_length_m));
    const Eigen::Vector3d d = FingerDirection(gripper, i, spread), h = Eigen::Vector3d::UnitZ().cross(d);
    Eigen::Matrix3d R_GHinge;
    R_GHinge << d, Eigen::Vector3d::UnitZ(), -h;
    const Eigen::Vector3d base_G(gripper.fingers[i].base_m.x(), gripper.fingers[i].base_m.y(), 0.0);
    const Eigen::Vector3d base_Palm = base_G + Eigen::Vector3d(0, 0, 0.5 * gripper.palm_size_m.z());
    auto hinge = std::make_unique<btHingeConstraint>(*g.palm, *g.fingers.back(), ToBt(R_GHinge, base_Palm),
                                                     ToBt(R_FHinge, Eigen::Vector3d(0.5 * t, 0.0, -0.5 * L)));
    hinge->setLimit(0.0, gripper.max_flex_rad);
    hinge->enableAngularMotor(true, 0.0, grip_force * g.lever * dt);
    g.hinges.push_back(physics.AddConstraint(std::move(hinge)));
  }
  return g;
}

/// The first world body a gripper part is in contact with (a contact point at distance <= 0, not
/// merely within the margin), as "<body> (<part>)", or "". One pass over the contact manifolds.
std::string GripperContact(PhysicsWorld& physics, const SimGripper& g, const std::vector<NamedBody>& world) {
  const auto parts = g.Parts();
  std::string hit;
  physics.ForEachTouch(kContactM, [&](const btCollisionObject* a, const btCollisionObject* b) {
    if (!hit.empty()) return;
    for (const auto& [part, part_name] : parts)
      for (const NamedBody& w : world)
        if ((a == part && b == w.body) || (b == part && a == w.body)) hit = w.name + " (" + part_name + ")";
  });
  return hit;
}

}  // namespace

core::Status TrialScene::Validate() const {
  std::ostringstream err;
  if (bodies.empty()) err << "no bodies; ";
  if (target >= bodies.size()) err << "target " << target << " is not a body; ";
  else if (!(bodies[target].mass_kg > 0)) err << "the target '" << bodies[target].name << "' must have a mass > 0; ";
  for (const TrialBody& b : bodies) {
    if (b.mesh.empty()) err << "body '" << b.name << "' has an empty mesh; ";
    if (!(b.mass_kg >= 0) || !std::isfinite(b.mass_kg)) err << "body '" << b.name << "' has mass " << b.mass_kg << "; ";
  }
  for (const auto& [name, box] : static_boxes)
    if (!(box.size.minCoeff() > 0)) err << "static box '" << name << "' must have positive sizes; ";
  if (!(std::abs(up.norm() - 1.0) < 1e-6)) err << "up must be a unit vector; ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("TrialScene: " + s);
}

TrialScene SingleObjectScene(const core::TriangleMesh& object, double mass_kg, const core::Plane& support) {
  TrialScene scene;
  scene.bodies.push_back({"object", object, mass_kg});
  scene.up = support.normal.normalized();
  core::Box slab;
  slab.size = Eigen::Vector3d(kSlabSizeM, kSlabSizeM, kSlabThicknessM);
  // Below the plane, centred under the object.
  const Eigen::Vector3d c = object.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(object.vertices.rowwise().mean());
  slab.center = c - (support.SignedDistance(c) / support.normal.norm() + 0.5 * kSlabThicknessM) * scene.up;
  slab.rotation.col(2) = scene.up;
  slab.rotation.col(0) = core::AnyOrthogonal(scene.up);
  slab.rotation.col(1) = scene.up.cross(slab.rotation.col(0));
  scene.static_boxes.push_back({"support", slab});
  return scene;
}

std::string TrialFailureName(TrialFailure failure) {
  switch (failure) {
    case TrialFailure::kNone: return "held";
    case TrialFailure::kPreGraspCollision: return "pre-grasp collision";
    case TrialFailure::kApproachCollision: return "approach collision";
    case TrialFailure::kMissed: return "missed";
    case TrialFailure::kDropped: return "dropped";
    case TrialFailure::kSlipped: return "slipped";
  }
  return "?";
}

core::Status TrialOptions::Validate() const {
  std::ostringstream err;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) err << name << " must be finite and > 0 (got " << v << "); ";
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0) || !std::isfinite(v)) err << name << " must be finite and >= 0 (got " << v << "); ";
  };
  non_negative("pre_grasp_m", pre_grasp_m);
  positive("approach_speed_mps", approach_speed_mps);
  non_negative("lift_m", lift_m);
  positive("lift_speed_mps", lift_speed_mps);
  non_negative("shake_amplitude_m", shake_amplitude_m);
  if (shake_cycles < 0) err << "shake_cycles must be >= 0 (got " << shake_cycles << "); ";
  positive("shake_s", shake_s);
  non_negative("hold_s", hold_s);
  non_negative("settle_s", settle_s);
  positive("close_speed_mps", close_speed_mps);
  positive("max_close_s", max_close_s);
  if (!(grip_force_n < 0 || grip_force_n > 0)) err << "grip_force_n must be > 0, or < 0 for the gripper's max; ";
  if (!(friction >= kMinFriction && friction <= kMaxFriction))
    err << "friction must be in [" << kMinFriction << ", " << kMaxFriction << "] (got " << friction << "); ";
  non_negative("friction_sigma", friction_sigma);
  positive("time_step_s", time_step_s);
  if (time_step_s > 0.02) err << "time_step_s must be <= 0.02 (got " << time_step_s << "); ";
  if (solver_iterations < 1) err << "solver_iterations must be >= 1; ";
  non_negative("placement_noise_m", placement_noise_m);
  non_negative("placement_noise_rad", placement_noise_rad);
  if (!(min_lift_fraction > 0 && min_lift_fraction <= 1))
    err << "min_lift_fraction must be in (0, 1] (got " << min_lift_fraction << "); ";
  positive("max_slip_m", max_slip_m);
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("TrialOptions: " + s);
}

namespace {

/// One trial on a scene prepared by PrepareScene; options and gripper already validated.
TrialResult RunPreparedTrial(const TrialScene& scene, const PreparedScene& prepared, const GripperModel& gripper,
                             const Grasp& grasp, const TrialOptions& options, std::uint64_t seed) {

  TrialResult result;
  const Eigen::Vector3d up = scene.up;
  const double dt = options.time_step_s;
  const double grip_force = options.grip_force_n > 0 ? options.grip_force_n : gripper.max_grip_force_n;
  auto steps = [dt](double seconds) { return static_cast<int>(std::lround(seconds / dt)); };

  // The trial's draws: placement error, then friction.
  core::Rng rng(seed);
  const core::Pose placement_error = DrawRigidMotion(options.placement_noise_m, options.placement_noise_rad, rng);
  result.friction = options.friction_sigma > 0
                        ? TruncatedNormal(options.friction, options.friction_sigma, kMinFriction, kMaxFriction, rng)
                        : options.friction;

  // World: static boxes, then the bodies (the target's model kept for the report).
  PhysicsWorld physics(-9.81 * up, options.solver_iterations);
  std::vector<NamedBody> world;
  for (const auto& [name, box] : scene.static_boxes) {
    auto* b = physics.AddBody(MakeBox(physics, box.size), 0.0, btVector3(0, 0, 0), ToBt(box.rotation, box.center), 1.0);
    world.push_back({b, name});
  }
  btRigidBody* object = nullptr;
  bool target_convex = true;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const TrialBody& body = scene.bodies[i];
    const BodyModel& m = prepared.bodies[i];
    btRigidBody* rb = nullptr;
    if (body.mass_kg > 0) {
      btCollisionShape* shape = m.convex ? prepared.hulls[i].get() : MakeGImpactShape(physics, m.vertices, body.mesh.faces);
      rb = physics.AddBody(shape, body.mass_kg,
                           ToBt(m.inertia), ToBt(m.R_WB, m.centroid), result.friction);
      rb->setRollingFriction(0.0);
    } else {
      btCollisionShape* shape = m.convex ? prepared.hulls[i].get()
                                         : MakeStaticMeshShape(physics, body.mesh);
      rb = physics.AddBody(shape, 0.0, btVector3(0, 0, 0), btTransform::getIdentity(), result.friction);
    }
    world.push_back({rb, body.name});
    if (i == scene.target) {
      object = rb;
      target_convex = m.convex;
    }
  }
  auto com_height = [&] { return up.dot(ToEigen(object->getCenterOfMassPosition())); };
  for (int i = 0, n = steps(options.settle_s); i < n; ++i) physics.Step(dt);
  const double start_height = com_height();

  // The (perturbed) grasp pose; the gripper appears open at the pre-grasp pose.
  // The error is applied in the world frame, about the grasp pose's origin.
  core::Pose X_WG = grasp.X_WG;
  X_WG.translation() += placement_error.translation();
  X_WG.linear() = placement_error.linear() * X_WG.linear();
  const Eigen::Vector3d approach = X_WG.linear().col(2), across = X_WG.linear().col(1);
  const Eigen::Vector3d pre_grasp = -options.pre_grasp_m * approach;
  SimGripper g = gripper.kind == GripperKind::kParallelJaw
                     ? AddJaws(physics, gripper, X_WG, pre_grasp, grip_force)
                     : AddHand(physics, gripper, X_WG, pre_grasp, grasp.spread_rad, grip_force, dt);

  std::ostringstream msg;
  auto finish = [&](TrialFailure failure) {
    result.failure = failure;
    result.success = failure == TrialFailure::kNone;
    result.final_opening_m = g.Opening();
    msg << TrialFailureName(failure) << ": " << (target_convex ? "convex hull" : "GImpact") << " target, mu "
        << result.friction;
    result.message = msg.str();
    return result;
  };

  // Pre-grasp and approach: any contact with the world before the fingers close fails the trial.
  g.MovePalm(-options.pre_grasp_m * approach);
  physics.Step(dt);
  if (std::string hit = GripperContact(physics, g, world); !hit.empty()) {
    result.collided_with = hit;
    msg << "at the pre-grasp pose " << options.pre_grasp_m * 1e3 << " mm back the gripper touches " << hit << "; ";
    return finish(TrialFailure::kPreGraspCollision);
  }
  const int approach_steps = static_cast<int>(std::ceil(options.pre_grasp_m / options.approach_speed_mps / dt));
  for (int i = 1; i <= approach_steps; ++i) {
    const double back = std::max(0.0, options.pre_grasp_m - i * dt * options.approach_speed_mps);
    g.MovePalm(-back * approach);
    physics.Step(dt);
    if (std::string hit = GripperContact(physics, g, world); !hit.empty()) {
      result.collided_with = hit;
      msg << "the approach hit " << hit << " " << back * 1e3 << " mm before the grasp pose; ";
      return finish(TrialFailure::kApproachCollision);
    }
  }

  // Close under the force limit until the fingers stall.
  const std::size_t n_fingers = g.fingers.size();
  double last_travel = g.Travel();
  for (int i = 0, still = 0, n = static_cast<int>(std::ceil(options.max_close_s / dt)); i < n && still < kStallSteps; ++i) {
    g.Drive(options.close_speed_mps, grip_force, dt);
    g.MovePalm(Eigen::Vector3d::Zero());
    physics.Step(dt);
    for (std::size_t f = 0; f < 2; ++f) {
      auto& at = f == 0 ? result.pad_a_at_touch : result.pad_b_at_touch;
      if (!at && physics.Touching(object, g.fingers[f], kTouchM)) at = g.Pad(f);
    }
    const double travel = g.Travel();
    still = std::abs(travel - last_travel) < kStallFraction * n_fingers * options.close_speed_mps * dt ? still + 1 : 0;
    last_travel = travel;
  }
  msg << "closed to " << g.Opening() * 1e3 << " mm; ";
  // Held: at least two fingers on the object (both jaws).
  auto touching = [&](double d) {
    result.fingers_touching = 0;
    for (std::size_t f = 0; f < n_fingers; ++f) {
      const bool on = physics.Touching(object, g.fingers[f], d);
      result.fingers_touching += on ? 1 : 0;
      if (f == 0) result.touching_a = on;
      if (f == 1) result.touching_b = on;
    }
    return result.fingers_touching >= 2;
  };
  if (!touching(kHoldTouchM)) return finish(TrialFailure::kMissed);
  auto object_in_palm = [&] {
    return ToEigen(g.palm->getCenterOfMassTransform().inverse() * object->getCenterOfMassPosition());
  };
  const Eigen::Vector3d p_PO_closed = object_in_palm();

  // Lift along up, shake across the fingers, hold; note when the object leaves the fingers.
  // Dropped: touching neither finger for kDropS; the drop time is when that began.
  const int drop_steps = std::max(1, steps(kDropS));
  double t = 0.0, lost_since = 0.0;
  int lost = 0;
  auto step_at = [&](const Eigen::Vector3d& offset) {
    g.Drive(options.close_speed_mps, grip_force, dt);
    g.MovePalm(offset);
    physics.Step(dt);
    t += dt;
    const bool held = std::any_of(g.fingers.begin(), g.fingers.end(),
                                  [&](const btRigidBody* f) { return physics.Touching(object, f, kHoldTouchM); });
    if (held) {
      lost = 0;
      return;
    }
    if (lost++ == 0) lost_since = t;
    if (lost == drop_steps && !result.drop_time_s) result.drop_time_s = lost_since;
  };
  const int lift_steps = static_cast<int>(std::ceil(options.lift_m / options.lift_speed_mps / dt));
  for (int i = 1; i <= lift_steps; ++i) step_at(std::min(options.lift_m, i * dt * options.lift_speed_mps) * up);
  const int shake_steps = options.shake_cycles > 0 ? steps(options.shake_s) : 0;
  for (int i = 1; i <= shake_steps; ++i) {
    const double phase = 2.0 * M_PI * options.shake_cycles * i / shake_steps;
    step_at(options.lift_m * up + options.shake_amplitude_m * std::sin(phase) * across);
  }
  for (int i = 0, n = steps(options.hold_s); i < n; ++i) step_at(options.lift_m * up);
  if (!ToEigen(object->getCenterOfMassPosition()).allFinite()) {
    result.status = core::Status::Fail("Bullet simulation diverged (object position not finite)");
    result.message = result.status.message();
    return result;
  }

  result.object_lift_m = com_height() - start_height;
  result.slip_m = (object_in_palm() - p_PO_closed).norm();
  msg << "object rose " << result.object_lift_m * 1e3 << " mm, slipped " << result.slip_m * 1e3 << " mm";
  if (result.drop_time_s) msg << ", left the fingers " << *result.drop_time_s << " s after the lift began";
  msg << "; ";
  const bool lifted = result.object_lift_m >= options.min_lift_fraction * options.lift_m;
  if (!touching(kHoldTouchM) || !lifted) return finish(TrialFailure::kDropped);
  if (result.slip_m > options.max_slip_m) return finish(TrialFailure::kSlipped);
  return finish(TrialFailure::kNone);
}

}  // namespace

TrialResult RunGraspTrial(const TrialScene& scene, const GripperModel& gripper, const Grasp& grasp,
                          const TrialOptions& options, std::uint64_t seed) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (auto st = gripper.Validate(); !st.ok()) throw core::Error(st.message());
  return RunPreparedTrial(scene, PrepareScene(scene), gripper, grasp, options, seed);
}

TrialResult RunGraspTrial(const core::TriangleMesh& ground_truth_object, double object_mass_kg,
                          const core::Plane& support, const GripperModel& gripper, const Grasp& grasp,
                          const TrialOptions& options, std::uint64_t seed) {
  if (ground_truth_object.empty()) throw core::Error("RunGraspTrial: empty object mesh");
  if (!(object_mass_kg > 0))
    throw core::Error("RunGraspTrial: object_mass_kg must be > 0 (got " + std::to_string(object_mass_kg) + ")");
  return RunGraspTrial(SingleObjectScene(ground_truth_object, object_mass_kg, support), gripper, grasp, options, seed);
}

std::vector<TrialResult> RunGraspTrials(const TrialScene& scene, const GripperModel& gripper,
                                        const std::vector<Grasp>& grasps, const TrialOptions& options,
                                        const std::vector<std::uint64_t>& seeds, int threads) {
  if (grasps.size() != seeds.size()) throw core::Error("RunGraspTrials: one seed per grasp is needed");
  if (threads < 0) throw core::Error("RunGraspTrials: threads must be >= 0");
  if (grasps.empty()) return {};
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (auto st = gripper.Validate(); !st.ok()) throw core::Error(st.message());
  const PreparedScene prepared = PrepareScene(scene);
  std::vector<TrialResult> results(grasps.size());
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  tbb::parallel_for(std::size_t{0}, grasps.size(), [&](std::size_t i) {
    results[i] = RunPreparedTrial(scene, prepared, gripper, grasps[i], options, seeds[i]);
  });
  return results;
}

}  // namespace s2g::grasp
