// Compiled scenes: objects stand on the support, poses and primitives are placed as the file says,
// labels follow file order, masses default to the density, and every built-in scene compiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "s2g/core/mesh.h"
#include "s2g/scenes/scene.h"
#include "scene_test_util.h"

namespace s2g::scenes {
namespace {
namespace fs = std::filesystem;
using testing::DesignExampleYaml;
using testing::DrillObj;
using testing::kDrillVolume;
using testing::Spit;
using testing::TempDir;

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}

Scene Compile(const std::string& yaml, const fs::path& base = ".") {
  auto spec = ParseSceneSpec(yaml, "test.yaml", base);
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  if (!spec.ok()) return Scene{};
  auto scene = CompileScene(spec.value());
  EXPECT_TRUE(scene.ok()) << scene.status().message();
  return scene.ok() ? scene.value() : Scene{};
}

const core::Box& BoxOf(const SceneObject& o) { return std::get<core::Box>(o.primitive); }
const core::Cylinder& CylinderOf(const SceneObject& o) { return std::get<core::Cylinder>(o.primitive); }

class scenes_Compile : public ::testing::Test {
 protected:
  void SetUp() override {
    Spit(dir_ / "drill.obj", DrillObj());
    Spit(dir_ / "box_can.yaml", DesignExampleYaml());
    auto spec = LoadSceneSpec((dir_ / "box_can.yaml").string());
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    auto scene = CompileScene(spec.value());
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    scene_ = scene.value();
  }
  TempDir dir_{"compile"};
  Scene scene_;
};

TEST_F(scenes_Compile, SupportTopIsAtHeight) {
  ASSERT_TRUE(scene_.support.has_value());
  const core::Box& top = *scene_.support;
  EXPECT_NEAR(top.center.z() + 0.5 * top.size.z(), 0.75, 1e-15);
  EXPECT_EQ(top.size, Eigen::Vector3d(1.2, 0.8, 0.05));
  EXPECT_NEAR(top.center.x(), 0.0, 1e-15);
  const auto bounds = scene_.SupportMesh().Bounds();
  EXPECT_NEAR(bounds.max().z(), 0.75, 1e-15);
  EXPECT_NEAR(bounds.min().z(), 0.70, 1e-15);
  EXPECT_NEAR(bounds.sizes().x(), 1.2, 1e-15);
  EXPECT_TRUE(scene_.SupportMesh().IsWatertight());
  ASSERT_TRUE(scene_.support_plane.has_value());
  EXPECT_EQ(scene_.support_plane->normal, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(scene_.support_plane->SignedDistance(Eigen::Vector3d(0.3, 0.2, 0.75)), 0.0, 1e-15);
  EXPECT_NEAR(scene_.support_plane->SignedDistance(Eigen::Vector3d(0.3, 0.2, 1.0)), 0.25, 1e-15);
}

TEST_F(scenes_Compile, LabelsFollowFileOrder) {
  ASSERT_EQ(scene_.objects.size(), 5u);
  const char* names[] = {"can", "box", "bowl", "drill", "pipe"};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(scene_.objects[i].name, names[i]);
    EXPECT_EQ(scene_.objects[i].label, core::kFirstObjectLabel + i);
    const SceneObject* o = scene_.FindObject(static_cast<std::uint32_t>(2 + i));
    ASSERT_NE(o, nullptr);
    EXPECT_EQ(o->name, names[i]);
  }
  EXPECT_EQ(scene_.FindObject(core::kLabelSupport), nullptr);
  EXPECT_EQ(scene_.FindObject(7), nullptr);
  EXPECT_EQ(scene_.name, "box_can");
  EXPECT_EQ(scene_.sensor.model, "kinect_v1");
}

TEST_F(scenes_Compile, ObjectsOnTheSupportStandOnIt) {
  for (const auto& o : scene_.objects) {
    if (o.name == "pipe") continue;
    SCOPED_TRACE(o.name);
    EXPECT_NEAR(o.mesh.Bounds().min().z(), 0.75, 1e-9);
    EXPECT_TRUE(o.mesh.IsWatertight());
    EXPECT_GT(o.mesh.Volume(), 0.0);
  }
  // (x, y) is the object's origin: the axis of the can and the bowl, the centre of the box.
  const auto& can = CylinderOf(scene_.objects[0]);
  EXPECT_TRUE(can.center.isApprox(Eigen::Vector3d(0.05, -0.10, 0.75 + 0.06), 1e-12)) << can.center.transpose();
  EXPECT_TRUE(can.axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  EXPECT_EQ(can.radius, 0.033);
  EXPECT_EQ(can.height, 0.12);
  const auto& box = BoxOf(scene_.objects[1]);
  EXPECT_TRUE(box.center.isApprox(Eigen::Vector3d(-0.10, 0.05, 0.75 + 0.075), 1e-12)) << box.center.transpose();
  const auto& bowl = std::get<core::Rotational>(scene_.objects[2].primitive);
  EXPECT_TRUE(bowl.base.isApprox(Eigen::Vector3d(0.2, 0.1, 0.75), 1e-12)) << bowl.base.transpose();
  EXPECT_EQ(scene_.objects[2].thickness, 0.004);
  EXPECT_EQ(bowl.profile.size(), 3u);
}

TEST_F(scenes_Compile, YawRotatesTheBox) {
  const SceneObject& o = scene_.objects[1];
  const core::Box& b = BoxOf(o);
  EXPECT_LT((b.rotation - Rz(30 * kDeg)).cwiseAbs().maxCoeff(), 1e-12) << b.rotation;
  EXPECT_EQ(b.size, Eigen::Vector3d(0.20, 0.10, 0.15));
  EXPECT_LT((o.X_WO.linear() - Rz(30 * kDeg)).cwiseAbs().maxCoeff(), 1e-12);
  // The mesh is the primitive's box: every vertex at +-half a size along the rotated axes.
  EXPECT_LT((o.mesh.vertices - core::MakeBoxMesh(b).vertices).cwiseAbs().maxCoeff(), 1e-12);
  // Its world extent in x: 0.2 cos 30 + 0.1 sin 30.
  EXPECT_NEAR(o.mesh.Bounds().sizes().x(), 0.2 * std::cos(30 * kDeg) + 0.1 * std::sin(30 * kDeg), 1e-12);
}

TEST_F(scenes_Compile, MeshObjectFromARelativeFileIsLiftedAndYawed) {
  const SceneObject& d = scene_.objects[3];
  EXPECT_EQ(d.shape, Shape::kMesh);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(d.primitive));
  EXPECT_TRUE(d.mesh.IsWatertight());
  EXPECT_NEAR(d.mesh.Volume(), kDrillVolume, 1e-15);
  // The OBJ box spans x +-0.05, y +-0.03, z 0.02..0.22; yawed 90 degrees and lifted by 0.73.
  const auto b = d.mesh.Bounds();
  EXPECT_TRUE(b.min().isApprox(Eigen::Vector3d(-0.2 - 0.03, -0.1 - 0.05, 0.75), 1e-12)) << b.min().transpose();
  EXPECT_TRUE(b.max().isApprox(Eigen::Vector3d(-0.2 + 0.03, -0.1 + 0.05, 0.95), 1e-12)) << b.max().transpose();
  EXPECT_TRUE(d.X_WO.translation().isApprox(Eigen::Vector3d(-0.2, -0.1, 0.73), 1e-12));
  EXPECT_NEAR(d.mass_kg, kDrillVolume * kDefaultDensityKgM3, 1e-12);
}

TEST_F(scenes_Compile, FreePoseCylinderCentreIsTheAxisMidpoint) {
  const SceneObject& pipe = scene_.objects[4];
  const auto& c = CylinderOf(pipe);
  EXPECT_TRUE(c.center.isApprox(Eigen::Vector3d(1, 2, 0.75), 1e-12)) << c.center.transpose();
  EXPECT_TRUE(c.axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  const auto b = pipe.mesh.Bounds();
  EXPECT_NEAR(b.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(b.max().z(), 1.5, 1e-12);
  EXPECT_NEAR(b.max().x(), 1.1, 1e-12);
}

TEST_F(scenes_Compile, LatheMeshesAreWatertightShells) {
  const SceneObject& bowl = scene_.objects[2];
  EXPECT_TRUE(bowl.mesh.IsWatertight());
  const core::AabbTree tree(bowl.mesh);
  const Eigen::Vector3d base(0.2, 0.1, 0.75);
  EXPECT_FALSE(tree.Contains(base + Eigen::Vector3d(0.003, 0.002, 0.03)));  // the open cavity
  EXPECT_TRUE(tree.Contains(base + Eigen::Vector3d(0.003, 0.002, 0.002)));  // the bottom, 4 mm thick
  // A thin shell: far less volume than the solid of the same profile.
  core::Rotational solid;
  solid.profile = {{0.0, 0.0}, {0.05, 0.0}, {0.075, 0.06}};
  EXPECT_LT(bowl.mesh.Volume(), 0.3 * core::MakeRotationalMesh(solid, 0.0, 96).Volume());
}

TEST(scenes_CompileTubes, LatheTubesAreClosedPartsBesideTheBody) {
  const Scene scene = Compile(
      "name: t\nsupport: {size: [1, 1, 0.05], height: 0.7}\nobjects:\n"
      "  - {name: mug, shape: lathe, profile: [[0.0, 0.0], [0.04, 0.0], [0.04, 0.1]], position: [0.1, 0.2], yaw_deg: 90,\n"
      "     tubes: [{path: [[-0.035, 0.08], [-0.07, 0.08], [-0.07, 0.02], [-0.035, 0.02]], radius: 0.006},\n"
      "             {path: [[0.03, 0.0, 0.05], [0.06, 0.01, 0.06]], radius: [0.01, 0.005]}]}\n");
  const SceneObject& mug = scene.objects[0];
  // Body: 96 segments, a fan at the bottom and the top and two triangles a segment up the side; then
  // 2 x 24 faces per tube path point.
  const std::size_t body = 96 + 2 * 96 + 96, handle = 2 * 24 * 4, spout = 2 * 24 * 2;
  ASSERT_EQ(mug.face_part.size(), body + handle + spout);
  EXPECT_EQ(mug.face_part[body - 1], 0u);
  EXPECT_EQ(mug.face_part[body], 1u);
  EXPECT_EQ(mug.face_part[body + handle - 1], 1u);
  EXPECT_EQ(mug.face_part[body + handle], 2u);
  // The primitive is the body alone; the handle, yawed by 90 deg, reaches out to -y.
  const auto* body_shape = std::get_if<core::Rotational>(&mug.primitive);
  ASSERT_NE(body_shape, nullptr);
  EXPECT_EQ(body_shape->profile.size(), 3u);
  EXPECT_NEAR(mug.mesh.Bounds().min().y(), 0.2 - 0.076, 1e-9);
  // Each tube is closed: the mesh's own volume is the body's plus the tubes' (less their buried ends).
  core::Rotational solid = *body_shape;
  const double body_volume = core::MakeRotationalMesh(solid, 0.0, 96).Volume();
  EXPECT_GT(mug.mesh.Volume(), body_volume);
  EXPECT_LT(mug.mesh.Volume(), body_volume + M_PI * 0.006 * 0.006 * 0.14 + M_PI * 0.01 * 0.01 * 0.04);
}

TEST(scenes_CompileTubes, BadTubesNameTheField) {
  const std::string head = "name: t\nsupport: {size: [1, 1, 0.05], height: 0.7}\nobjects:\n";
  const std::string lathe = "  - {name: m, shape: lathe, profile: [[0.0, 0.0], [0.04, 0.1]], position: [0, 0], tubes: ";
  for (const auto& [tubes, words] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"[{path: [[0.0, 0.0]], radius: 0.01}]", {"tubes[0].path", "at least 2"}},
           {"[{path: [[0.0, 0.0], [0.0, 0.0]], radius: 0.01}]", {"tubes[0].path[1]", "coincides"}},
           {"[{path: [[0.0, 0.0], [0.1, 0.0]], radius: [0.01]}]", {"tubes[0].radius", "one per path point"}},
           {"[{path: [[0.0, 0.0], [0.1, 0.0]], radius: -0.01}]", {"tubes[0].radius", "positive"}},
           {"[{path: [[0.0, 0.0], [0.1, 0.0]]}]", {"tubes[0]", "missing required key 'radius'"}},
           {"[{path: [[0.0, 0.0], [0.1, 0.0]], radius: 0.01, colour: red}]", {"tubes[0]", "colour"}}}) {
    const auto spec = ParseSceneSpec(head + lathe + tubes + "}\n", "t.yaml", ".");
    ASSERT_FALSE(spec.ok()) << tubes;
    for (const auto& w : words) EXPECT_NE(spec.status().message().find(w), std::string::npos) << spec.status().message();
    EXPECT_NE(spec.status().message().find("t.yaml:4"), std::string::npos) << spec.status().message();
  }
}

TEST_F(scenes_Compile, DefaultMassIsVolumeTimesDensity) {
  // The box: 0.2 x 0.1 x 0.15 m = 0.003 m^3 at 500 kg/m^3.
  EXPECT_NEAR(scene_.objects[1].mass_kg, 1.5, 1e-12);
  for (const auto& o : scene_.objects) {
    SCOPED_TRACE(o.name);
    EXPECT_NEAR(o.mass_kg, o.mesh.Volume() * kDefaultDensityKgM3, 1e-12 * o.mass_kg);
  }
  // The can: a 96-gon prism.
  const double k96 = 0.5 * 96 * std::sin(2 * M_PI / 96);
  EXPECT_NEAR(scene_.objects[0].mass_kg, k96 * 0.033 * 0.033 * 0.12 * 500, 1e-12);
}

TEST(scenes_CompileFree, PoseWithRpyPlacesTheMesh) {
  const Scene s = Compile(
      "name: t\nobjects:\n"
      "  - {name: b, shape: box, size: [0.3, 0.2, 0.1], pose: {position: [0.3, 0.2, 1.0], rpy_deg: [30, 45, 60]}}\n"
      "  - {name: c, shape: cylinder, radius: 0.05, height: 0.4, pose: {position: [-1, 0.5, 0.2], rpy_deg: [90, 0, 0]}}\n"
      "  - {name: t, shape: cone, radius: 0.05, height: 0.1, pose: {position: [0, 0, 2], rpy_deg: [180, 0, 0]}}\n");
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_FALSE(s.support.has_value());
  EXPECT_FALSE(s.support_plane.has_value());
  EXPECT_TRUE(s.SupportMesh().empty());
  // Roll about x, then pitch about y, then yaw about z, all fixed axes: R = Rz Ry Rx.
  const Eigen::Matrix3d R = Rz(60 * kDeg) * Ry(45 * kDeg) * Rx(30 * kDeg);
  const SceneObject& b = s.objects[0];
  EXPECT_LT((b.X_WO.linear() - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(b.X_WO.translation().isApprox(Eigen::Vector3d(0.3, 0.2, 1.0)));
  core::Box local;
  local.size = Eigen::Vector3d(0.3, 0.2, 0.1);
  const core::TriangleMesh expect = core::MakeBoxMesh(local).Transformed(b.X_WO);
  EXPECT_LT((b.mesh.vertices - expect.vertices).cwiseAbs().maxCoeff(), 1e-12);
  // Independently: corner (+x, +y, +z) of the box.
  EXPECT_LT((b.mesh.vertices.col(7) - (Eigen::Vector3d(0.3, 0.2, 1.0) + R * Eigen::Vector3d(0.15, 0.1, 0.05)))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_LT((BoxOf(b).rotation - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(BoxOf(b).center.isApprox(Eigen::Vector3d(0.3, 0.2, 1.0)));

  // A cylinder rolled 90 degrees: its axis is -y (Rx(90) z = -y), centre half the height along it.
  const auto& c = CylinderOf(s.objects[1]);
  EXPECT_TRUE(c.axis.isApprox(Eigen::Vector3d(0, -1, 0), 1e-12)) << c.axis.transpose();
  EXPECT_TRUE(c.center.isApprox(Eigen::Vector3d(-1, 0.5 - 0.2, 0.2), 1e-12)) << c.center.transpose();
  const auto cb = s.objects[1].mesh.Bounds();
  EXPECT_NEAR(cb.min().y(), 0.1, 1e-12);
  EXPECT_NEAR(cb.max().y(), 0.5, 1e-12);

  // An upside-down cone: apex at the bottom.
  const auto tb = s.objects[2].mesh.Bounds();
  EXPECT_NEAR(tb.max().z(), 2.0, 1e-12);
  EXPECT_NEAR(tb.min().z(), 1.9, 1e-12);
  EXPECT_TRUE(s.objects[2].mesh.IsWatertight());
}

TEST(scenes_CompileSupport, SupportOffsetAndEveryShapeStandsOnIt) {
  const Scene s = Compile(R"(name: t
support: {size: [1.0, 0.6, 0.04], height: 0.7, position: [0.1, -0.2]}
objects:
  - {name: ball, shape: sphere, radius: 0.04, position: [0, 0], mass: 0.25}
  - {name: cone, shape: cone, radius: 0.05, height: 0.1, position: [0.2, 0], yaw_deg: -45}
  - {name: vase, shape: lathe, profile: [[0.0, 0.0], [0.03, 0.0], [0.04, 0.1]], position: [-0.2, 0]}
  - {name: mug, shape: lathe, profile: [[0.0, 0.0], [0.04, 0.0], [0.042, 0.05], [0.043, 0.10]], thickness: 0.004,
     position: [0.3, 0.1]}
  - {name: tall, shape: box, size: [0.05, 0.05, 0.3], position: [-0.3, -0.1], yaw_deg: 45}
)");
  ASSERT_EQ(s.objects.size(), 5u);
  ASSERT_TRUE(s.support.has_value());
  EXPECT_TRUE(s.support->center.isApprox(Eigen::Vector3d(0.1, -0.2, 0.68)));
  for (const auto& o : s.objects) {
    SCOPED_TRACE(o.name);
    EXPECT_NEAR(o.mesh.Bounds().min().z(), 0.7, 1e-9);
    EXPECT_TRUE(o.mesh.IsWatertight());
  }
  const auto& ball = std::get<core::Sphere>(s.objects[0].primitive);
  EXPECT_TRUE(ball.center.isApprox(Eigen::Vector3d(0, 0, 0.74), 1e-12)) << ball.center.transpose();
  EXPECT_EQ(s.objects[0].mass_kg, 0.25);
  const auto& cone = std::get<core::Rotational>(s.objects[1].primitive);
  EXPECT_TRUE(cone.base.isApprox(Eigen::Vector3d(0.2, 0, 0.7), 1e-12));
  EXPECT_NEAR(s.objects[1].mesh.Bounds().max().z(), 0.8, 1e-12);
  EXPECT_NEAR(s.objects[4].mesh.Bounds().max().z(), 1.0, 1e-12);
  EXPECT_LT((BoxOf(s.objects[4]).rotation - Rz(45 * kDeg)).cwiseAbs().maxCoeff(), 1e-12);
  // Solid vs thin-walled lathes.
  EXPECT_EQ(s.objects[2].thickness, 0.0);
  EXPECT_EQ(s.objects[3].thickness, 0.004);
}

TEST(scenes_CompileErrors, UnreadableMeshFailsNamingSceneAndObject) {
  TempDir dir("badmesh");
  Spit(dir / "broken.obj", "v 0 0 0\nf 1 2 3\n");
  auto spec = ParseSceneSpec(
      "name: t\nobjects:\n  - {name: junk, shape: mesh, file: broken.obj, pose: {position: [0, 0, 0]}}\n", "t.yaml",
      dir.path());
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  auto scene = CompileScene(spec.value());
  ASSERT_FALSE(scene.ok());
  const std::string& msg = scene.status().message();
  EXPECT_NE(msg.find("t.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("junk"), std::string::npos) << msg;
  EXPECT_NE(msg.find((dir / "broken.obj").string() + ":2:"), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------------- built-ins

TEST(scenes_Builtin, NamesIncludeTheLibrary) {
  const auto names = BuiltinSceneNames();
  for (const char* n : {"tabletop/box_can", "tabletop/mixed", "industrial/corner_pipes"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_TRUE(fs::is_directory(BuiltinSceneDir()));
}

TEST(scenes_Builtin, EveryBuiltinLoadsAndCompilesWithWatertightMeshes) {
  const auto names = BuiltinSceneNames();
  ASSERT_GE(names.size(), 3u);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    auto spec = LoadSceneSpec(name);
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    EXPECT_FALSE(spec.value().objects.empty());
    auto scene = CompileScene(spec.value());
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    const Scene& s = scene.value();
    EXPECT_EQ(s.name, fs::path(name).filename().string());
    std::uint32_t label = core::kFirstObjectLabel;
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const SceneObject& o = s.objects[i];
      SCOPED_TRACE(o.name);
      EXPECT_EQ(o.label, label++);
      EXPECT_TRUE(o.mesh.IsWatertight());
      EXPECT_GT(o.mesh.Volume(), 0.0);
      EXPECT_GT(o.mass_kg, 0.0);
      if (spec.value().objects[i].on_support) {
        ASSERT_TRUE(s.support.has_value());
        const int on = spec.value().objects[i].on;
        const core::Box& board = on == 0 ? *s.support : s.shelves[static_cast<std::size_t>(on - 1)];
        EXPECT_NEAR(o.mesh.Bounds().min().z(), board.center.z() + 0.5 * board.size.z(), 1e-9);
        EXPECT_NEAR(o.mesh.Bounds().min().z(), -o.stands_on.d, 1e-9);
      }
    }
    if (s.support) {
      EXPECT_TRUE(s.SupportMesh().IsWatertight());
    }
  }
}

TEST(scenes_Builtin, ShapesOfTheLibraryScenes) {
  auto box_can = LoadSceneSpec("tabletop/box_can");
  ASSERT_TRUE(box_can.ok()) << box_can.status().message();
  EXPECT_TRUE(box_can.value().support.has_value());
  EXPECT_NE(box_can.value().source.find("box_can.yaml"), std::string::npos);
  auto corner = LoadSceneSpec("industrial/corner_pipes");
  ASSERT_TRUE(corner.ok()) << corner.status().message();
  EXPECT_FALSE(corner.value().support.has_value());
  for (const auto& o : corner.value().objects) EXPECT_FALSE(o.on_support) << o.name;
  auto mixed = LoadSceneSpec("tabletop/mixed");
  ASSERT_TRUE(mixed.ok()) << mixed.status().message();
  int thin = 0;
  for (const auto& o : mixed.value().objects) thin += o.shape == Shape::kLathe && o.thickness > 0;
  EXPECT_GE(thin, 1);
}

// industrial/vermiculite_pit: each object rests in the terrain without a gap, the terrain's highest
// point beneath it reaching 1 cm (the boards) or 2 cm (the drum) into it, as its file says.
TEST(scenes_Builtin, VermiculitePitObjectsRestInTheTerrain) {
  auto spec = LoadSceneSpec("industrial/vermiculite_pit");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const Scene s = CompileScene(spec.value()).value();
  ASSERT_EQ(s.objects.size(), 4u);
  const SceneObject& pit = s.objects[0];
  ASSERT_TRUE(pit.terrain.has_value());
  const HeightField& h = *pit.terrain;
  for (std::size_t k = 1; k < s.objects.size(); ++k) {
    const SceneObject& o = s.objects[k];
    const core::AabbTree tree(o.mesh);
    double reach = -1;  // how far the terrain reaches above the object's underside, over the grid points under it
    int under = 0;
    double depth_sum = 0;
    for (Eigen::Index j = 0; j < h.z.cols(); ++j)
      for (Eigen::Index i = 0; i < h.z.rows(); ++i) {
        const Eigen::Vector3d p = pit.X_WO * Eigen::Vector3d(h.x0 + i * h.dx, h.y0 + j * h.dy, h.z(i, j));
        const auto hit = tree.Raycast(Eigen::Vector3d(p.x(), p.y(), -10.0), Eigen::Vector3d::UnitZ());
        if (!hit) continue;
        ++under;
        reach = std::max(reach, p.z() - hit->point.z());
        depth_sum += p.z() - hit->point.z();
      }
    std::cout << o.name << ": " << under << " grid points under it, the terrain reaches " << reach * 1000
              << " mm into it, " << depth_sum / under * 1000 << " mm on average\n";
    EXPECT_GT(under, 500) << o.name;
    EXPECT_NEAR(reach, o.shape == Shape::kCylinder ? 0.02 : 0.01, 0.0005) << o.name;  // within 0.05 mm measured
  }
}

TEST(scenes_Builtin, UnknownNameListsTheBuiltins) {
  auto r = LoadSceneSpec("tabletop/no_such_scene");
  ASSERT_FALSE(r.ok());
  const std::string& msg = r.status().message();
  EXPECT_NE(msg.find("tabletop/no_such_scene"), std::string::npos) << msg;
  for (const auto& n : BuiltinSceneNames()) EXPECT_NE(msg.find(n), std::string::npos) << n << " not in: " << msg;
}

}  // namespace
}  // namespace s2g::scenes

namespace s2g::scenes {
namespace {

// The message of compiling a scene file, or "" when it compiles.
std::string CompileError(const std::string& yaml) {
  auto spec = ParseSceneSpec(yaml, "overlap.yaml", ".");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  if (!spec.ok()) return "not parsed";
  const auto scene = CompileScene(spec.value());
  return scene.ok() ? "" : scene.status().message();
}

// Interpenetrating objects (issue 10) are refused, naming both and the overlap; touching ones are
// not. Boxes of 10 cm with centres 88 mm apart overlap by 12 mm (the middle of a's face x = 5 cm is
// 12 mm inside b); a 10 cm box wholly inside a 20 cm one at its centre (no vertex of the big box
// inside it) is found by its own vertices and samples, every one of them 50 mm inside.
TEST(scenes_ImpossibleObjects, InterpenetratingObjectsAreRefusedNamingBothAndTheOverlap) {
  const std::string head = "name: t\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\nobjects:\n";
  EXPECT_EQ(CompileError(head + "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0]}\n"
                                "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0.088, 0]}\n"),
            "overlap.yaml: objects 'a' and 'b' interpenetrate by 12.0 mm (objects may touch, but not overlap by more than 1 mm)");
  EXPECT_EQ(CompileError(head + "  - {name: big, shape: box, size: [0.2, 0.2, 0.2], position: [0, 0]}\n"
                                "  - {name: small, shape: box, size: [0.1, 0.1, 0.1], pose: {position: [0, 0, 0.85]}}\n"),
            "overlap.yaml: objects 'big' and 'small' interpenetrate by 50.0 mm (objects may touch, but not overlap by more than 1 mm)");
  // Face to face, or 0.5 mm in: a contact, not an overlap.
  EXPECT_EQ(CompileError(head + "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0]}\n"
                                "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0.1, 0]}\n"
                                "  - {name: c, shape: box, size: [0.1, 0.1, 0.1], position: [-0.0995, 0]}\n"),
            "");
  // Slabs are left out: boards sunk into a terrain (industrial/vermiculite_pit), a box 5 mm into a
  // 1 cm board.
  EXPECT_EQ(CompileError(head + "  - {name: board, shape: box, size: [0.5, 0.5, 0.01], pose: {position: [0, 0, 0.8]}}\n"
                                "  - {name: box, shape: box, size: [0.1, 0.1, 0.1], pose: {position: [0, 0, 0.85]}}\n"),
            "");
  ASSERT_TRUE(LoadSceneSpec("industrial/vermiculite_pit").ok());
  EXPECT_TRUE(CompileScene(LoadSceneSpec("industrial/vermiculite_pit").value()).ok());
}

// A mesh file with no surface (its one face of zero area), of another unit (a 150 m span: the file
// is in millimetres), open, not manifold, with a vertex at NaN or empty is refused as an object,
// naming the file (issue 10).
TEST(scenes_ImpossibleObjects, MeshFilesWithoutASurfaceOrOfAbsurdSizeAreRefused) {
  TempDir dir("badmesh");
  Spit(dir / "flat.obj", "v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nf 1 2 3\n");
  Spit(dir / "mm.obj", "v 0 0 0\nv 150 0 0\nv 0 150 0\nv 0 0 150\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  // A tetrahedron of 10 cm; without its last face (open); two of them sharing an edge (4 faces on it);
  // a vertex 2 km away or at NaN; an empty file. As STL facets (every vertex repeated), the tetrahedron is closed.
  const std::string v = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n", f = "f 1 3 2\nf 1 2 4\nf 1 4 3\n";
  Spit(dir / "open.obj", v + f);
  Spit(dir / "bowtie.obj", v + f + "f 2 3 4\nv 0 -0.1 0\nv 0 0 -0.1\nf 1 5 2\nf 1 2 6\nf 1 6 5\nf 2 5 6\n");
  Spit(dir / "far.obj", "v 0 0 0\nv 0.1 0 0\nv 0 2000 0\nv 0 0 0.1\n" + f + "f 2 3 4\n");
  std::string nan_stl(80, ' ');  // a binary STL of one facet whose first vertex is (0, NaN, 0)
  const std::uint32_t facets = 1;
  const float facet[12] = {0, 0, 1, 0, std::nanf(""), 0, 0.1f, 0, 0, 0, 0.1f, 0};
  nan_stl.append(reinterpret_cast<const char*>(&facets), 4).append(reinterpret_cast<const char*>(facet), 48).append(2, '\0');
  Spit(dir / "nan.stl", nan_stl);
  Spit(dir / "empty.obj", "");
  std::string stl = "solid t\n";
  for (const char* facet : {"0 0 0  0 0.1 0  0.1 0 0", "0 0 0  0.1 0 0  0 0 0.1", "0 0 0  0 0 0.1  0 0.1 0", "0.1 0 0  0 0.1 0  0 0 0.1"})
    stl += std::string("facet normal 0 0 0\nouter loop\n") + "vertex " + facet + "\nendloop\nendfacet\n";
  for (std::size_t at = stl.find("  "); at != std::string::npos; at = stl.find("  ", at)) stl.replace(at, 2, "\nvertex ");
  Spit(dir / "tet.stl", stl + "endsolid t\n");
  for (const auto& [file, expected] :
       {std::pair{"flat.obj", "' has no surface: its 1 faces have zero area"}, std::pair{"mm.obj", "' spans 150.000000 m, more than 100 m"},
        std::pair{"open.obj", "' is open: 3 edges border one face only (one from (0.1, 0, 0) to (0, 0.1, 0)); an object must be the closed surface of a solid"},
        std::pair{"bowtie.obj", "' is not manifold: 1 edge borders three faces or more (one from (0, 0, 0) to (0.1, 0, 0)); an object must be the closed surface of a solid"},
        std::pair{"far.obj", ": vertex 2 is (0, 2000, 0); a vertex must be finite and within 1000 m of the origin"},
        std::pair{"nan.stl", ": vertex 0 is (0, nan, 0); a vertex must be finite and within 1000 m of the origin"},
        std::pair{"empty.obj", ": empty file (0 bytes)"}, std::pair{"tet.stl", ""}}) {
    auto spec = ParseSceneSpec(std::string("name: t\nobjects:\n  - {name: m, shape: mesh, file: ") + file + ", pose: {position: [0, 0, 1]}}\n",
                               "mesh.yaml", dir.path());
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    const auto scene = CompileScene(spec.value());
    if (std::string(expected).empty()) {
      EXPECT_TRUE(scene.ok()) << file << ": " << scene.status().message();
      continue;
    }
    ASSERT_FALSE(scene.ok()) << file;
    const std::string named = expected[0] == '\'' ? "mesh file '" + (dir / file).string() : (dir / file).string();
    EXPECT_NE(scene.status().message().find("mesh.yaml: object 'm': " + named + expected), std::string::npos)
        << scene.status().message();
  }
}

}  // namespace
}  // namespace s2g::scenes
