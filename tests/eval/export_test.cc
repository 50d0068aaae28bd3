// World export (issue 7): world.obj/stl/urdf/sdf and scene.yaml beside world.json; an exported world
// loads back as a scan2grasp scene whose meshes match the world's, check_urdf accepts the URDF and
// SDFormat's parser the SDF.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/eval/mesh_metrics.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/modeling/export.h"
#include "s2g/modeling/world_model.h"
#include "s2g/scenes/scene.h"
#include "kinect_scan.h"
#include "sandia_scan.h"
#include "s2g/eval/supervisor.h"
#include "s2g/modeling/supervised.h"
#include "temp_dir.h"
#ifdef S2G_HAVE_SDFORMAT
#include <sdf/sdf.hh>
#endif

namespace s2g::modeling {
namespace {

TEST(eval_ExportRpy, RoundTripsEveryRotationIncludingTheGimbalLock) {
  std::vector<Eigen::Matrix3d> rotations = {Eigen::Matrix3d::Identity()};
  for (int axis = 0; axis < 3; ++axis)  // half turns, where roll or yaw sits at +-pi
    rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(axis)).toRotationMatrix());
  for (double pitch : {M_PI / 2, -M_PI / 2, M_PI / 2 - 1e-10, -M_PI / 2 + 1e-7})  // at and next to the lock
    rotations.push_back(RotationFromRpy({0.4, pitch, -2.5}));
  core::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
  // Drawn z first (GCC's order as arguments, unspecified in C++): the same data under clang.
    const double z = rng.Normal(), y = rng.Normal(), x = rng.Normal();
    const Eigen::Vector3d axis(x, y, z);
    rotations.push_back(Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), axis.normalized()).toRotationMatrix());
  }
  double worst = 0.0;
  for (const Eigen::Matrix3d& R : rotations) {
    const Eigen::Vector3d rpy = RpyFromRotation(R);
    EXPECT_LE(std::abs(rpy.y()), M_PI / 2);
    EXPECT_LE(rpy.cwiseAbs().maxCoeff(), M_PI);
    worst = std::max(worst, (RotationFromRpy(rpy) - R).cwiseAbs().maxCoeff());
  }
  std::printf("worst entry error of R -> rpy -> R over %zu rotations: %.3g\n", rotations.size(), worst);
  EXPECT_LT(worst, 1e-14);
  // At the lock, yaw is 0 and roll carries the rotation.
  Eigen::Matrix3d lock;
  lock << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // Ry(pi/2), entries exact
  EXPECT_EQ(RpyFromRotation(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() * lock).z(), 0.0);
  Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
  mirror(2, 2) = -1;
  EXPECT_THROW(RpyFromRotation(mirror), core::Error);
  EXPECT_THROW(RpyFromRotation(2.0 * Eigen::Matrix3d::Identity()), core::Error);
}

