#include "s2g/grasp/trial.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

// Bullet is linked in double precision (the -float64 libraries, see grasp/CMakeLists.txt), which
// defines BT_USE_DOUBLE_PRECISION for this file: btScalar is double, matching Eigen's doubles.
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/Gimpact/btGImpactCollisionAlgorithm.h>
#include <BulletCollision/Gimpact/btGImpactShape.h>

#include "mass_properties.h"
#include "qhull_util.h"
#include "s2g/core/rng.h"

static_assert(sizeof(btScalar) == sizeof(double),
              "s2g_grasp must be built against Bullet's double-precision (-float64) libraries");

namespace s2g::grasp {
namespace {

constexpr double kMargin = 0.001;  // Bullet's default 0.04 m would swallow a 12 mm finger.
constexpr double kTouchM = 0.0005;  // a finger touches the object at a contact closer than this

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

/// Collision shape of the object in its principal body frame B (origin at the centroid).
btCollisionShape* MakeObjectShape(PhysicsWorld& physics, const Eigen::Matrix3Xd& vertices_B,
                                  const Eigen::Matrix3Xi& faces, bool convex) {
  if (convex) {
    auto hull = std::make_unique<btConvexHullShape>();
    for (Eigen::Index i = 0; i < vertices_B.cols(); ++i)
      hull->addPoint(ToBt(vertices_B.col(i)), false);
    hull->recalcLocalAabb();
    hull->setMargin(kMargin);
    // Polyhedral features make Bullet clip faces against faces (a contact patch under a finger
    // pad) instead of accumulating single GJK points, which lets pinched objects slip out.
    hull->initializePolyhedralFeatures();
    return physics.Own(std::move(hull));
  }
  auto indices = std::make_unique<std::vector<int>>(faces.data(), faces.data() + faces.size());
  auto coords = std::make_unique<std::vector<btScalar>>(vertices_B.data(),
                                                        vertices_B.data() + vertices_B.size());
  auto array = std::make_unique<btTriangleIndexVertexArray>(
      static_cast<int>(faces.cols()), indices->data(), 3 * static_cast<int>(sizeof(int)),
      static_cast<int>(vertices_B.cols()), coords->data(), 3 * static_cast<int>(sizeof(btScalar)));
  auto shape = std::make_unique<btGImpactMeshShape>(array.get());
  shape->setMargin(kMargin);
  shape->updateBound();
  physics.index_buffers.push_back(std::move(indices));
  physics.vertex_buffers.push_back(std::move(coords));
  physics.triangle_arrays.push_back(std::move(array));
  return physics.Own(std::move(shape));
}

btBoxShape* MakeBox(PhysicsWorld& physics, const Eigen::Vector3d& size) {
  auto box = std::make_unique<btBoxShape>(ToBt(0.5 * size));
  box->setMargin(kMargin);  // btBoxShape keeps its outer size when the margin changes
  box->initializePolyhedralFeatures();
  return physics.Own(std::move(box));
}

}  // namespace

core::Status TrialOptions::Validate() const {
  std::ostringstream err;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) err << name << " must be finite and > 0 (got " << v << "); ";
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0) || !std::isfinite(v)) err << name << " must be finite and >= 0 (got " << v << "); ";
  };
  non_negative("lift_m", lift_m);
  positive("lift_speed_mps", lift_speed_mps);
  non_negative("hold_s", hold_s);
  non_negative("settle_s", settle_s);
  positive("close_speed_mps", close_speed_mps);
  positive("max_close_s", max_close_s);
  if (!(grip_force_n < 0 || grip_force_n > 0)) err << "grip_force_n must be > 0, or < 0 for the gripper's max; ";
  non_negative("friction", friction);
  positive("time_step_s", time_step_s);
  if (time_step_s > 0.02) err << "time_step_s must be <= 0.02 (got " << time_step_s << "); ";
  if (solver_iterations < 1) err << "solver_iterations must be >= 1; ";
  non_negative("placement_noise_m", placement_noise_m);
  non_negative("placement_noise_rad", placement_noise_rad);
  if (!(min_lift_fraction > 0 && min_lift_fraction <= 1))
    err << "min_lift_fraction must be in (0, 1] (got " << min_lift_fraction << "); ";
  const std::string s = err.str();
  return s.empty() ? core::Status::Ok() : core::Status::Fail("TrialOptions: " + s);
}

