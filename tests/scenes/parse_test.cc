// Scene files (DESIGN.md "Scene file"): the example parses with every key as written, and every kind
// of mistake fails with "source:line: key: problem".
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "s2g/scenes/scene.h"
#include "scene_test_util.h"

namespace s2g::scenes {
namespace {
namespace fs = std::filesystem;
using testing::DesignExampleYaml;
using testing::DrillObj;
using testing::Spit;
using testing::TempDir;

TEST(scenes_Parse, DesignExampleWithRelativeMeshPath) {
  TempDir dir("design");
  Spit(dir / "drill.obj", DrillObj());
  const fs::path scene_file = dir / "box_can.yaml";
  Spit(scene_file, DesignExampleYaml());
  auto r = LoadSceneSpec(scene_file.string());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SceneSpec& s = r.value();
  EXPECT_EQ(s.name, "box_can");
  EXPECT_EQ(s.source, scene_file.string());
  ASSERT_TRUE(s.support.has_value());
  EXPECT_EQ(s.support->size, Eigen::Vector3d(1.2, 0.8, 0.05));
  EXPECT_EQ(s.support->height, 0.75);
  EXPECT_EQ(s.support->position_xy, Eigen::Vector2d::Zero());
  ASSERT_EQ(s.objects.size(), 5u);

  const ObjectSpec& can = s.objects[0];
  EXPECT_EQ(can.name, "can");
  EXPECT_EQ(can.shape, Shape::kCylinder);
  EXPECT_EQ(can.radius, 0.033);
  EXPECT_EQ(can.height, 0.12);
  EXPECT_TRUE(can.on_support);
  EXPECT_EQ(can.position_xy, Eigen::Vector2d(0.05, -0.10));
  EXPECT_EQ(can.yaw_deg, 0.0);
  EXPECT_FALSE(can.mass_kg.has_value());

  const ObjectSpec& box = s.objects[1];
  EXPECT_EQ(box.shape, Shape::kBox);
  EXPECT_EQ(box.size, Eigen::Vector3d(0.20, 0.10, 0.15));
  EXPECT_EQ(box.position_xy, Eigen::Vector2d(-0.10, 0.05));
  EXPECT_EQ(box.yaw_deg, 30.0);

  const ObjectSpec& bowl = s.objects[2];
  EXPECT_EQ(bowl.shape, Shape::kLathe);
  ASSERT_EQ(bowl.profile.size(), 3u);
  EXPECT_EQ(bowl.profile[1], Eigen::Vector2d(0.05, 0.0));
  EXPECT_EQ(bowl.profile[2], Eigen::Vector2d(0.075, 0.06));
  EXPECT_EQ(bowl.thickness, 0.004);
  EXPECT_EQ(bowl.position_xy, Eigen::Vector2d(0.2, 0.1));

  const ObjectSpec& drill = s.objects[3];
  EXPECT_EQ(drill.shape, Shape::kMesh);
  EXPECT_TRUE(drill.file.is_absolute()) << drill.file;
  EXPECT_TRUE(fs::equivalent(drill.file, dir / "drill.obj")) << drill.file;
  EXPECT_EQ(drill.yaw_deg, 90.0);

  const ObjectSpec& pipe = s.objects[4];
  EXPECT_EQ(pipe.shape, Shape::kCylinder);
  EXPECT_FALSE(pipe.on_support);
  EXPECT_TRUE(pipe.X_WO.translation().isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(pipe.X_WO.linear().isIdentity(1e-15));

  EXPECT_EQ(s.sensor.model, "kinect_v1");
  EXPECT_EQ(s.sensor.position, Eigen::Vector3d(0.0, -0.9, 1.35));
  EXPECT_EQ(s.sensor.look_at, Eigen::Vector3d(0.0, 0.0, 0.80));
}

TEST(scenes_Parse, RelativeMeshPathsResolveAgainstBaseDir) {
  TempDir dir("base");
  Spit(dir / "meshes" / "part.obj", DrillObj());
  const std::string yaml =
      "name: t\nobjects:\n  - {name: p, shape: mesh, file: meshes/part.obj, pose: {position: [0, 0, 0]}}\n";
  auto r = ParseSceneSpec(yaml, "inline.yaml", dir.path());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(fs::equivalent(r.value().objects[0].file, dir / "meshes" / "part.obj"));
  // An absolute path is kept as it is, whatever the base.
  const std::string abs_yaml = "name: t\nobjects:\n  - {name: p, shape: mesh, file: " +
                               (dir / "meshes" / "part.obj").string() + ", pose: {position: [0, 0, 0]}}\n";
  auto a = ParseSceneSpec(abs_yaml, "inline.yaml", "/nonexistent");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a.value().objects[0].file, dir / "meshes" / "part.obj");
}

TEST(scenes_Parse, OptionalKeysAndDefaults) {
  const std::string yaml = R"(name: extras
support: {size: [1.0, 0.6, 0.04], height: 0.7, position: [0.1, -0.2]}
objects:
  - {name: ball, shape: sphere, radius: 0.04, position: [0, 0], mass: 0.25}
  - {name: cone, shape: cone, radius: 0.05, height: 0.1, position: [0.2, 0], yaw_deg: -45}
  - {name: vase, shape: lathe, profile: [[0.0, 0.0], [0.03, 0.0], [0.04, 0.1]], position: [-0.2, 0]}
  - {name: free, shape: box, size: [0.1, 0.1, 0.1], pose: {position: [0.1, 0.2, 1.5]}}
)";
  auto r = ParseSceneSpec(yaml, "extras.yaml", ".");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SceneSpec& s = r.value();
  EXPECT_EQ(s.support->position_xy, Eigen::Vector2d(0.1, -0.2));
  ASSERT_TRUE(s.objects[0].mass_kg.has_value());
  EXPECT_EQ(*s.objects[0].mass_kg, 0.25);
  EXPECT_EQ(s.objects[0].shape, Shape::kSphere);
  EXPECT_EQ(s.objects[1].shape, Shape::kCone);
  EXPECT_EQ(s.objects[1].yaw_deg, -45.0);
  EXPECT_EQ(s.objects[2].thickness, 0.0);  // solid
  EXPECT_TRUE(s.objects[3].X_WO.linear().isIdentity(1e-15));
  // The default sensor.
  EXPECT_EQ(s.sensor.model, "kinect_v1");
  EXPECT_EQ(s.sensor.position, Eigen::Vector3d(0.0, -0.9, 1.35));
  EXPECT_EQ(ShapeName(Shape::kLathe), "lathe");
  EXPECT_EQ(ShapeName(Shape::kCone), "cone");
  EXPECT_EQ(ShapeName(Shape::kMesh), "mesh");
  EXPECT_EQ(ShapeName(Shape::kTerrain), "terrain");
}

// A failed parse whose message names the source, the line (":<line>:") and each of `words`.
void ExpectParseError(const std::string& yaml, int line, const std::vector<std::string>& words,
                      const fs::path& base = ".") {
  auto r = ParseSceneSpec(yaml, "bad_scene.yaml", base);
  ASSERT_FALSE(r.ok()) << "parsed:\n" << yaml;
  const std::string& msg = r.status().message();
  EXPECT_EQ(msg.rfind("bad_scene.yaml:" + std::to_string(line) + ": ", 0), 0u) << msg;
  for (const auto& w : words) EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
}

const char* kHead = "name: t\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\nobjects:\n";  // lines 1-3

TEST(scenes_ParseErrors, UnknownKey) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: can, shape: cylinder, radius: 0.03, height: 0.1, position: [0, 0]}\n"  // 4
                       "  - name: box\n"                                                                  // 5
                       "    shape: box\n"
                       "    size: [0.1, 0.1, 0.1]\n"
                       "    position: [0.2, 0]\n"
                       "    sizee: [0.1, 0.1, 0.1]\n",  // 9
                   9, {"sizee", "objects[1] 'box'", "unknown key", "did you mean 'size'?"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, sizee: [0.1, 0.1, 0.1], position: [0, 0]}\n", 4,
                   {"sizee"});
  ExpectParseError("name: t\nsupport: {size: [1, 1, 0.1], heigth: 0.7}\nobjects: []\n", 2,
                   {"support", "heigth", "did you mean 'height'?"});
  ExpectParseError("name: t\nobjects: []\nsensors: {model: kinect_v1}\n", 3, {"sensors"});
  ExpectParseError(std::string(kHead) +
                       "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], pose: {position: [0, 0, 1], yaw: 3}}\n",
                   4, {"pose", "yaw"});
}