TEST(eval_ExportSlab, IsTheMinimumAreaRectangleOfARotatedPolygon) {
  // A 1.0 x 0.6 rectangle turned 20 deg about z at height 0.75, with a point on one edge; its
  // axis-aligned bounds (1.145 x 0.906) would be the wrong answer.
  BoundedPlane bp{{Eigen::Vector3d::UnitZ(), -0.75}, {}};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-0.5, -0.3), Eigen::Vector2d(0.5, -0.3), Eigen::Vector2d(0.5, 0.0),
                                  Eigen::Vector2d(0.5, 0.3), Eigen::Vector2d(-0.5, 0.3)})
    bp.boundary.push_back(R * Eigen::Vector3d(c.x() + 0.1, c.y(), 0.75));
  const core::Box b = PlaneSlab(bp).value();
  const Eigen::Vector3d sorted(std::max(b.size.x(), b.size.y()), std::min(b.size.x(), b.size.y()), b.size.z());
  EXPECT_NEAR((sorted - Eigen::Vector3d(1.0, 0.6, kPlaneSlabThicknessM)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((b.center - (R * Eigen::Vector3d(0.1, 0, 0.75) - Eigen::Vector3d(0, 0, 0.005))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((b.rotation.col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.rotation.determinant(), 1.0, 1e-12);
  bp.boundary.resize(2);
  EXPECT_FALSE(PlaneSlab(bp).ok());
}

// A world of every parameter type, posed off every axis: a box turned about a skew axis, a box at the
// gimbal lock (pitch 90 deg), a tilted cylinder, a tilted rectangular plane, a sphere, a surface of
// revolution and a freeform mesh (a bowl), on a support turned 20 deg.
WorldModel EveryTypeWorld() {
  WorldModel w;
  SupportPlane sp;
  sp.plane.plane = {Eigen::Vector3d::UnitZ(), -0.75};
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-0.6, -0.4), Eigen::Vector2d(0.6, -0.4), Eigen::Vector2d(0.6, 0.4),
                                  Eigen::Vector2d(-0.6, 0.4)})
    sp.plane.boundary.push_back(Rz * Eigen::Vector3d(c.x(), c.y(), 0.75));
  w.support_planes.push_back(sp);
  auto add = [&](ObjectParams params, core::TriangleMesh mesh) {
    ModeledObject o;
    o.label = static_cast<std::uint32_t>(core::kFirstObjectLabel + w.objects.size());
    o.params = std::move(params);
    o.mesh = std::move(mesh);
    o.completion = "primitive";
    w.objects.push_back(std::move(o));
  };
  core::Box box;
  box.center = {0.1, -0.05, 0.9};
  box.size = {0.2, 0.1, 0.15};
  box.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  add(box, core::MakeBoxMesh(box));
  core::Box locked = box;
  locked.center = {0.3, 0.2, 0.85};
  locked.rotation = RotationFromRpy({0.3, M_PI / 2, -0.2});
  add(locked, core::MakeBoxMesh(locked));
  core::Cylinder cyl;
  cyl.center = {-0.2, 0.1, 0.85};
  cyl.axis = Eigen::Vector3d(0.3, -0.4, 0.85).normalized();
  cyl.radius = 0.033;
  cyl.height = 0.12;
  add(cyl, core::MakeCylinderMesh(cyl, 96));
  BoundedPlane board;
  board.plane.normal = Eigen::Vector3d(0, -std::sin(0.5), std::cos(0.5));
  const Eigen::Vector3d origin(0.0, 0.3, 1.0), u = Eigen::Vector3d::UnitX(), v = board.plane.normal.cross(u);
  board.plane.d = -board.plane.normal.dot(origin);
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-0.15, -0.1), Eigen::Vector2d(0.15, -0.1), Eigen::Vector2d(0.15, 0.1),
                                  Eigen::Vector2d(-0.15, 0.1)})
    board.boundary.push_back(origin + c.x() * u + c.y() * v);
  add(board, PlaneMesh(board));
  const core::Sphere ball{{-0.3, -0.2, 0.8}, 0.04};
  add(ball, core::MakeSphereMesh(ball, 64, 32));
  core::Rotational vase;
  vase.base = {0.25, -0.25, 0.75};
  vase.axis = Eigen::Vector3d(0.1, 0.0, 1.0).normalized();
  vase.profile = {{0.0, 0.0}, {0.04, 0.0}, {0.05, 0.06}, {0.03, 0.12}, {0.0, 0.12}};
  add(vase, core::MakeRotationalMesh(vase, 0.0, 64));
  core::Rotational bowl;
  bowl.base = {-0.1, -0.3, 0.75};
  bowl.profile = {{0.0, 0.0}, {0.05, 0.0}, {0.075, 0.06}};
  add(Freeform{}, core::MakeRotationalMesh(bowl, 0.004, 64));
  return w;
}

core::PointCloud SomeSegments() {
  core::PointCloud c = core::PointCloud::Unorganized(3);
  c.xyz << 0, 0.1, 0.2, 0, 0, 0, 0.75, 0.75, 0.75;
  c.label = {1, 1, 1};
  c.X_WS = core::LookAt({0.0, -0.9, 1.35}, {0.0, 0.0, 0.8}, Eigen::Vector3d::UnitZ());
  return c;
}

