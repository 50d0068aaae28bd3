#include "s2g/scenes/settle.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

// Bullet in double precision (the -float64 libraries, CMakeLists.txt's s2g_link_bullet), which
// defines BT_USE_DOUBLE_PRECISION for this file: btScalar is double, matching Eigen's doubles.
#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "tabletop.h"

static_assert(sizeof(btScalar) == sizeof(double),
              "s2g_scenes must be built against Bullet's -float64 libraries");

#ifndef S2G_MESH_DIR
#error "S2G_MESH_DIR must name the default mesh folder"
#endif

namespace s2g::scenes {
namespace fs = std::filesystem;
using core::Result;
using core::Status;

namespace {
using namespace internal;

// Physics. Half the grasp trials' 1/240 s step (grasp/trial.h): a 5 cm drop lands at 1 m/s, 2 mm a
// step, a twentieth of the thinnest object (a 35 mm box).
constexpr double kStepS = 1.0 / 480.0;
constexpr int kSolverIterations = 50;  // assumed: half the grasp trials' 100, no fingers to pinch
constexpr double kGravityMS2 = 9.81;
// Coulomb friction: the grasp trials' default μ (grasp/trial.h) for the objects, 1 for the table;
// Bullet multiplies the two (DESIGN.md trap), so μ = 0.5 on the table and 0.25 between objects.
constexpr double kObjectFriction = 0.5, kTableFriction = 1.0;
// Rolling and spinning friction (Bullet's: a torque of at most this lever times the normal force,
// against turning about a contact): assumed 0.5 mm, a hard object's contact patch on wood. Without
// it a curved object rocks or rolls on and on (seen: a banana still rocking at 0.3 rad/s after 4
// s).
constexpr double kRollingFrictionM = 0.0005;
// A hull of more than 1000 vertices (a scanned mesh's: the YCB banana's has 3244, which Bullet's
// support mapping scans at every query) is thinned for the body (not for its true surface): a
// vertex closer than 3 mm to a farther-out one kept before it is dropped. That cuts a surface of
// curvature radius R by at most spacing^2 / (8 R) (0.06 mm on a 2 cm banana) and keeps corners, the
// farthest points. Smaller hulls (primitives: a can's 192) are kept whole, facets and all.
constexpr int kThinAboveVertices = 1000;
constexpr double kHullSpacingM = 0.003;
// Collision margin: Bullet's default 0.04 m is the size of the objects (DESIGN.md trap). Hulls are
// shrunk by the margin (btConvexHullComputer), so the margin puts their surface back where it was
// (rounding edges and corners inwards by at most 0.73 margins, a cube's corner).
constexpr double kMarginM = 0.0005;
constexpr double kShrinkClamp =
    0.25;  // at most a quarter of a hull's inner radius (Bullet's demos)

// Dropping. "A few cm above the table" (issue 9): the lowest point 2-5 cm above the highest object
// or table under the new object's footprint (grown by kClearanceM).
constexpr double kMinDropM = 0.02, kMaxDropM = 0.05, kClearanceM = 0.01;
constexpr double kTiltedShare = 0.5,
                 kMaxTiltDeg = 90.0;  // half of the drops tilted up to 90 degrees
constexpr double kMeshShare =
    0.25;  // a quarter of the objects from the mesh folder, when it has any
constexpr int kPlacementTries = 1000;  // random x, y tried per drop for a start in view
constexpr int kDropsPerObject = 20;    // drops (each of a new object) before giving up

// At rest: every body slower than 5 mm/s and 0.05 rad/s (3 degrees/s) for 0.25 s on end (assumed;
// the check below is the real test). A drop not at rest after 4 s (assumed: a can rolling towards
// an edge, a body still rocking) is refused.
constexpr double kRestSpeedMS = 0.005, kRestSpinRadS = 0.05, kRestS = 0.25, kMaxSettleS = 4.0;
// Accepting a drop: bodies penetrate by at most 0.5 mm; contacts between objects (points closer
// than 0.5 mm) lie within 1 mm of both objects' meshes; simulated afresh from rest for 1 s, no
// object's centre of mass moves more than 0.5 mm nor the object turns more than 0.5 degrees (half
// of what the tests allow a settled scene re-simulated from its file).
constexpr double kMaxPenetrationM = 0.0005, kTouchM = 0.0005, kOnSurfaceM = 0.001;
constexpr double kCheckS = 1.0, kCheckMoveM = 0.0005, kCheckTurnDeg = 0.5;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btTransform ToBt(const core::Pose& X) {
  const Eigen::Matrix3d R = X.linear();
  return btTransform(
      btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
      ToBt(X.translation()));
}
core::Pose ToPose(const btTransform& T) {
  core::Pose X = core::Pose::Identity();
  const btMatrix3x3& m = T.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = m[r][c];
  X.translation() = ToEigen(T.getOrigin());
  return X;
}

// One object as a rigid body: in its principal frame B (origin at the centroid, axes along the
// principal moments), posed X_FB in the frame F its mesh was given in.
struct Body {
  core::Pose X_FB = core::Pose::Identity();
  double mass_kg = 0.0;
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal moments, kg m²
  Eigen::Matrix3Xd hull_B;                            // the convex hull's vertices
  std::shared_ptr<btConvexHullShape> shape;           // the hull shrunk by kMarginM, B frame
  std::shared_ptr<core::AabbTree> surface_B;          // the true mesh
};

Body MakeBody(const core::TriangleMesh& mesh_F, double mass_kg) {
  const core::MassProperties mp = core::ComputeMassProperties(mesh_F);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia_per_density *
                                                     (mass_kg / mp.volume));
  Eigen::Matrix3d R_FB = eig.eigenvectors();
  if (R_FB.determinant() < 0) R_FB.col(2) *= -1.0;
  Body b;
  b.X_FB.linear() = R_FB;
  b.X_FB.translation() = mp.centroid;
  b.mass_kg = mass_kg;
  b.inertia = eig.eigenvalues();
  const core::TriangleMesh mesh_B = mesh_F.Transformed(b.X_FB.inverse());
  const Eigen::Matrix3Xd& v = mesh_B.vertices;
  btConvexHullComputer hull;
  hull.compute(v.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(v.cols()), 0.0,
               0.0);
  b.hull_B.resize(3, hull.original_vertex_index.size());
  for (int i = 0; i < hull.original_vertex_index.size(); ++i)
    b.hull_B.col(i) = v.col(hull.original_vertex_index[i]);
  // The body's vertices: the hull's, thinned when there are many (farthest from the centroid
  // first).
  std::vector<Eigen::Vector3d> kept;
  std::vector<int> order(static_cast<std::size_t>(b.hull_B.cols()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const bool thin = b.hull_B.cols() > kThinAboveVertices;
  if (thin)
    std::stable_sort(order.begin(), order.end(),
                     [&](int i, int j) { return b.hull_B.col(i).norm() > b.hull_B.col(j).norm(); });
  for (int i : order)
    if (!thin || std::none_of(kept.begin(), kept.end(), [&](const Eigen::Vector3d& k) {
          return (k - b.hull_B.col(i)).norm() < kHullSpacingM;
        }))
      kept.push_back(b.hull_B.col(i));
  btConvexHullComputer shrunk;
  const double shrink = shrunk.compute(kept[0].data(), 3 * static_cast<int>(sizeof(double)),
                                       static_cast<int>(kept.size()), kMarginM, kShrinkClamp);
  b.shape = std::make_shared<btConvexHullShape>();
  for (int i = 0; i < shrunk.vertices.size(); ++i) b.shape->addPoint(shrunk.vertices[i], false);
  b.shape->recalcLocalAabb();
  b.shape->setMargin(shrink);
  b.surface_B = std::make_shared<core::AabbTree>(mesh_B);
  return b;
}

// A Bullet world of static boards and dynamic bodies, all at rest at first.
class World {
 public:
  World(const std::vector<core::Box>& boards, const std::vector<const Body*>& bodies,
        const std::vector<core::Pose>& X_WB)
      : dispatcher_(&config_), world_(&dispatcher_, &broadphase_, &solver_, &config_) {
    world_.setGravity(btVector3(0, 0, -kGravityMS2));
    world_.getSolverInfo().m_numIterations = kSolverIterations;
    for (const core::Box& b : boards) {
      auto shape = std::make_unique<btBoxShape>(ToBt(0.5 * b.size));
      shape->setMargin(kMarginM);  // a box keeps its outer size when the margin changes
      core::Pose X = core::Pose::Identity();
      X.linear() = b.rotation;
      X.translation() = b.center;
      Add(shape.get(), 0.0, btVector3(0, 0, 0), ToBt(X), kTableFriction, -1);
      board_shapes_.push_back(std::move(shape));
    }
    for (std::size_t i = 0; i < bodies.size(); ++i)
      dynamic_.push_back(Add(bodies[i]->shape.get(), bodies[i]->mass_kg, ToBt(bodies[i]->inertia),
                             ToBt(X_WB[i]), kObjectFriction, static_cast<int>(i)));
  }
  ~World() {
    for (auto it = bodies_.rbegin(); it != bodies_.rend(); ++it) world_.removeRigidBody(it->get());
  }
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void Step() { world_.stepSimulation(kStepS, 0); }
  bool Slow() const {
    return std::all_of(dynamic_.begin(), dynamic_.end(), [](const btRigidBody* b) {
      return b->getLinearVelocity().length() < kRestSpeedMS &&
             b->getAngularVelocity().length() < kRestSpinRadS;
    });
  }
  std::vector<core::Pose> Poses() const {
    std::vector<core::Pose> X;
    for (const btRigidBody* b : dynamic_) X.push_back(ToPose(b->getCenterOfMassTransform()));
    return X;
  }
  /// Calls f(i, j, p_WA, p_WB, distance) for every contact point; i, j are body indices (-1: a
  /// board).
  template <class F>
  void ForEachContact(F&& f) const {
    for (int m = 0; m < dispatcher_.getNumManifolds(); ++m) {
      const btPersistentManifold* pm = dispatcher_.getManifoldByIndexInternal(m);
      for (int k = 0; k < pm->getNumContacts(); ++k) {
        const btManifoldPoint& p = pm->getContactPoint(k);
        f(pm->getBody0()->getUserIndex(), pm->getBody1()->getUserIndex(),
          ToEigen(p.getPositionWorldOnA()), ToEigen(p.getPositionWorldOnB()), p.getDistance());
      }
    }
  }

 private:
  btRigidBody* Add(btCollisionShape* shape, double mass, const btVector3& inertia,
                   const btTransform& X, double friction, int index) {
    motion_states_.push_back(std::make_unique<btDefaultMotionState>(X));
    btRigidBody::btRigidBodyConstructionInfo info(mass, motion_states_.back().get(), shape,
                                                  inertia);
    info.m_friction = friction;
    info.m_restitution = 0.0;
    if (mass > 0) info.m_rollingFriction = info.m_spinningFriction = kRollingFrictionM;
    bodies_.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = bodies_.back().get();
    body->setUserIndex(index);
    // Rest is decided here, not by Bullet's sleeping.
    body->setActivationState(DISABLE_DEACTIVATION);
    world_.addRigidBody(body);
    return body;
  }

  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  btDiscreteDynamicsWorld world_;
  std::vector<std::unique_ptr<btBoxShape>> board_shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  std::vector<btRigidBody*> dynamic_;
};

// The largest move of any body between two sets of poses: centre of mass (metres), turn (degrees).
std::pair<double, double> LargestMove(const std::vector<core::Pose>& a,
                                      const std::vector<core::Pose>& b) {
  double move = 0.0, turn = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    move = std::max(move, (a[i].translation() - b[i].translation()).norm());
    turn = std::max(
        turn, Eigen::AngleAxisd(a[i].linear() * b[i].linear().transpose()).angle() * 180.0 / M_PI);
  }
  return {move, turn};
}

// Why a drop was refused (a few words), or "" when it is kept. On return, X_WB holds the settled
// poses.
std::string Drop(const std::vector<core::Box>& boards, const std::vector<const Body*>& bodies,
                 std::vector<core::Pose>& X_WB, const View& view) {
  {
    World world(boards, bodies, X_WB);
    double slow_s = 0.0, t = 0.0;
    for (; t < kMaxSettleS && slow_s < kRestS; t += kStepS) {
      world.Step();
      slow_s = world.Slow() ? slow_s + kStepS : 0.0;
    }
    if (slow_s < kRestS) return "not at rest in time";
    X_WB = world.Poses();
    std::string why;
    world.ForEachContact([&](int i, int j, const Eigen::Vector3d& p_WA, const Eigen::Vector3d& p_WB,
                             double d) {
      if (!why.empty()) return;
      if (d < -kMaxPenetrationM) why = "penetrating";
      if (i < 0 || j < 0 || d > kTouchM) return;
      const double off_a = bodies[i]->surface_B->ClosestPoint(X_WB[i].inverse() * p_WA).distance;
      const double off_b = bodies[j]->surface_B->ClosestPoint(X_WB[j].inverse() * p_WB).distance;
      if (std::max(off_a, off_b) > kOnSurfaceM) why = "resting on a hull off the surface";
    });
    if (!why.empty()) return why;
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Eigen::Matrix3Xd hull_W = X_WB[i] * bodies[i]->hull_B;
    for (Eigen::Index k = 0; k < hull_W.cols(); ++k) {
      const Eigen::Vector3d p = hull_W.col(k);
      if (std::abs(p.x()) > kTableLengthM / 2 - kTableMarginM ||
          std::abs(p.y()) > kTableDepthM / 2 - kTableMarginM || !view.Sees(p))
        return "off the table or out of view";
    }
  }
  World check(boards, bodies, X_WB);
  for (double t = 0; t < kCheckS; t += kStepS) check.Step();
  const auto [move, turn] = LargestMove(check.Poses(), X_WB);
  if (move > kCheckMoveM || turn > kCheckTurnDeg) return "moving when simulated again";
  return "";
}

// The object of a mesh file, named after the file.
ObjectSpec MeshObject(const fs::path& file, int index) {
  ObjectSpec o;
  o.name = file.stem().string() + "_" + std::to_string(index);
  o.shape = Shape::kMesh;
  o.file = file;
  return o;
}

std::vector<fs::path> MeshFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".obj")
      files.push_back(e.path().lexically_normal());
  std::sort(files.begin(), files.end());
  return files;
}