TEST(scenes_ParseErrors, WrongType) {
  ExpectParseError(std::string(kHead) +
                       "  - name: can\n"  // 4
                       "    shape: cylinder\n"
                       "    radius: abc\n"  // 6
                       "    height: 0.1\n"
                       "    position: [0, 0]\n",
                   6, {"radius", "abc", "expected a number"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: 0.1, position: [0, 0]}\n", 4, {"size"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [0.1, 0.1, 0.1],\n     position: [0, 0, 0]}\n",
                   5, {"position", "2 numbers"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0], yaw_deg: [1]}\n",
                   4, {"yaw_deg"});
  ExpectParseError("name: t\nobjects: {a: 1}\n", 2, {"objects", "list"});
}

TEST(scenes_ParseErrors, ImpossibleValues) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: box, shape: box,\n"                 // 4
                       "     size: [0.1, -0.2, 0.1], position: [0, 0]}\n",  // 5
                   5, {"size", "positive"});
  ExpectParseError(std::string(kHead) + "  - {name: s, shape: sphere, radius: 0, position: [0, 0]}\n", 4,
                   {"radius", "positive"});
  ExpectParseError(std::string(kHead) + "  - {name: c, shape: cylinder, radius: 0.1, height: -1, position: [0, 0]}\n",
                   4, {"height", "positive"});
  ExpectParseError(std::string(kHead) + "  - {name: c, shape: sphere, radius: .inf, position: [0, 0]}\n", 4,
                   {"radius", "finite"});
  ExpectParseError(std::string(kHead) + "  - {name: l, shape: lathe, profile: [[0.0, 0.0], [-0.1, 0.1]], position: [0, 0]}\n",
                   4, {"profile[1]", "negative"});
  ExpectParseError(std::string(kHead) + "  - {name: l, shape: lathe, profile: [[0.1, 0.0]], position: [0, 0]}\n", 4,
                   {"profile", "at least 2"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [1, 1, 1], position: [0, 0], mass: -2}\n", 4,
                   {"mass", "positive"});
  ExpectParseError("name: t\nsupport: {size: [1.2, 0.0, 0.05], height: 0.75}\nobjects: []\n", 2, {"support.size"});
  ExpectParseError("name: t\nobjects: []\nsensor: {position: [0, 0, 1], look_at: [0, 0, 1]}\n", 3,
                   {"sensor", "coincide"});
}