std::string LinkName(const ModeledObject& o) { return o.type() + "_" + std::to_string(o.label); }

// The faces of a compiled slab facing along n: the plane's rectangle.
core::TriangleMesh FacesAlong(const core::TriangleMesh& m, const Eigen::Vector3d& n) {
  core::TriangleMesh out;
  out.vertices = m.vertices;
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    const Eigen::Vector3d a = m.vertices.col(m.faces(0, f)), b = m.vertices.col(m.faces(1, f)), c = m.vertices.col(m.faces(2, f));
    if ((b - a).cross(c - a).normalized().dot(n) > 0.999) keep.push_back(static_cast<int>(f));
  }
  out.faces.resize(3, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) out.faces.col(static_cast<Eigen::Index>(i)) = m.faces.col(keep[i]);
  return out;
}

eval::MeshDistances Distances(const core::TriangleMesh& model, const core::TriangleMesh& gt) {
  eval::MeshDistanceOptions o;
  o.samples = 5000;
  const eval::MeshDistances d = eval::CompareMeshes(model, gt, o);
  EXPECT_TRUE(d.status.ok()) << d.status.message();
  return d;
}

// Hausdorff distance (metres) between each world object (and each support plane's polygon) and the
// scene object of the same name compiled from the exported scene.yaml. Bounded planes are compared
// with the top face of their slab, in both directions when `planes_both_ways` (rectangular planes),
// otherwise from the polygon to the face only (the slab is the polygon's bounding rectangle).
std::map<std::string, double> RoundTrip(const WorldModel& w, const std::filesystem::path& dir, bool planes_both_ways) {
  auto spec = scenes::LoadSceneSpec((dir / "scene.yaml").string());
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  auto scene = scenes::CompileScene(spec.value());
  EXPECT_TRUE(scene.ok()) << scene.status().message();
  std::map<std::string, const scenes::SceneObject*> by_name;
  for (const auto& o : scene.value().objects) by_name[o.name] = &o;
  EXPECT_EQ(by_name.size(), w.support_planes.size() + w.objects.size());
  std::map<std::string, double> out;
  auto plane = [&](const std::string& name, const BoundedPlane& bp) {
    const scenes::SceneObject* so = by_name.at(name);
    const core::TriangleMesh top = FacesAlong(so->mesh, bp.plane.normal);
    EXPECT_EQ(top.num_faces(), 2u) << name;
    const eval::MeshDistances d = Distances(PlaneMesh(bp), top);
    out[name] = planes_both_ways ? d.hausdorff_m : d.model_to_gt_mean_m;
    if (!planes_both_ways) {  // the polygon's farthest sample from the face, not the mean
      const core::AabbTree tree(top);
      core::Rng rng(0);
      const Eigen::Matrix3Xd s = core::SampleSurface(PlaneMesh(bp), 5000, rng);
      double worst = 0.0;
      for (Eigen::Index i = 0; i < s.cols(); ++i) worst = std::max(worst, tree.ClosestPoint(s.col(i)).distance);
      out[name] = worst;
    }
  };
  for (std::size_t i = 0; i < w.support_planes.size(); ++i) plane("support_" + std::to_string(i), w.support_planes[i].plane);
  for (const ModeledObject& o : w.objects) {
    if (const auto* bp = std::get_if<BoundedPlane>(&o.params)) {
      plane(LinkName(o), *bp);
    } else {
      out[LinkName(o)] = Distances(o.mesh, by_name.at(LinkName(o))->mesh).hausdorff_m;
    }
  }
  for (const auto& [name, d] : out) std::printf("  %-14s round trip %.3g mm\n", name.c_str(), d * 1e3);
  return out;
}