// The object compiled alone at the identity pose: its mesh in its own frame and its mass.
Result<std::pair<core::TriangleMesh, double>> ObjectFrameMesh(ObjectSpec o,
                                                              const std::string& source) {
  o.on_support = false;
  o.X_WO = core::Pose::Identity();
  SceneSpec alone;
  alone.source = source;
  alone.objects.push_back(std::move(o));
  auto scene = CompileScene(alone);
  if (!scene.ok()) return scene.status();
  return std::make_pair(std::move(scene.value().objects[0].mesh), scene.value().objects[0].mass_kg);
}

}  // namespace

fs::path DefaultMeshDir() { return fs::path(S2G_MESH_DIR).lexically_normal(); }

Status SettledTabletopOptions::Validate() const {
  if (objects < 1 || objects > kMaxSettledObjects)
    return Status::Fail("SettledTabletopOptions: objects must lie in 1.." +
                        std::to_string(kMaxSettledObjects) + ", got " + std::to_string(objects));
  if (!(min_range_m > 0) || !(max_range_m > min_range_m) || !std::isfinite(max_range_m))
    return Status::Fail("SettledTabletopOptions: need 0 < min_range_m < max_range_m, got " +
                        std::to_string(min_range_m) + " and " + std::to_string(max_range_m));
  return Status::Ok();
}

