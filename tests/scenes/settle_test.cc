// Settled tabletops (issue 9): the same seed gives bit-identical poses in any thread; every object
// rests on the table or on another object, no two meshes interpenetrate by more than 1 mm, and the
// scene, written out and read back, stays put when simulated again for 1 s; names load, bad names
// and options fail naming what is wrong; SimulateScene itself moves what is not at rest.
#include "s2g/scenes/settle.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "temp_dir.h"
#include "test_paths.h"

namespace s2g::scenes {
namespace {
namespace fs = std::filesystem;

constexpr int kSeeds = 8;  // scenes checked in full (5 objects each)

SceneSpec Settled(std::uint64_t seed, SettledTabletopOptions options = {}) {
  auto spec = GenerateSettledTabletop(options, seed);
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return spec.ok() ? spec.value() : SceneSpec{};
}

Scene Compile(const SceneSpec& spec) {
  auto scene = CompileScene(spec);
  EXPECT_TRUE(scene.ok()) << scene.status().message();
  return scene.value();
}

bool SameBits(const core::Pose& a, const core::Pose& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

void ExpectIdentical(const SceneSpec& a, const SceneSpec& b) {
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].name, b.objects[i].name);
    EXPECT_TRUE(SameBits(a.objects[i].X_WO, b.objects[i].X_WO)) << a.objects[i].name;
  }
  EXPECT_EQ(SceneSpecToYaml(a), SceneSpecToYaml(b));
}

// How deep mesh `a` reaches into the closed mesh of `b`: the largest distance from b's surface of
// the points of a inside b, over a's vertices, points every 0.5 mm along its edges and 20000
// surface samples.
double Depth(const core::TriangleMesh& a, const core::AabbTree& b, core::Rng& rng) {
  const Eigen::AlignedBox3d box = b.mesh().Bounds();
  double depth = 0.0;
  auto visit = [&](const Eigen::Vector3d& p) {
    if (box.contains(p) && b.Contains(p)) depth = std::max(depth, b.ClosestPoint(p).distance);
  };
  for (Eigen::Index v = 0; v < a.vertices.cols(); ++v) visit(a.vertices.col(v));
  for (Eigen::Index f = 0; f < a.faces.cols(); ++f)
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d p = a.vertices.col(a.faces(e, f)),
                            q = a.vertices.col(a.faces((e + 1) % 3, f));
      const int n = static_cast<int>(std::ceil((q - p).norm() / 0.0005));
      for (int k = 1; k < n; ++k) visit(p + (q - p) * (static_cast<double>(k) / n));
    }
  const Eigen::Matrix3Xd s = core::SampleSurface(a, 20000, rng);
  for (Eigen::Index k = 0; k < s.cols(); ++k) visit(s.col(k));
  return depth;
}

TEST(scenes_Settle, SameSeedBitIdenticalInAnyThread) {
  const SceneSpec a = Settled(3), b = Settled(3);
  ASSERT_EQ(a.objects.size(), 5u);
  EXPECT_EQ(a.name, "settled-3");
  EXPECT_EQ(a.source, "generated/settled-3");
  ExpectIdentical(a, b);
  // Two at once on other threads: no state shared between runs (Bullet's worlds are per call).
  SceneSpec c, d;
  std::thread t1([&] { c = Settled(3); }), t2([&] { d = Settled(3); });
  t1.join();
  t2.join();
  ExpectIdentical(a, c);
  ExpectIdentical(a, d);
  const SceneSpec other = Settled(4);
  EXPECT_FALSE(SameBits(a.objects[0].X_WO, other.objects[0].X_WO));
}