TEST(eval_Export, EveryTypeRoundTripsThroughSceneYamlWithin5Micrometres) {
  testing::TempDir tmp("export");
  const WorldModel w = EveryTypeWorld();
  ASSERT_TRUE(WriteWorldModel(tmp / "model", w, SomeSegments()).ok());
  for (const char* f : {"world.obj", "world.stl", "world.urdf", "world.sdf", "scene.yaml", "objects/7.stl", "objects/8.stl"})
    EXPECT_TRUE(std::filesystem::exists(tmp / "model" / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(tmp / "model" / "objects/2.stl"));  // a native box
  const std::map<std::string, double> d = RoundTrip(w, tmp / "model", true);
  // Measured (m): the boxes and the plane 0.9e-11-3.9e-10 (%.9g numbers), the surface of revolution
  // and the bowl 1.6e-8-2.7e-8 (their float PLY meshes), sphere and support 1e-16 (same tessellation),
  // the cylinder 4.2e-6 (its 96 sides turned against the world's about the axis).
  for (const auto& [name, m] : d) EXPECT_LT(m, name.rfind("cylinder", 0) == 0 ? 6e-6 : 1e-7) << name;
  // The scene's sensor is the scan's viewpoint.
  const auto spec = scenes::LoadSceneSpec((tmp / "model" / "scene.yaml").string()).value();
  EXPECT_NEAR((spec.sensor.position - Eigen::Vector3d(0.0, -0.9, 1.35)).norm(), 0.0, 1e-8);
  const Eigen::Vector3d view = (spec.sensor.look_at - spec.sensor.position).normalized();
  EXPECT_NEAR((view - Eigen::Vector3d(0.0, 0.9, -0.55).normalized()).norm(), 0.0, 1e-8);
  // world.obj and world.stl hold the scene mesh; the OBJ one group per link.
  const core::TriangleMesh scene_mesh = w.SceneMesh();
  for (const char* f : {"world.obj", "world.stl"}) {
    const auto m = core::ReadMesh(tmp / "model" / f);
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(m.value().num_faces(), scene_mesh.num_faces()) << f;
  }
  const std::string obj = testing::Slurp(tmp / "model" / "world.obj");
  for (const auto& [name, m] : d) EXPECT_NE(obj.find("\no " + name + "\ng " + name + "\n"), std::string::npos) << name;
}

TEST(eval_Export, SameModelSameBytes) {
  testing::TempDir tmp("export_bytes");
  const WorldModel w = EveryTypeWorld();
  std::filesystem::create_directories(tmp / "a");
  std::filesystem::create_directories(tmp / "b");
  ASSERT_TRUE(WriteWorldModel(tmp / "a" / "model", w, SomeSegments()).ok());
  ASSERT_TRUE(WriteWorldModel(tmp / "b" / "model/", w, SomeSegments()).ok());  // the folder "model" too
  for (const char* f : {"world.obj", "world.stl", "world.urdf", "world.sdf", "scene.yaml", "objects/8.stl"})
    EXPECT_EQ(testing::Slurp(tmp / "a" / "model" / f), testing::Slurp(tmp / "b" / "model" / f)) << f;
}

// Runs a command, returning its exit status and standard output (and error).
std::pair<int, std::string> Run(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// check_urdf (liburdfdom-tools, installed by scripts/install-deps.sh) on a written model: it parses,
// has one root and lists every link.
void ExpectCheckUrdfAccepts(const std::filesystem::path& urdf, const std::vector<std::string>& links) {
  const std::string check_urdf = S2G_CHECK_URDF;
  ASSERT_TRUE(std::filesystem::exists(check_urdf))
      << "check_urdf not found (" << check_urdf << "): run scripts/install-deps.sh and re-run cmake";
  const auto [rc, out] = Run(check_urdf + " '" + urdf.string() + "'");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("robot name is: world"), std::string::npos) << out;
  EXPECT_NE(out.find("root Link: base has " + std::to_string(links.size()) + " child(ren)"), std::string::npos) << out;
  for (const std::string& l : links) EXPECT_NE(out.find(":  " + l + "\n"), std::string::npos) << l << "\n" << out;
}

std::vector<std::string> LinkNames(const WorldModel& w) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < w.support_planes.size(); ++i) names.push_back("support_" + std::to_string(i));
  for (const ModeledObject& o : w.objects) names.push_back(LinkName(o));
  return names;
}