// Absurd sizes and places (issue 10) are refused by the stated bounds: lengths up to 100 m
// (kMaxSceneLengthM), coordinates within 1000 m (kMaxSceneCoordinateM); the bounds themselves pass.
TEST(scenes_ParseErrors, AbsurdSizesAndPlacesAreRefusedByTheStatedBounds) {
  ExpectParseError(std::string(kHead) + "  - {name: big, shape: box, size: [1e300, 0.1, 0.1], position: [0, 0]}\n", 4,
                   {"objects[0] 'big'.size", "sizes must be at most 100 m"});
  ExpectParseError(std::string(kHead) + "  - {name: c, shape: cylinder, radius: 0.03, height: 150, position: [0, 0]}\n", 4,
                   {"objects[0] 'c'.height", "must be at most 100 m, got 150"});
  ExpectParseError(std::string(kHead) + "  - {name: s, shape: sphere, radius: 0.05, pose: {position: [0, 2e6, 1]}}\n", 4,
                   {"objects[0] 's'.pose.position", "coordinates must lie within 1000 m of the origin"});
  ExpectParseError(std::string(kHead) + "  - {name: s, shape: sphere, radius: 0.05, position: [-1001, 0]}\n", 4,
                   {"objects[0] 's'.position", "within 1000 m"});
  ExpectParseError("name: t\nsupport: {size: [1.2, 0.8, 0.05], height: 1e9}\nobjects: []\n", 2, {"support.height", "within 1000 m"});
  ExpectParseError("name: t\nobjects: []\nsensor: {position: [0, 0, 1e12], look_at: [0, 0, 0]}\n", 3, {"sensor.position", "within 1000 m"});
  const auto at_bounds = ParseSceneSpec(std::string("name: t\nobjects:\n  - {name: b, shape: box, size: [100, 100, 100], pose: {position: [1000, -1000, 0]}}\n"),
                                        "bounds.yaml", ".");
  EXPECT_TRUE(at_bounds.ok()) << at_bounds.status().message();
}

