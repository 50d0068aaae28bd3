// The remainder beside a primitive (issue 6, Build 5 "the remainder triangulated", 7 "back sides" and 8
// "a teapot-like object in at most 600 faces"): tabletop/teapot's teapot and mug, one simulated Kinect
// view each seed. Their bodies are surfaces of revolution; the handles and the spout are triangulated
// beside them and mirrored about the plane of symmetry, which must be the objects' own.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "s2g/core/mesh.h"
#include "s2g/eval/mesh_metrics.h"
#include "s2g/eval/scene_eval.h"
#include "s2g/modeling/autonomous.h"
#include "kinect_scan.h"
#include "temp_dir.h"

namespace s2g::modeling {
namespace {

// The angle (deg, 0-90) between two plane normals.
double PlaneAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * 180 / M_PI;
}

struct Modeled {
  scenes::Scene scene;
  ModelingResult result;
  eval::SceneMetrics metrics;
};
Modeled ModelTeapots(std::uint64_t seed, int mesh_segments) {
  Modeled m{testing::BuiltInScene("tabletop/teapot"), {}, {}};
  const core::PointCloud cloud = testing::KinectScan(m.scene, seed);
  AutonomousOptions o;
  o.seed = seed;
  o.mesh_segments = mesh_segments;
  m.result = ModelScan(cloud, o);
  EXPECT_TRUE(m.result.status.ok()) << m.result.status.message();
  m.metrics = eval::EvaluateWorld(m.scene, m.result.world, &cloud, &m.result.segments, eval::SceneEvalOptions{});
  return m;
}

// Measured over seeds 1-3 at 16 segments (the paper's teapots took "roughly 600 faces"): the teapot
// comes out in 450-460 faces, its handle and spout as 2 parts, mirrored about a plane 2-4 deg from
// its own, F@5mm 0.869-0.886 against 0.842-0.871 for its body alone (+0.016 to +0.027); the mug's
// handle 1 part, mirrored, the plane 2.0-5.5 deg off, F@5mm 0.980-0.983 (body alone 0.972-0.973; seed
// 2's was 0.966 before the RSD-weighted choice kept the mug's refit without its handle).
// The teapot's body axis is 0.71-2.30 mm off, its profile 3.23-4.16 mm RMS (the unseen underside).
class modeling_Remainder : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_Remainder, HandlesAndSpoutAreTriangulatedAndMirroredInTheObjectsPlane) {
  constexpr int kSegments = 16;
  const Modeled m = ModelTeapots(GetParam(), kSegments);
  ASSERT_EQ(m.metrics.objects.size(), 2u);
  for (const auto& om : m.metrics.objects) {
    ASSERT_TRUE(om.model_label) << om.name;
    const ModeledObject* obj = m.result.world.FindObject(*om.model_label);
    ASSERT_NE(obj, nullptr);
    const scenes::SceneObject* gt = m.scene.FindObject(om.gt_label);
    EXPECT_EQ(obj->type(), "rotational") << om.name;
    const std::size_t parts = om.name == "teapot" ? 2 : 1;
    ASSERT_EQ(obj->remainder.size(), parts) << om.name;
    ASSERT_TRUE(obj->mirror.has_value()) << om.name;
    EXPECT_TRUE(obj->mirror->accepted) << om.name << " plausibility " << obj->mirror->plausibility;
    EXPECT_FALSE(obj->RemainderOpen()) << om.name;
    // The object's plane of symmetry is its x-z plane: normal = its frame's y axis.
    const double off_deg = PlaneAngleDeg(obj->mirror->plane.normal, gt->X_WO.linear().col(1));
    // The body alone, meshed as the pipeline meshes it, against the whole object.
    const core::TriangleMesh body = core::MakeRotationalMesh(std::get<core::Rotational>(obj->params), 0.0, kSegments);
    eval::MeshDistanceOptions dopt = eval::SceneEvalOptions{}.distances;
    dopt.seed += om.gt_label;
    const double body_f = eval::CompareMeshes(body, gt->mesh, dopt).fscore;
    std::cout << om.name << ": " << obj->mesh.num_faces() << " faces, " << obj->remainder.size() << " part(s), mirror "
              << off_deg << " deg off, plausibility " << obj->mirror->plausibility << ", symmetry "
              << obj->mirror->symmetry_m * 1000 << " mm; F@5mm " << om.distances->fscore << " (body alone " << body_f << ")\n";
    EXPECT_LT(off_deg, om.name == "teapot" ? 5.0 : 6.5) << om.name;
    ASSERT_TRUE(om.profile.has_value()) << om.name;
    std::cout << "  body: axis " << om.profile->axis_offset_m * 1000 << " mm off, profile RMS " << om.profile->rms_m * 1000 << " mm\n";
    if (om.name == "teapot") {
      // Refitted without the handle and spout; the profile is off where the underside is unseen.
      EXPECT_LT(om.profile->axis_offset_m, 0.0025);  // 2.30 measured (seed 1);
      EXPECT_LT(om.profile->rms_m, 0.0046);
      EXPECT_LE(obj->mesh.num_faces(), 480u);  // the paper's teapots: "roughly 600" 
      EXPECT_GT(om.distances->fscore, 0.85);
      EXPECT_GT(om.distances->fscore, body_f + 0.012);
    } else {
      EXPECT_GT(om.distances->fscore, 0.975);
      EXPECT_GT(om.distances->fscore, body_f + 0.005);
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_Remainder, ::testing::Values(1, 2, 3));

// The same scan without its image grid (as a user's unorganized PCD or a merged scan holds it): the
// handles and the spout are triangulated by PCL's greedy projection (TriangulatePoints) and mirrored
// after the occupancy grid's check. Measured over seeds 1-3: the teapot's 2 parts in 300-312 faces,
// F@5mm 0.876-0.896 (0.869-0.886 on the organized scans); the mug's part in 112-141 faces, F@5mm
// 0.982-0.989; every mirror accepted. Before, an unorganized scan had no remainder at all.
class modeling_RemainderUnorganized : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_RemainderUnorganized, TriangulatedByGreedyProjection) {
  const scenes::Scene scene = testing::BuiltInScene("tabletop/teapot");
  const core::PointCloud cloud = testing::Unorganized(testing::KinectScan(scene, GetParam()));
  AutonomousOptions o;
  o.seed = GetParam();
  o.mesh_segments = 16;
  const ModelingResult r = ModelScan(cloud, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const eval::SceneMetrics m = eval::EvaluateWorld(scene, r.world, &cloud, &r.segments, eval::SceneEvalOptions{});
  ASSERT_EQ(m.objects.size(), 2u);
  for (const auto& om : m.objects) {
    ASSERT_TRUE(om.model_label) << om.name;
    const ModeledObject* obj = r.world.FindObject(*om.model_label);
    ASSERT_NE(obj, nullptr);
    std::size_t faces = 0;
    for (const auto& part : obj->remainder) faces += part.faces;
    std::cout << om.name << " (unorganized): " << obj->type() << ", " << obj->remainder.size() << " part(s), " << faces
              << " faces, mirror " << (obj->mirror && obj->mirror->accepted ? "accepted" : "not accepted") << ", F@5mm "
              << om.distances->fscore << "\n";
    EXPECT_EQ(obj->type(), "rotational") << om.name;
    ASSERT_EQ(obj->remainder.size(), om.name == "teapot" ? 2u : 1u) << om.name;
    for (const auto& part : obj->remainder) EXPECT_GT(part.faces, 10u) << om.name;
    // 300-312 faces (teapot), 112-141 (mug) measured.
    EXPECT_GE(faces, om.name == "teapot" ? 280u : 100u) << om.name;
    EXPECT_LE(faces, om.name == "teapot" ? 340u : 160u) << om.name;
    ASSERT_TRUE(obj->mirror.has_value()) << om.name;
    EXPECT_TRUE(obj->mirror->accepted) << om.name;
    EXPECT_GT(om.distances->fscore, om.name == "teapot" ? 0.86 : 0.975) << om.name;
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_RemainderUnorganized, ::testing::Values(1, 2, 3));

// world.json carries the parts and the mirror, and reads them back.
TEST(modeling_RemainderJson, PartsAndMirrorReadBack) {
  const Modeled m = ModelTeapots(1, 16);
  const testing::TempDir dir("remainder");
  ASSERT_TRUE(WriteWorldModel(dir / "model", m.result.world, m.result.segments).ok());
  const auto back = ReadWorldModel(dir / "model");
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back.value().objects.size(), m.result.world.objects.size());
  for (std::size_t i = 0; i < back.value().objects.size(); ++i) {
    const ModeledObject &a = m.result.world.objects[i], &b = back.value().objects[i];
    ASSERT_EQ(b.remainder.size(), a.remainder.size());
    ASSERT_FALSE(a.remainder.empty());
    for (std::size_t k = 0; k < a.remainder.size(); ++k) {
      EXPECT_EQ(b.remainder[k].points, a.remainder[k].points);
      EXPECT_EQ(b.remainder[k].faces, a.remainder[k].faces);
    }
    EXPECT_EQ(b.RemainderOpen(), a.RemainderOpen());
    ASSERT_TRUE(b.mirror.has_value());
    EXPECT_NEAR(b.mirror->plane.normal.dot(a.mirror->plane.normal), 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(b.mirror->plane.d, a.mirror->plane.d);
    EXPECT_DOUBLE_EQ(b.mirror->symmetry_m, a.mirror->symmetry_m);
    EXPECT_DOUBLE_EQ(b.mirror->plausibility, a.mirror->plausibility);
    EXPECT_EQ(b.mirror->accepted, a.mirror->accepted);
    EXPECT_EQ(b.mesh.num_faces(), a.mesh.num_faces());
  }
}

// A strap that winds diagonally across the front of a can, 1.6 cm off its wall: no plane through the
// axis maps it onto itself, and the most symmetric one (its median mirrored point 16-19 mm from the
// observed ones, seeds 1-3) puts 72-73% of the mirror image in space the sensor saw through. The strap is
// triangulated and left open, and world.json says so ("open", the rejected mirror).
class modeling_RemainderOpen : public ::testing::TestWithParam<std::uint64_t> {};
TEST_P(modeling_RemainderOpen, AnAsymmetricPartIsLeftOpenAndFlagged) {
  std::string path;
  for (int k = 0; k <= 8; ++k) {
    const double a = (-135.0 + 90.0 * k / 8) * M_PI / 180, r = k == 0 || k == 8 ? 0.036 : 0.056, h = 0.02 + 0.01 * k;
    path += (k ? ", [" : "[") + std::to_string(r * std::cos(a)) + ", " + std::to_string(r * std::sin(a)) + ", " + std::to_string(h) + "]";
  }
  const auto spec = scenes::ParseSceneSpec(
      "name: strap\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\nobjects:\n"
      "  - {name: can, shape: lathe, profile: [[0.0, 0.0], [0.04, 0.0], [0.04, 0.12], [0.0, 0.12]], position: [0.0, 0.0],\n"
      "     tubes: [{path: [" + path + "], radius: 0.006}]}\n"
      "sensor: {model: kinect_v1, position: [0.0, -0.9, 1.35], look_at: [0.0, 0.0, 0.80]}\n",
      "strap.yaml", ".");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const scenes::Scene scene = scenes::CompileScene(spec.value()).value();
  AutonomousOptions o;
  o.seed = GetParam();
  const ModelingResult r = ModelScan(testing::KinectScan(scene, GetParam()), o);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.world.objects.size(), 1u);
  const ModeledObject& can = r.world.objects[0];
  ASSERT_EQ(can.remainder.size(), 1u);
  std::cout << "strap: " << can.remainder[0].points << " points, " << can.remainder[0].faces << " faces; mirror plausibility "
            << can.mirror->plausibility << ", symmetry " << can.mirror->symmetry_m * 1000 << " mm\n";
  EXPECT_TRUE(can.RemainderOpen());
  EXPECT_GT(can.remainder[0].points, 250u);
  EXPECT_GT(can.remainder[0].faces, 10u);
  ASSERT_TRUE(can.mirror.has_value());
  EXPECT_FALSE(can.mirror->accepted);
  EXPECT_LT(can.mirror->plausibility, 0.32);
  // The body is a straight lathe: a cylinder. The open part is in the mesh once (no mirror image).
  ASSERT_EQ(can.type(), "cylinder");
  EXPECT_EQ(can.mesh.num_faces(), core::MakeCylinderMesh(std::get<core::Cylinder>(can.params), o.mesh_segments).num_faces() +
                                      can.remainder[0].faces);
}
INSTANTIATE_TEST_SUITE_P(Seeds, modeling_RemainderOpen, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace s2g::modeling