TEST(eval_Export, CheckUrdfAcceptsTheUrdf) {
  testing::TempDir tmp("export_urdf");
  const WorldModel w = EveryTypeWorld();
  ASSERT_TRUE(WriteWorldModel(tmp / "model", w, SomeSegments()).ok());
  ExpectCheckUrdfAccepts(tmp / "model" / "world.urdf", LinkNames(w));
  const std::string urdf = testing::Slurp(tmp / "model" / "world.urdf");
  EXPECT_NE(urdf.find("<mesh filename=\"objects/8.stl\"/>"), std::string::npos);
  EXPECT_NE(urdf.find("<cylinder radius=\"0.033\" length=\"0.12\"/>"), std::string::npos);
  EXPECT_NE(urdf.find("<sphere radius=\"0.04\"/>"), std::string::npos);
}

TEST(eval_Export, SdformatLoadsTheSdfWithThePosesOfTheModel) {
#ifndef S2G_HAVE_SDFORMAT
  FAIL() << "SDFormat (libsdformat-dev) was not found by cmake: run scripts/install-deps.sh and re-run cmake";
#else
  testing::TempDir tmp("export_sdf");
  const WorldModel w = EveryTypeWorld();
  ASSERT_TRUE(WriteWorldModel(tmp / "model", w, SomeSegments()).ok());
  sdf::Root root;
  const sdf::Errors errors = root.Load((tmp / "model" / "world.sdf").string());
  for (const auto& e : errors) ADD_FAILURE() << "sdformat: " << e.Message();
  ASSERT_EQ(root.WorldCount(), 1u);
  const sdf::Model* model = root.WorldByIndex(0)->ModelByIndex(0);
  ASSERT_NE(model, nullptr);
  EXPECT_TRUE(model->Static());
  EXPECT_EQ(model->LinkCount(), w.support_planes.size() + w.objects.size());
  auto pose = [](const sdf::Link* l) {
    const auto& p = l->RawPose();
    core::Pose X = core::Pose::Identity();
    X.translation() = Eigen::Vector3d(p.Pos().X(), p.Pos().Y(), p.Pos().Z());
    X.linear() = Eigen::Quaterniond(p.Rot().W(), p.Rot().X(), p.Rot().Y(), p.Rot().Z()).toRotationMatrix();
    return X;
  };
  double worst_box = 0.0, worst_cylinder = 0.0;
  for (const ModeledObject& o : w.objects) {
    const sdf::Link* l = model->LinkByName(LinkName(o));
    ASSERT_NE(l, nullptr) << LinkName(o);
    const sdf::Geometry* g = l->VisualByIndex(0)->Geom();
    if (const auto* b = std::get_if<core::Box>(&o.params)) {
      ASSERT_EQ(g->Type(), sdf::GeometryType::BOX);
      const core::Pose X = pose(l);
      const auto& s = g->BoxShape()->Size();
      worst_box = std::max({worst_box, (X.translation() - b->center).norm(), (X.linear() - b->rotation).cwiseAbs().maxCoeff(),
                            (Eigen::Vector3d(s.X(), s.Y(), s.Z()) - b->size).cwiseAbs().maxCoeff()});
    } else if (const auto* c = std::get_if<core::Cylinder>(&o.params)) {
      ASSERT_EQ(g->Type(), sdf::GeometryType::CYLINDER);
      const core::Pose X = pose(l);
      worst_cylinder = std::max({worst_cylinder, (X.translation() - c->center).norm(), 1.0 - X.linear().col(2).dot(c->axis),
                                 std::abs(g->CylinderShape()->Radius() - c->radius),
                                 std::abs(g->CylinderShape()->Length() - c->height)});
    } else if (std::holds_alternative<core::Sphere>(o.params)) {
      EXPECT_EQ(g->Type(), sdf::GeometryType::SPHERE);
    } else if (std::holds_alternative<BoundedPlane>(o.params)) {
      EXPECT_EQ(g->Type(), sdf::GeometryType::BOX);
    } else {
      ASSERT_EQ(g->Type(), sdf::GeometryType::MESH);
      EXPECT_EQ(g->MeshShape()->Uri(), "objects/" + std::to_string(o.label) + ".stl");
    }
  }
  std::printf("SDF vs model: boxes %.3g, cylinder %.3g (largest of position m, rotation entry, size m)\n", worst_box,
              worst_cylinder);
  EXPECT_LT(worst_box, 1e-8);  // %.9g
  EXPECT_LT(worst_cylinder, 1e-8);
#endif
}