TEST(scenes_ParseErrors, MissingRequiredKey) {
  ExpectParseError(std::string(kHead) +
                       "  - name: can\n"  // 4: the object's mapping starts here
                       "    shape: cylinder\n"
                       "    radius: 0.03\n"
                       "    position: [0, 0]\n",
                   4, {"missing required key 'height'", "objects[0] 'can'"});
  ExpectParseError(std::string(kHead) + "  - {shape: box, size: [1, 1, 1], position: [0, 0]}\n", 4,
                   {"missing required key 'name'"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [1, 1, 1]}\n", 4,
                   {"missing required key 'position'"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [1, 1, 1], pose: {rpy_deg: [0, 0, 0]}}\n", 4,
                   {"missing required key 'position'", "pose"});
  ExpectParseError("name: t\nsupport: {size: [1.2, 0.8, 0.05]}\nobjects: []\n", 2, {"missing required key 'height'"});
  ExpectParseError("name: t\nsupport: {size: [1.2, 0.8, 0.05], height: 0.7}\n", 1, {"missing required key 'objects'"});
}

TEST(scenes_ParseErrors, UnknownShape) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: can, shape: cylinder, radius: 0.03, height: 0.1, position: [0, 0]}\n"
                       "  - {name: p, shape: pyramid, size: [1, 1, 1], position: [0, 0]}\n",
                   5, {"shape", "unknown shape 'pyramid'"});
}

TEST(scenes_ParseErrors, BadTerrains) {
  const std::string pit = "  - {name: pit, shape: terrain, pose: {position: [0, 0, 0]},\n";  // line 4
  auto terrain = [&](const std::string& keys) { return std::string(kHead) + pit + "     " + keys + "}\n"; };  // keys: line 5
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0.04, seed: 7, roughness: 1"), 5,
                   {"objects[0] 'pit'", "unknown key 'roughness'", "amplitude", "grain", "seed"});
  ExpectParseError(terrain("size: [2, 1.6, 0.1], amplitude: 0.02, grain: 0.04, seed: 7"), 5, {"size", "2 numbers"});
  ExpectParseError(terrain("size: [2, 0], amplitude: 0.02, grain: 0.04, seed: 7"), 5, {"size", "positive"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: -0.02, grain: 0.04, seed: 7"), 5, {"amplitude", "positive"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0, seed: 7"), 5, {"grain", "positive"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0.001, seed: 7"), 5,
                   {"grain", "too fine", "51214401 grid points", "at most 1000000"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0.04, seed: 1.5"), 5, {"seed", "whole number", "1.5"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0.04, seed: -3"), 5, {"seed", "whole number"});
  ExpectParseError(terrain("size: [2, 1.6], amplitude: 0.02, grain: 0.04"), 4, {"missing required key 'seed'"});
  ExpectParseError(std::string(kHead) + "  - {name: pit, shape: terrain, size: [2, 1.6], amplitude: 0.02, grain: 0.04, seed: 7, radius: 1,\n"
                   "     pose: {position: [0, 0, 0]}}\n", 4, {"unknown key 'radius'"});
}

