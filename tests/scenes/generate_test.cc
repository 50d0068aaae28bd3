// Generated tabletops (issue 6): the same seed gives the same scene; every scene of 100 seeds holds
// 3-6 objects on the table, 3 cm apart or more, wholly in the Kinect's image at 0.8-1.2 m; the names
// "generated/tabletop-<seed>" load and bad seeds fail naming them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "s2g/core/mesh.h"
#include "s2g/scenes/generate.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes {
namespace {

constexpr int kSeeds = 100;

// The kinect_v1 preset's image (sim/sensors/kinect_v1.yaml), for an independent check of the view.
constexpr double kFx = 580, kCx = 319.5, kCy = 239.5, kWidth = 640, kHeight = 480;

SceneSpec Generate(std::uint64_t seed) {
  auto spec = GenerateTabletop(TabletopOptions{}, seed);
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return spec.value();
}

// The object kind from its generated name ("box_0" -> "box").
std::string Kind(const std::string& name) { return name.substr(0, name.find('_')); }

TEST(scenes_Generate, SameSeedSameSceneOtherSeedOtherScene) {
  const SceneSpec a = Generate(7), b = Generate(7), c = Generate(8);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  EXPECT_EQ(a.name, "tabletop-7");
  EXPECT_EQ(a.source, "generated/tabletop-7");
  EXPECT_EQ(a.sensor.position, b.sensor.position);
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].name, b.objects[i].name);
    EXPECT_EQ(a.objects[i].position_xy, b.objects[i].position_xy);
    EXPECT_EQ(a.objects[i].yaw_deg, b.objects[i].yaw_deg);
    EXPECT_EQ(a.objects[i].size, b.objects[i].size);
    EXPECT_EQ(a.objects[i].radius, b.objects[i].radius);
    EXPECT_EQ(a.objects[i].profile, b.objects[i].profile);
  }
  EXPECT_NE(a.sensor.position, c.sensor.position);
  EXPECT_NE(a.objects[0].position_xy, c.objects[0].position_xy);
}

// The same seed gives the same scene whatever compiler built the program: every draw is sequenced
// (C++ leaves the order of a call's arguments unspecified; GCC and clang took two draws as one call's
// arguments in opposite orders, so clang's builds generated and settled other scenes). Pinned to what
// the GCC build gave before the draws were sequenced.
TEST(scenes_Generate, EachSeedGivesItsSceneWhateverTheCompiler) {
  const SceneSpec spec = Generate(7);
  const ObjectSpec& o = spec.objects.at(0);
  std::printf("seed 7: %s at (%.17g, %.17g), radius %.17g, height %.17g\n", o.name.c_str(), o.position_xy.x(), o.position_xy.y(),
              o.profile.at(1).x(), o.profile.back().y());
  ASSERT_EQ(o.name, "bottle_0");
  // x and y drawn y first; the radius and height height first.
  EXPECT_NEAR(o.position_xy.x(), -0.12512885354322745, 1e-15);
  EXPECT_NEAR(o.position_xy.y(), -0.052200356489834399, 1e-15);
  EXPECT_NEAR(o.profile.at(1).x(), 0.034088270709791958, 1e-15);
  EXPECT_NEAR(o.profile.back().y(), 0.21083482323201524, 1e-15);
}