Result<SceneSpec> GenerateSettledTabletop(const SettledTabletopOptions& options,
                                          std::uint64_t seed) {
  if (Status s = options.Validate(); !s) return s;
  const std::string name = "settled-" + std::to_string(seed) +
                           (options.objects == SettledTabletopOptions{}.objects
                                ? ""
                                : "-n" + std::to_string(options.objects));
  const std::string source = std::string("generated/") + name;
  core::Rng rng(seed);
  SceneSpec spec;
  spec.name = name;
  spec.source = source;
  spec.support = Table();
  const View view = PlaceSensor(rng, options.min_range_m, options.max_range_m, spec.sensor);
  const std::vector<core::Box> boards = {CompileScene(spec).value().support.value()};
  const std::vector<fs::path> meshes = MeshFiles(options.mesh_dir);
  std::map<fs::path, Body> body_cache;  // a mesh file is read and its body made once

  std::vector<ObjectSpec> objects;
  std::vector<Body> bodies;  // of the objects, F = O (X_FB is X_OB)
  std::vector<core::Pose> X_WB;
  std::map<std::string, int> refused;  // drops refused, by why
  int drops = 0;
  const int max_drops = kDropsPerObject * options.objects;
  for (; static_cast<int>(objects.size()) < options.objects && drops < max_drops; ++drops) {
    const int index = static_cast<int>(objects.size());
    ObjectSpec o = !meshes.empty() && rng.Uniform() < kMeshShare
                       ? MeshObject(meshes[rng.UniformInt(meshes.size())], index)
                       : DrawObject(rng, index);
    Body body;
    if (auto hit = body_cache.find(o.file); o.shape == Shape::kMesh && hit != body_cache.end()) {
      body = hit->second;
    } else {
      auto m = ObjectFrameMesh(o, source);
      if (!m.ok()) return m.status();
      try {
        body = MakeBody(m.value().first, m.value().second);
      } catch (const core::Error& e) {  // an open or inside-out mesh has no mass properties
        return Status::Fail(source + ": object '" + o.name + "' (" +
                            (o.shape == Shape::kMesh ? o.file.string() : ShapeName(o.shape)) +
                            "): " + e.what());
      }
      if (o.shape == Shape::kMesh) body_cache.emplace(o.file, body);
    }

    // The drop: yaw, perhaps a tilt about a horizontal axis, then x, y with the object in view on
    // the table.
    const double yaw = rng.Uniform(0.0, 2 * M_PI);
    Eigen::Matrix3d R_WO = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (rng.Uniform() < kTiltedShare) {
      const double axis = rng.Uniform(0.0, 2 * M_PI),
                   tilt = rng.Uniform(0.0, kMaxTiltDeg) * M_PI / 180.0;
      R_WO = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0))
                 .toRotationMatrix() *
             R_WO;
    }
    core::Pose X_WB_new = core::Pose::Identity();
    X_WB_new.linear() = R_WO * body.X_FB.linear();
    const Eigen::Matrix3Xd hull_rot = X_WB_new.linear() * body.hull_B;  // about the centroid
    const Eigen::Vector3d lo = hull_rot.rowwise().minCoeff(), hi = hull_rot.rowwise().maxCoeff();
    bool placed = false;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      // y before x: the order GCC gave these draws as the constructor's arguments (generate.cc,
      // DrawLathe), kept so that each seed settles the scene it did.
      const double y = rng.Uniform(-kTableDepthM / 2, kTableDepthM / 2);
      const double x = rng.Uniform(-kTableLengthM / 2, kTableLengthM / 2);
      const Eigen::Vector2d xy(x, y);
      placed = true;
      for (Eigen::Index k = 0; k < hull_rot.cols() && placed; ++k) {
        const Eigen::Vector3d p(xy.x() + hull_rot(0, k), xy.y() + hull_rot(1, k),
                                kTableHeightM + hull_rot(2, k) - lo.z());
        placed = std::abs(p.x()) <= kTableLengthM / 2 - kTableMarginM &&
                 std::abs(p.y()) <= kTableDepthM / 2 - kTableMarginM && view.Sees(p);
      }
      if (placed) X_WB_new.translation() << xy, 0.0;
    }
    if (!placed) {
      ++refused["no start in view"];
      continue;
    }
    // Above the table and every object whose bounds overlap the new one's (grown by the clearance).
    double floor_z = kTableHeightM;
    const Eigen::Vector2d lo_xy =
        X_WB_new.translation().head<2>() + lo.head<2>() - Eigen::Vector2d::Constant(kClearanceM);
    const Eigen::Vector2d hi_xy =
        X_WB_new.translation().head<2>() + hi.head<2>() + Eigen::Vector2d::Constant(kClearanceM);
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const Eigen::Matrix3Xd h = X_WB[i] * bodies[i].hull_B;
      const Eigen::Vector3d l = h.rowwise().minCoeff(), u = h.rowwise().maxCoeff();
      if ((l.head<2>().array() <= hi_xy.array()).all() &&
          (u.head<2>().array() >= lo_xy.array()).all())
        floor_z = std::max(floor_z, u.z());
    }
    X_WB_new.translation().z() = floor_z + rng.Uniform(kMinDropM, kMaxDropM) - lo.z();

    std::vector<const Body*> all;
    for (const Body& b : bodies) all.push_back(&b);
    all.push_back(&body);
    std::vector<core::Pose> trial = X_WB;
    trial.push_back(X_WB_new);
    if (std::string why = Drop(boards, all, trial, view); !why.empty()) {
      ++refused[why];
      continue;
    }
    X_WB = std::move(trial);
    objects.push_back(std::move(o));
    bodies.push_back(std::move(body));
  }
  if (static_cast<int>(objects.size()) < options.objects) {
    std::string why;
    for (const auto& [what, count] : refused)
      why += (why.empty() ? "" : ", ") + std::to_string(count) + " " + what;
    return Status::Fail(source + ": only " + std::to_string(objects.size()) + " of " +
                        std::to_string(options.objects) + " objects settled in view in " +
                        std::to_string(drops) + " drops (refused: " + why + ")");
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    objects[i].on_support = false;
    objects[i].X_WO = X_WB[i] * bodies[i].X_FB.inverse();
    spec.objects.push_back(std::move(objects[i]));
  }
  return spec;
}