TEST(scenes_ParseErrors, PositionWithoutSupport) {
  ExpectParseError(
      "name: t\nobjects:\n  - {name: a, shape: box, size: [1, 1, 1], pose: {position: [0, 0, 0]}}\n"
      "  - {name: b, shape: box, size: [1, 1, 1], position: [0.3, 0]}\n",
      4, {"objects[1] 'b'", "position", "no support"});
}

// Shelves: more support boards, objects on them by `on: k`, standing on the board's top; errors
// name the shelf and the line.
TEST(scenes_Parse, ShelvesAndObjectsOnThem) {
  const std::string yaml = R"(name: shelves
support: {size: [0.9, 0.4, 0.03], height: 0.45}
shelves:
  - {size: [0.9, 0.35, 0.025], height: 0.95, position: [0.0, 0.02]}
objects:
  - {name: low, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0]}
  - {name: high, shape: cylinder, radius: 0.04, height: 0.15, position: [0.1, 0], on: 1}
)";
  auto r = ParseSceneSpec(yaml, "shelves.yaml", ".");
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r.value().shelves.size(), 1u);
  EXPECT_EQ(r.value().shelves[0].height, 0.95);
  EXPECT_EQ(r.value().shelves[0].position_xy, Eigen::Vector2d(0.0, 0.02));
  EXPECT_EQ(r.value().objects[0].on, 0);
  EXPECT_EQ(r.value().objects[1].on, 1);
  auto scene = CompileScene(r.value());
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const Scene& sc = scene.value();
  ASSERT_EQ(sc.shelves.size(), 1u);
  EXPECT_NEAR(sc.shelves[0].center.z(), 0.95 - 0.0125, 1e-12);
  EXPECT_NEAR(sc.objects[0].mesh.Bounds().min().z(), 0.45, 1e-9);
  EXPECT_NEAR(sc.objects[1].mesh.Bounds().min().z(), 0.95, 1e-9);
  EXPECT_NEAR(-sc.objects[0].stands_on.d, 0.45, 1e-12);
  EXPECT_NEAR(-sc.objects[1].stands_on.d, 0.95, 1e-12);
  EXPECT_EQ(sc.SupportMesh().num_faces(), 24u);  // two boxes
  EXPECT_EQ(sc.SupportFaceParts().size(), 24u);
  const char* head = "name: t\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\nshelves:\n  - {size: [1, 0.3, 0.02], height: 1.2}\nobjects:\n";
  ExpectParseError(std::string(head) + "  - {name: b, shape: box, size: [1, 1, 1], position: [0, 0], on: 2}\n", 6,
                   {"objects[0] 'b'.on", "shelf 2 does not exist", "has 1"});
  ExpectParseError(std::string(head) + "  - {name: b, shape: box, size: [1, 1, 1], position: [0, 0], on: 0.5}\n", 6,
                   {"objects[0] 'b'.on", "shelf number"});
  ExpectParseError(std::string(head) + "  - {name: b, shape: box, size: [1, 1, 1], pose: {position: [0, 0, 1]}, on: 1}\n", 6,
                   {"objects[0] 'b'.on", "'position"});
  ExpectParseError("name: t\nshelves:\n  - {size: [1, 0.3, 0.02], height: 1.2}\nobjects: []\n", 3, {"shelves", "need a support"});
  ExpectParseError("name: t\nsupport: {size: [1, 1, 0.05], height: 0.7}\nshelves:\n  - {size: [1, 0.3, 0.02], height: 1.2, material: {reflectivity: 0.3}}\nobjects: []\n",
                   4, {"shelves[0]", "material"});
}

TEST(scenes_ParseErrors, BothPositionAndPose) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: b, shape: box, size: [1, 1, 1], position: [0, 0], pose: {position: [0, 0, 1]}}\n",
                   4, {"'position'", "'pose'", "not both"});
  ExpectParseError(std::string(kHead) +
                       "  - {name: b, shape: box, size: [1, 1, 1], yaw_deg: 10, pose: {position: [0, 0, 1]}}\n",
                   4, {"yaw_deg", "rpy_deg"});
}