TEST(scenes_Generate, ObjectsApartOnTheTableInViewAndInRange) {
  std::map<std::string, int> kinds;
  std::map<std::size_t, int> counts;
  double closest_gap = 1, nearest = 10, farthest = 0, least_pitch = 90, most_pitch = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SceneSpec spec = Generate(static_cast<std::uint64_t>(seed));
    const auto compiled = CompileScene(spec);
    ASSERT_TRUE(compiled.ok()) << compiled.status().message();
    const Scene& scene = compiled.value();
    ++counts[scene.objects.size()];
    ASSERT_GE(scene.objects.size(), 3u);
    ASSERT_LE(scene.objects.size(), 6u);
    ASSERT_TRUE(scene.support.has_value());
    const double top = -scene.support_plane->d;
    const Eigen::Vector3d eye = scene.sensor.position;
    const Eigen::Vector3d view = (scene.sensor.look_at - eye).normalized();
    const double pitch = std::asin(-view.z()) * 180 / M_PI;
    least_pitch = std::min(least_pitch, pitch);
    most_pitch = std::max(most_pitch, pitch);
    EXPECT_LT(eye.y(), -scene.support->size.y() / 2) << "the sensor stands in front of the table";
    const core::Pose X_SW = core::LookAt(eye, scene.sensor.look_at, Eigen::Vector3d::UnitZ()).inverse();
    std::vector<core::AabbTree> trees;
    for (const auto& o : scene.objects) {
      SCOPED_TRACE(o.name);
      ++kinds[Kind(o.name)];
      EXPECT_TRUE(o.mesh.IsWatertight());
      const Eigen::AlignedBox3d box = o.mesh.Bounds();
      EXPECT_NEAR(box.min().z(), top, 1e-9);
      EXPECT_LE(box.max().head<2>().cwiseAbs().maxCoeff(), 0.6);
      EXPECT_LE(std::abs(box.min().y()), 0.4);
      EXPECT_LE(std::abs(box.max().y()), 0.4);
      for (Eigen::Index v = 0; v < o.mesh.vertices.cols(); ++v) {
        const Eigen::Vector3d p = o.mesh.vertices.col(v);
        const double range = (p - eye).norm();
        nearest = std::min(nearest, range);
        farthest = std::max(farthest, range);
        const Eigen::Vector3d p_S = X_SW * p;
        ASSERT_GT(p_S.z(), 0);
        const double u = kCx + kFx * p_S.x() / p_S.z(), w = kCy + kFx * p_S.y() / p_S.z();
        ASSERT_TRUE(u >= 0 && u <= kWidth - 1 && w >= 0 && w <= kHeight - 1) << "pixel " << u << ", " << w;
      }
      trees.emplace_back(o.mesh);
    }
    // Gaps: every vertex and 500 surface samples of each object from every other's surface.
    core::Rng rng(static_cast<std::uint64_t>(seed), 1);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& m = scene.objects[i].mesh;
      Eigen::Matrix3Xd pts(3, m.vertices.cols() + 500);
      pts << m.vertices, core::SampleSurface(m, 500, rng);
      for (std::size_t j = 0; j < scene.objects.size(); ++j) {
        if (i == j) continue;
        for (Eigen::Index k = 0; k < pts.cols(); ++k) closest_gap = std::min(closest_gap, trees[j].ClosestPoint(pts.col(k)).distance);
      }
    }
  }
  std::cout << kSeeds << " seeds: objects";
  for (const auto& [n, c] : counts) std::cout << " " << n << ": " << c;
  std::cout << "; kinds";
  for (const auto& [k, c] : kinds) std::cout << " " << k << ": " << c;
  std::cout << "; closest gap " << closest_gap * 1000 << " mm, ranges " << nearest << "-" << farthest
            << " m, looking down " << least_pitch << "-" << most_pitch << " deg\n";
  EXPECT_GE(closest_gap, 0.03 - 1e-4);  // the footprints' gap (the meshes' facets sit inside the circles)
  EXPECT_GE(nearest, 0.8);
  EXPECT_LE(farthest, 1.2);
  EXPECT_GE(least_pitch, 25.0);
  EXPECT_LE(most_pitch, 40.0);
  for (std::size_t n = 3; n <= 6; ++n) EXPECT_GT(counts[n], kSeeds / 8) << n << " objects";
  for (const char* k : {"box", "can", "bowl", "mug", "vase", "bottle"}) EXPECT_GT(kinds[k], kSeeds / 10) << k;
}

TEST(scenes_Generate, ReachableByNameAndBadSeedsAreNamed) {
  const auto by_name = LoadSceneSpec("generated/tabletop-7");
  ASSERT_TRUE(by_name.ok()) << by_name.status().message();
  const SceneSpec direct = Generate(7);
  ASSERT_EQ(by_name.value().objects.size(), direct.objects.size());
  for (std::size_t i = 0; i < direct.objects.size(); ++i)
    EXPECT_EQ(by_name.value().objects[i].position_xy, direct.objects[i].position_xy);
  EXPECT_TRUE(LoadSceneSpec("generated/tabletop-18446744073709551615").ok());
  for (const std::string bad : {"x7", "", "-1", "7a", "1e3", "18446744073709551616", "123456789012345678901"}) {
    const std::string name = "generated/tabletop-" + bad;
    const auto r = LoadSceneSpec(name);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_NE(r.status().message().find(name + ": the seed '" + bad + "'"), std::string::npos) << r.status().message();
  }
  const auto unknown = LoadSceneSpec("generated/kitchen-3");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("generated/kitchen-3: unknown generated scene"), std::string::npos)
      << unknown.status().message();
  // The message for an unknown name says how to ask for a generated scene.
  const auto missing = LoadSceneSpec("tabletop/no_such_scene");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("generated/tabletop-<seed>"), std::string::npos);
}

TEST(scenes_Generate, InvalidOptionsFailNamingTheField) {
  TabletopOptions o;
  o.min_objects = 0;
  auto r = GenerateTabletop(o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("min_objects"), std::string::npos) << r.status().message();
  o = TabletopOptions{};
  o.max_objects = 2;
  EXPECT_FALSE(GenerateTabletop(o, 1).ok());
  o = TabletopOptions{};
  o.min_gap_m = -0.01;
  r = GenerateTabletop(o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("min_gap_m"), std::string::npos) << r.status().message();
  o = TabletopOptions{};
  o.max_range_m = 0.7;
  r = GenerateTabletop(o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("max_range_m"), std::string::npos) << r.status().message();
  // Valid but impossible: no object fits in a 1 cm range band; the failure says so, naming the seed.
  o = TabletopOptions{};
  o.max_range_m = 0.81;
  r = GenerateTabletop(o, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("generated/tabletop-3: no arrangement"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace s2g::scenes