TEST(scenes_Settle, ObjectsRestApartAndStayPutWhenSimulatedAgain) {
  const bool have_meshes = !SettledTabletopOptions{}.mesh_dir.empty() &&
                           fs::is_directory(SettledTabletopOptions{}.mesh_dir);
  int objects = 0, meshes = 0, not_upright = 0, on_objects = 0;
  double deepest = 0.0, highest_rest = 0.0, largest_move = 0.0, largest_turn = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneSpec spec = Settled(static_cast<std::uint64_t>(seed));
    ASSERT_EQ(spec.objects.size(), 5u);
    // Written out and read back: the same scene (angles to 1e-9 degrees).
    const auto reread = ParseSceneSpec(SceneSpecToYaml(spec), "settled.yaml", ".");
    ASSERT_TRUE(reread.ok()) << reread.status().message();
    const Scene scene = Compile(spec), again = Compile(reread.value());
    ASSERT_EQ(again.objects.size(), scene.objects.size());
    const double top = -scene.support_plane->d;
    std::vector<core::AabbTree> trees;
    for (const SceneObject& o : scene.objects) trees.emplace_back(o.mesh);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const SceneObject& o = scene.objects[i];
      SCOPED_TRACE(o.name);
      ++objects;
      meshes += o.shape == Shape::kMesh;
      EXPECT_LT((again.objects[i].mesh.vertices - o.mesh.vertices).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_TRUE(o.mesh.IsWatertight());
      // Upright: the object's z axis within 5 degrees of the world's.
      not_upright += o.X_WO.linear()(2, 2) < std::cos(5 * M_PI / 180);
      // Its lowest point on the table top, or on another object, within 2 mm.
      Eigen::Index low = 0;
      o.mesh.vertices.row(2).minCoeff(&low);
      const Eigen::Vector3d p = o.mesh.vertices.col(low);
      double gap = std::abs(p.z() - top);
      if (gap > 0.002) {
        ++on_objects;
        for (std::size_t j = 0; j < trees.size(); ++j)
          if (j != i) gap = std::min(gap, trees[j].ClosestPoint(p).distance);
      }
      highest_rest = std::max(highest_rest, gap);
      EXPECT_LE(gap, 0.002) << "lowest point " << p.transpose();
      EXPECT_GE(p.z(), top - 0.001) << "through the table";
    }
    core::Rng rng(static_cast<std::uint64_t>(seed), 9);
    for (std::size_t i = 0; i < trees.size(); ++i)
      for (std::size_t j = 0; j < trees.size(); ++j) {
        if (i == j || !scene.objects[i].mesh.Bounds().intersects(scene.objects[j].mesh.Bounds()))
          continue;
        const double d = Depth(scene.objects[i].mesh, trees[j], rng);
        deepest = std::max(deepest, d);
        EXPECT_LE(d, 0.001) << scene.objects[i].name << " into " << scene.objects[j].name;
      }
    // Stable: the scene read back, simulated from rest for 1 s.
    const std::vector<core::Pose> after = SimulateScene(again, 1.0);
    for (std::size_t i = 0; i < after.size(); ++i) {
      const core::Pose& before = again.objects[i].X_WO;
      const Eigen::Vector3d c_W = again.objects[i].mesh.vertices.rowwise().mean();
      const double move = (after[i] * (before.inverse() * c_W) - c_W).norm();
      const double turn =
          Eigen::AngleAxisd(after[i].linear() * before.linear().transpose()).angle() * 180 / M_PI;
      largest_move = std::max(largest_move, move);
      largest_turn = std::max(largest_turn, turn);
      EXPECT_LE(move, 0.001) << again.objects[i].name;
      EXPECT_LE(turn, 1.0) << again.objects[i].name;
    }
  }
  std::cout << kSeeds << " settled scenes, " << objects << " objects: " << meshes << " meshes, "
            << not_upright << " not upright, " << on_objects
            << " lowest point off the table; deepest interpenetration " << deepest * 1000
            << " mm, farthest lowest point from its support " << highest_rest * 1000
            << " mm; simulated again 1 s: moved <= " << largest_move * 1000
            << " mm, turned <= " << largest_turn << " deg\n";
  // Settling is what lets objects lie on their sides: some do.
  EXPECT_GE(not_upright, objects / 10);
  if (have_meshes) {
    EXPECT_GE(meshes, objects / 10);
  }
}

TEST(scenes_Settle, WithoutAMeshFolderPrimitivesOnly) {
  SettledTabletopOptions options;
  options.objects = 4;
  options.mesh_dir = fs::path(S2G_SOURCE_DIR) / "no_such_folder";
  const SceneSpec a = Settled(11, options), b = Settled(11, options);
  ASSERT_EQ(a.objects.size(), 4u);
  ExpectIdentical(a, b);
  for (const ObjectSpec& o : a.objects) EXPECT_NE(o.shape, Shape::kMesh) << o.name;
  EXPECT_EQ(a.name, "settled-11-n4");
}