// The autonomous model of a simulated scan (tabletop/box_can, seed 1): check_urdf accepts it and its
// scene.yaml loads back with each box and cylinder within a few hundredths of a millimetre of the
// model. The support plane's polygon (the table's seen part, not a rectangle) lies in its slab's top
// face: compared one way, polygon to face.
TEST(eval_Export, ModeledBoxCanRoundTripsWithin45Micrometres) {
  const scenes::Scene scene = testing::BuiltInScene("tabletop/box_can");
  const core::PointCloud cloud = testing::KinectScan(scene, 1);
  AutonomousOptions mo;
  mo.seed = 1;
  const ModelingResult r = ModelScan(cloud, mo);
  ASSERT_EQ(r.world.objects.size(), 2u);
  testing::TempDir tmp("export_box_can");
  ASSERT_TRUE(WriteWorldModel(tmp / "model", r.world, r.segments).ok());
  ExpectCheckUrdfAccepts(tmp / "model" / "world.urdf", LinkNames(r.world));
  const std::map<std::string, double> d = RoundTrip(r.world, tmp / "model", false);
  EXPECT_EQ(d.size(), 3u);
  // Measured (m): box 7e-10, the support's polygon 5e-10 from its face, cylinder 3.5e-5 (64 sides in the
  // model, 96 in the scene: r (1 - cos(pi / 64)) = 4e-5 at most).
  for (const auto& [name, m] : d) EXPECT_LT(m, name.rfind("cylinder", 0) == 0 ? 4.5e-5 : 1e-7) << name;
}

// A supervised model (the simulated supervisor's seeds on industrial/corner_pipes, the Sandia scanner
// from two views): check_urdf accepts it, and its scene.yaml loads back with each pipe on the model
// (their tops, seen in part, leave uneven height boundaries: exported as their meshes) and each
// bounded plane (cut at the room's corner: no rectangle) in its slab's top face.
TEST(eval_Export, SupervisedCornerPipesRoundTrips) {
  const scenes::Scene scene = testing::BuiltInScene("industrial/corner_pipes");
  const core::PointCloud cloud = testing::SandiaScan(scene, 1);
  const auto sup = eval::Supervise(scene, cloud, {});
  ASSERT_TRUE(sup.ok()) << sup.status().message();
  const SupervisedResult r = ModelSupervised(cloud, sup.value().seeds, {});
  ASSERT_EQ(r.world.objects.size(), 5u);
  core::PointCloud segments = cloud;
  segments.label = r.segment;
  testing::TempDir tmp("export_supervised");
  ASSERT_TRUE(WriteWorldModel(tmp / "model", r.world, segments).ok());
  ExpectCheckUrdfAccepts(tmp / "model" / "world.urdf", LinkNames(r.world));
  const std::map<std::string, double> d = RoundTrip(r.world, tmp / "model", false);
  EXPECT_EQ(d.size(), 5u);
  // Measured (m): pipes 4.9e-8 and 5.9e-8, planes 9e-12 to 9.4e-10.
  for (const auto& [name, m] : d) EXPECT_LT(m, 1e-7) << name;
}

}  // namespace
}  // namespace s2g::modeling