TrialResult RunGraspTrial(const core::TriangleMesh& ground_truth_object, double object_mass_kg,
                          const core::Plane& support, const GripperModel& gripper,
                          const Grasp& grasp, const TrialOptions& options, std::uint64_t seed) {
  if (auto st = options.Validate(); !st.ok()) throw core::Error(st.message());
  if (auto st = gripper.Validate(); !st.ok()) throw core::Error(st.message());
  if (ground_truth_object.empty()) throw core::Error("RunGraspTrial: empty object mesh");
  if (!(object_mass_kg > 0))
    throw core::Error("RunGraspTrial: object_mass_kg must be > 0 (got " +
                      std::to_string(object_mass_kg) + ")");
  ground_truth_object.CheckConsistent();

  TrialResult result;
  const Eigen::Vector3d up = support.normal.normalized();
  const double dt = options.time_step_s;
  const double grip_force = options.grip_force_n > 0 ? options.grip_force_n : gripper.max_grip_force_n;

  // Object: uniform density, body frame at the centroid along the principal axes.
  const internal::MassProperties mp = internal::ComputeMassProperties(ground_truth_object);
  const Eigen::Matrix3d inertia = mp.inertia_per_density * (object_mass_kg / mp.volume);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  Eigen::Matrix3d R_WB = eig.eigenvectors();
  if (R_WB.determinant() < 0) R_WB.col(2) *= -1.0;
  const Eigen::Matrix3Xd vertices_B =
      R_WB.transpose() * (ground_truth_object.vertices.colwise() - mp.centroid);
  const internal::HullSummary hull = internal::ComputeHull(ground_truth_object.vertices, /*volume=*/true);
  if (!hull.status.ok()) {
    result.status = core::Status::Fail("convex hull of the object failed: " + hull.status.message());
    result.message = result.status.message();
    return result;
  }
  const bool convex = mp.volume >= 0.99 * hull.volume;

  PhysicsWorld physics(-9.81 * up, options.solver_iterations);
  auto* plane = physics.Own(std::make_unique<btStaticPlaneShape>(ToBt(up), -support.d));
  // Bullet multiplies the two bodies' friction coefficients: give μ to the object and 1 to the
  // support and fingers, so every pair with the object has μ.
  physics.AddBody(plane, 0.0, btVector3(0, 0, 0), btTransform::getIdentity(), 1.0);
  btCollisionShape* object_shape =
      MakeObjectShape(physics, vertices_B, ground_truth_object.faces, convex);
  btRigidBody* object = physics.AddBody(object_shape, object_mass_kg, ToBt(eig.eigenvalues()),
                                        ToBt(R_WB, mp.centroid), options.friction);
  object->setRollingFriction(0.0);

  auto com_height = [&] { return up.dot(ToEigen(object->getCenterOfMassPosition())); };
  const int settle_steps = static_cast<int>(std::lround(options.settle_s / dt));
  for (int i = 0; i < settle_steps; ++i) physics.Step(dt);
  const double start_height = com_height();

  // Gripper, placed open at the (optionally perturbed) grasp pose.
  core::Rng rng(seed);
  Eigen::Vector3d dp, dw;
  for (int i = 0; i < 3; ++i) dp[i] = options.placement_noise_m * rng.Normal();
  for (int i = 0; i < 3; ++i) dw[i] = options.placement_noise_rad * rng.Normal();
  core::Pose X_WG = grasp.X_WG;
  X_WG.translation() += dp;
  if (dw.norm() > 0) X_WG.linear() = Eigen::AngleAxisd(dw.norm(), dw.normalized()) * X_WG.linear();
  const Eigen::Matrix3d R_WG = X_WG.linear();

  const auto boxes = GripperBoxes(gripper, gripper.max_opening_m, X_WG);
  const Eigen::Vector3d p_GPalm = X_WG.inverse() * boxes[0].center;
  btRigidBody* palm = physics.AddBody(MakeBox(physics, boxes[0].size), 0.0, btVector3(0, 0, 0),
                                      ToBt(R_WG, boxes[0].center), 1.0);
  palm->setCollisionFlags(palm->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);

  btBoxShape* finger_shape = MakeBox(physics, boxes[1].size);
  btVector3 finger_inertia;
  finger_shape->calculateLocalInertia(gripper.finger_mass_kg, finger_inertia);
  btRigidBody* fingers[2];
  btSliderConstraint* sliders[2];
  const double half_t = 0.5 * gripper.finger_thickness_m;
  Eigen::Vector3d p_FPad[2];  // each finger's pad centre in its body frame (axes of G)
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p_GFinger = X_WG.inverse() * boxes[1 + i].center;
    p_FPad[i] = Eigen::Vector3d(i == 0 ? half_t : -half_t, 0.0, 0.0) - Eigen::Vector3d(0.0, p_GFinger.y(), p_GFinger.z());
  }
  for (int i = 0; i < 2; ++i) {
    fingers[i] = physics.AddBody(finger_shape, gripper.finger_mass_kg, finger_inertia,
                                 ToBt(R_WG, boxes[1 + i].center), 1.0);
    // Slider frames: x along the finger's outward direction, on G's x axis: at G's origin on the
    // palm and at the finger's centre line level with its pad centre on the finger (a slider holds
    // its two frames on one line; with the finger's own centre there, 17 mm behind the pad along
    // the approach, the fingers were pulled that much deeper than planned). The slider position is
    // then the distance from G's origin to the finger's centre line (opening/2 + thickness/2).
    const Eigen::Matrix3d R_out =
        i == 0 ? Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))
               : Eigen::Matrix3d::Identity();
    const btTransform frame_palm = ToBt(R_out, -p_GPalm);
    const btTransform frame_finger = ToBt(R_out, Eigen::Vector3d(0.0, p_FPad[i].y(), p_FPad[i].z()));
    auto slider = std::make_unique<btSliderConstraint>(*palm, *fingers[i], frame_palm, frame_finger, true);
    slider->setLowerLinLimit(half_t + 0.0005);
    slider->setUpperLinLimit(0.5 * gripper.max_opening_m + half_t);
    slider->setLowerAngLimit(0.0);
    slider->setUpperAngLimit(0.0);
    slider->setPoweredLinMotor(true);
    slider->setTargetLinMotorVelocity(0.0);
    slider->setMaxLinMotorForce(grip_force);
    sliders[i] = physics.AddConstraint(std::move(slider));
  }
  auto opening = [&] {
    double o = 0.0;
    for (auto* s : sliders) {
      s->calculateTransforms(s->getRigidBodyA().getCenterOfMassTransform(),
                             s->getRigidBodyB().getCenterOfMassTransform());
      o += s->getLinearPos() - half_t;
    }
    return o;
  };
  auto move_palm = [&](double rise) {
    const btTransform X = ToBt(R_WG, boxes[0].center + rise * up);
    palm->getMotionState()->setWorldTransform(X);
    palm->setWorldTransform(X);
  };
  auto diverged = [&] { return !ToEigen(object->getCenterOfMassPosition()).allFinite(); };

  // Close under the force limit until both fingers stall.
  for (auto* s : sliders) s->setTargetLinMotorVelocity(-options.close_speed_mps);
  const int max_close_steps = static_cast<int>(std::ceil(options.max_close_s / dt));
  double last_opening = opening();
  int still = 0;
  for (int i = 0; i < max_close_steps && still < 10; ++i) {
    move_palm(0.0);
    physics.Step(dt);
    for (int f = 0; f < 2; ++f) {
      auto& at = f == 0 ? result.pad_a_at_touch : result.pad_b_at_touch;
      if (!at && physics.Touching(object, fingers[f], kTouchM)) {
        at = ToEigen(fingers[f]->getCenterOfMassTransform() * ToBt(p_FPad[f]));
      }
    }
    const double o = opening();
    // Stalled: closing at less than 5% of the commanded speed (both fingers together).
    still = std::abs(o - last_opening) < 0.05 * 2.0 * options.close_speed_mps * dt ? still + 1 : 0;
    last_opening = o;
  }
  const double closed_opening = opening();

  // Lift along the support normal, then hold.
  const int lift_steps = static_cast<int>(std::ceil(options.lift_m / options.lift_speed_mps / dt));
  for (int i = 1; i <= lift_steps; ++i) {
    move_palm(std::min(options.lift_m, i * dt * options.lift_speed_mps));
    physics.Step(dt);
  }
  const int hold_steps = static_cast<int>(std::lround(options.hold_s / dt));
  for (int i = 0; i < hold_steps; ++i) {
    move_palm(options.lift_m);
    physics.Step(dt);
  }
  if (diverged()) {
    result.status = core::Status::Fail("Bullet simulation diverged (object position not finite)");
    result.message = result.status.message();
    return result;
  }

  result.object_lift_m = com_height() - start_height;
  result.final_opening_m = opening();
  result.touching_a = physics.Touching(object, fingers[0], 0.002);
  result.touching_b = physics.Touching(object, fingers[1], 0.002);
  const bool lifted = result.object_lift_m >= options.min_lift_fraction * options.lift_m;
  result.success = lifted && result.touching_a && result.touching_b;
  std::ostringstream msg;
  msg << (result.success ? "held" : "dropped or missed") << ": closed to "
      << closed_opening * 1e3 << " mm, object rose " << result.object_lift_m * 1e3
      << " mm, final opening " << result.final_opening_m * 1e3 << " mm, touching a/b "
      << result.touching_a << "/" << result.touching_b << ", " << (convex ? "convex hull" : "GImpact")
      << " object";
  result.message = msg.str();
  return result;
}

}  // namespace s2g::grasp