Result<SceneSpec> SettledSceneSpec(const std::string& name) {
  const std::string prefix = kSettledTabletopPrefix;
  if (name.rfind(prefix, 0) != 0)
    return Status::Fail(name + ": not a settled tabletop (expected " + prefix + "<seed>)");
  const std::string rest = name.substr(prefix.size());
  const std::size_t dash = rest.find("-n");
  const auto seed = ParseSeed(name, rest.substr(0, dash), prefix + "3");
  if (!seed.ok()) return seed.status();
  SettledTabletopOptions options;
  if (dash != std::string::npos) {
    const std::string n = rest.substr(dash + 2);
    const bool digits = !n.empty() && n.size() <= 2 && std::all_of(n.begin(), n.end(), [](char c) {
      return c >= '0' && c <= '9';
    });
    options.objects = digits ? std::stoi(n) : 0;
    if (options.objects < 1 || options.objects > kMaxSettledObjects)
      return Status::Fail(name + ": the object count 'n" + n + "' is not n1..n" +
                          std::to_string(kMaxSettledObjects) + " (e.g. " + prefix + "3-n6)");
  }
  return GenerateSettledTabletop(options, seed.value());
}

std::vector<core::Pose> SimulateScene(const Scene& scene, double duration_s) {
  if (!(duration_s >= 0) || !std::isfinite(duration_s))
    throw core::Error("SimulateScene: duration_s must be a finite time >= 0, got " +
                      std::to_string(duration_s));
  std::vector<core::Box> boards = scene.shelves;
  if (scene.support) boards.insert(boards.begin(), *scene.support);
  std::vector<Body> bodies;
  std::vector<core::Pose> X_WB;
  for (const SceneObject& o : scene.objects) {
    if (o.shape == Shape::kTerrain)
      throw core::Error("SimulateScene: '" + o.name + "' is a terrain, not a rigid body");
    // In the object's frame, as GenerateSettledTabletop makes it: the same hull and principal axes.
    bodies.push_back(MakeBody(o.mesh.Transformed(o.X_WO.inverse()), o.mass_kg));
    X_WB.push_back(o.X_WO * bodies.back().X_FB);
  }
  std::vector<const Body*> all;
  for (const Body& b : bodies) all.push_back(&b);
  World world(boards, all, X_WB);
  for (double t = 0; t < duration_s; t += kStepS) world.Step();
  const std::vector<core::Pose> after = world.Poses();
  std::vector<core::Pose> X_WO;
  for (std::size_t i = 0; i < bodies.size(); ++i)
    X_WO.push_back(after[i] * bodies[i].X_FB.inverse());
  return X_WO;
}

}  // namespace s2g::scenes