TEST(scenes_ParseErrors, DuplicateNames) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: can, shape: cylinder, radius: 0.03, height: 0.1, position: [0, 0]}\n"
                       "  - {name: box, shape: box, size: [1, 1, 1], position: [0.3, 0]}\n"
                       "  - {name: can, shape: box, size: [1, 1, 1], position: [-0.3, 0]}\n",  // 6
                   6, {"objects[2]", "duplicate object name 'can'"});
}

TEST(scenes_ParseErrors, YamlSyntaxError) {
  ExpectParseError(std::string(kHead) +
                       "  - {name: a, shape: box, size: [1, 1, 1], position: [0, 0]}\n"
                       "  - {name: b, shape: box, size: [1, 1, 1]], position: [0, 0]}\n",  // 5
                   5, {"YAML syntax error"});
  ExpectParseError("name: t\nobjects:\n  - name: a\n   shape: box\n", 4, {"YAML syntax error"});
  auto empty = ParseSceneSpec("", "empty.yaml", ".");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("empty.yaml"), std::string::npos) << empty.status().message();
  auto scalar = ParseSceneSpec("just text\n", "text.yaml", ".");
  ASSERT_FALSE(scalar.ok());
  EXPECT_EQ(scalar.status().message().rfind("text.yaml:1: ", 0), 0u) << scalar.status().message();
}

TEST(scenes_ParseErrors, MissingMeshFile) {
  TempDir dir("nomesh");
  ExpectParseError(std::string(kHead) +
                       "  - {name: a, shape: box, size: [1, 1, 1], position: [0, 0]}\n"
                       "  - {name: drill, shape: mesh, file: drill.obj, position: [0, 0]}\n",  // 5
                   5, {"file", (dir / "drill.obj").string(), "does not exist"}, dir.path());
}

// A multi-view scene lists its sensor poses under sensor.views; each entry needs position and
// look_at.
TEST(scenes_Parse, SensorViews) {
  auto r = ParseSceneSpec(
      "name: t\nobjects: []\nsensor:\n  model: kinect_v1\n  views:\n"
      "    - {position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.8]}\n"
      "    - {position: [0.9, 0.0, 1.35], look_at: [0.0, 0.1, 0.8]}\n",
      "views.yaml", ".");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const auto& views = r.value().sensor.views;
  ASSERT_EQ(views.size(), 2u);
  EXPECT_EQ(views[0].position, Eigen::Vector3d(0.0, -0.9, 1.35));
  EXPECT_EQ(views[1].position, Eigen::Vector3d(0.9, 0.0, 1.35));
  EXPECT_EQ(views[1].look_at, Eigen::Vector3d(0.0, 0.1, 0.8));
  EXPECT_TRUE(r.value().sensor.params.empty());  // views is not a sensor parameter
  const std::string head = "name: t\nobjects: []\nsensor:\n  views:\n";  // lines 1-4
  ExpectParseError(
      head + "    - {position: [0, 0, 1], look_at: [0, 1, 1]}\n    - {position: [1, 0, 1]}\n", 6,
      {"sensor.views[1]", "missing required key 'look_at'"});
  ExpectParseError(head + "    - {position: [0, 0, 1], look_at: [0, 1, 1], up: [0, 0, 1]}\n", 5,
                   {"sensor.views[0]", "up"});
  ExpectParseError(head + "    - {position: [0, 0, 1], look_at: [0, 0, 1]}\n", 5,
                   {"sensor.views[0]", "coincide"});
  ExpectParseError(head + "    - {position: [0, 0], look_at: [0, 1, 1]}\n", 5,
                   {"sensor.views[0].position"});
  ExpectParseError("name: t\nobjects: []\nsensor: {views: []}\n", 3, {"sensor.views", "list"});
}