TEST(scenes_Settle, ReachableByNameAndBadNamesAreNamed) {
  const auto by_name = LoadSceneSpec("generated/settled-3");
  ASSERT_TRUE(by_name.ok()) << by_name.status().message();
  ExpectIdentical(by_name.value(), Settled(3));
  const auto three = LoadSceneSpec("generated/settled-3-n3");
  ASSERT_TRUE(three.ok()) << three.status().message();
  EXPECT_EQ(three.value().objects.size(), 3u);
  EXPECT_EQ(three.value().source, "generated/settled-3-n3");
  struct Bad {
    std::string name, expect;
  };
  for (const Bad& bad : std::vector<Bad>{
           {"generated/settled-", "the seed ''"},
           {"generated/settled-x3", "the seed 'x3'"},
           {"generated/settled-3-4", "the seed '3-4'"},
           {"generated/settled-18446744073709551616", "the seed '18446744073709551616'"},
           {"generated/settled-3-n0", "the object count 'n0' is not n1..n20"},
           {"generated/settled-3-n21", "the object count 'n21'"},
           {"generated/settled-3-n", "the object count 'n'"},
           {"generated/settled-3-nx", "the object count 'nx'"},
           {"generated/settled-3-n3-n4", "the object count 'n3-n4'"}}) {
    const auto r = LoadSceneSpec(bad.name);
    ASSERT_FALSE(r.ok()) << bad.name;
    EXPECT_NE(r.status().message().find(bad.name + ": " + bad.expect), std::string::npos)
        << r.status().message();
  }
  const auto unknown = LoadSceneSpec("generated/kitchen-3");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("generated/settled-<seed>"), std::string::npos)
      << unknown.status().message();
}

TEST(scenes_Settle, InvalidOptionsFailNamingTheField) {
  SettledTabletopOptions o;
  o.objects = 0;
  auto r = GenerateSettledTabletop(o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("objects must lie in 1..20, got 0"), std::string::npos)
      << r.status().message();
  o = SettledTabletopOptions{};
  o.max_range_m = 0.5;
  r = GenerateSettledTabletop(o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("max_range_m"), std::string::npos) << r.status().message();
  // Valid but impossible: nothing fits in a 1 cm range band; the failure names the scene.
  o = SettledTabletopOptions{};
  o.objects = 1;
  o.max_range_m = 0.81;
  r = GenerateSettledTabletop(o, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("generated/settled-3-n1: only 0 of 1 objects settled in view "
                                      "in 20 drops (refused: 20 no start in view)"),
            std::string::npos)
      << r.status().message();
}

// A mesh folder whose mesh is not a closed surface (it has no volume, so no mass or inertia) fails
// naming the object and the file, rather than throwing.
TEST(scenes_Settle, AnOpenMeshInTheFolderFailsNamingIt) {
  const s2g::testing::TempDir dir("settle_open_mesh");
  std::ofstream(dir / "sheet.obj") << "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";
  SettledTabletopOptions options;
  options.mesh_dir = dir.path();
  const auto r = GenerateSettledTabletop(options, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("generated/settled-1: object 'sheet_"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("sheet.obj' is open: 3 edges border one face only"), std::string::npos)
      << r.status().message();
}

// The stability check above would pass if SimulateScene moved nothing: it drops a box held 5 cm
// above the table onto it, and a box balanced on one edge falls onto a face.
TEST(scenes_Settle, SimulateSceneMovesWhatIsNotAtRest) {
  const auto spec = ParseSceneSpec(
      "name: fall\nsupport: {size: [1.2, 0.8, 0.05], height: 0.75}\nobjects:\n"
      "  - {name: held, shape: box, size: [0.1, 0.06, 0.04], pose: {position: [-0.2, 0, 0.82], "
      "rpy_deg: [0, 0, 0]}}\n"
      "  - {name: edge, shape: box, size: [0.1, 0.06, 0.04], pose: {position: [0.2, 0, 0.8013], "
      "rpy_deg: [0, 50, 0]}}\n",
      "fall.yaml", ".");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const Scene scene = Compile(spec.value());
  const std::vector<core::Pose> after = SimulateScene(scene, 1.0);
  ASSERT_EQ(after.size(), 2u);
  EXPECT_NEAR(after[0].translation().z(), 0.77,
              0.0005);  // resting on its 4 cm face: centre 2 cm up
  EXPECT_NEAR(after[0].translation().x(), -0.2, 0.0005);
  // The box on its edge (its centre of mass 17 mm beside the edge) falls onto a face: one of its
  // axes ends vertical, after turning by more than 20 degrees.
  const Eigen::Matrix3d R = after[1].linear();
  EXPECT_GT(R.row(2).cwiseAbs().maxCoeff(), std::cos(2 * M_PI / 180)) << R;
  EXPECT_GT(Eigen::AngleAxisd(R * scene.objects[1].X_WO.linear().transpose()).angle() * 180 / M_PI,
            20.0);
  EXPECT_THROW(SimulateScene(scene, -1.0), core::Error);
}

}  // namespace
}  // namespace s2g::scenes