// YAML 1.2 requires unique keys in a mapping; a repeated key is almost always a mistake.
TEST(scenes_ParseErrors, DuplicateKey) {
  auto r = ParseSceneSpec("name: t\nsupport:\n  size: [1, 1, 0.1]\n  height: 0.75\n  height: 0.8\nobjects: []\n",
                          "bad_scene.yaml", ".");
  EXPECT_EQ(r.status().message().rfind("bad_scene.yaml:5: ", 0), 0u) << r.status().message();
  EXPECT_NE(r.status().message().find("height"), std::string::npos) << r.status().message();
}

// Materials (per object and on the support), sensor parameters and views in the sensor block.
TEST(scenes_Parse, MaterialsSensorParametersAndViews) {
  auto r = ParseSceneSpec(
      "name: t\n"
      "support: {size: [1, 1, 0.1], height: 0.7, material: {reflectivity: 0.3}}\n"
      "objects:\n"
      "  - {name: a, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0], material: {specular: 0.8, textureless: true}}\n"
      "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0.3, 0]}\n"
      "sensor:\n"
      "  model: kinect_v1\n"
      "  baseline_m: 0.08\n"
      "  views: [{position: [0, -1, 1.2], look_at: [0, 0, 0.7]}, {position: [1, 0, 1.2], look_at: [0, 0, 0.7]}]\n",
      "m.yaml", ".");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SceneSpec& s = r.value();
  EXPECT_EQ(s.support->material.reflectivity, 0.3);
  EXPECT_EQ(s.objects[0].material.specular, 0.8);
  EXPECT_TRUE(s.objects[0].material.textureless);
  EXPECT_EQ(s.objects[1].material.reflectivity, Material{}.reflectivity);
  EXPECT_FALSE(s.objects[1].material.textureless);
  ASSERT_EQ(s.sensor.params.size(), 1u);
  EXPECT_EQ(s.sensor.params[0].key, "baseline_m");
  EXPECT_EQ(s.sensor.params[0].value, "0.08");
  EXPECT_EQ(s.sensor.params[0].where, "m.yaml:8");
  ASSERT_EQ(s.sensor.views.size(), 2u);
  EXPECT_EQ(s.sensor.views[1].position, Eigen::Vector3d(1, 0, 1.2));
  const auto scene = CompileScene(s).value();
  EXPECT_EQ(scene.objects[0].material.specular, 0.8);
  EXPECT_EQ(scene.support_material.reflectivity, 0.3);
  // Box faces carry parts 0-5, two triangles each.
  std::vector<int> per_part(6, 0);
  for (auto p : scene.objects[0].face_part) ++per_part[p];
  EXPECT_EQ(per_part, std::vector<int>(6, 2));
}

TEST(scenes_ParseErrors, BadMaterialsAndSensorBlocks) {
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0], material: {specular: 2}}\n",
                   4, {"material.specular", "must lie in [0, 1]"});
  ExpectParseError(std::string(kHead) + "  - {name: b, shape: box, size: [0.1, 0.1, 0.1], position: [0, 0], material: {shiny: 1}}\n",
                   4, {"material", "unknown key 'shiny'"});
  ExpectParseError("name: t\nobjects: []\nsensor: {model: kinect_v1, baseline_m: [1, 2]}\n", 3, {"sensor.baseline_m", "single value"});
  ExpectParseError("name: t\nobjects: []\nsensor: {views: [{position: [0, 0, 1]}]}\n", 3, {"sensor.views[0]", "look_at"});
}

TEST(scenes_Load, FileErrorsNameTheFile) {
  TempDir dir("load");
  const fs::path bad = dir / "bad.yaml";
  Spit(bad, std::string(kHead) + "  - {name: a, shape: box, size: [1, 1, 1], position: [0, 0], colour: red}\n");
  auto r = LoadSceneSpec(bad.string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind(bad.string() + ":4: ", 0), 0u) << r.status().message();
  EXPECT_NE(r.status().message().find("colour"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace s2g::scenes
