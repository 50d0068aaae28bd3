// Terrains (`shape: terrain`, the vermiculite pit of the supervised-modeling paper's example 2): a
// seeded height field of the requested RMS and correlation length, closed into a watertight solid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <string>

#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/scenes/scene.h"

namespace s2g::scenes {
namespace {

constexpr double kAmplitude = 0.02, kGrain = 0.04;

Scene PitScene(int seed, const std::string& rpy = "[0, 0, 0]") {
  const std::string yaml = "name: pit\nobjects:\n  - {name: pit, shape: terrain, size: [2.0, 1.6], amplitude: 0.02, grain: 0.04, seed: " +
                           std::to_string(seed) + ", pose: {position: [1.0, 0.5, 0.2], rpy_deg: " + rpy + "}}\n";
  auto spec = ParseSceneSpec(yaml, "pit.yaml", ".");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return CompileScene(spec.value()).value();
}

TEST(scenes_Terrain, ParsesAndCompilesToAWatertightSolidWithPartZero) {
  const Scene s = PitScene(7);
  ASSERT_EQ(s.objects.size(), 1u);
  const SceneObject& pit = s.objects[0];
  EXPECT_EQ(pit.shape, Shape::kTerrain);
  EXPECT_EQ(ShapeName(pit.shape), "terrain");
  ASSERT_TRUE(pit.terrain.has_value());
  // 4 grid points per grain: 201 x 161 over 2.0 x 1.6 m.
  EXPECT_EQ(pit.terrain->z.rows(), 201);
  EXPECT_EQ(pit.terrain->z.cols(), 161);
  EXPECT_TRUE(pit.mesh.IsWatertight());
  EXPECT_TRUE(std::holds_alternative<std::monostate>(pit.primitive));
  for (auto p : pit.face_part) ASSERT_EQ(p, 0u);
  EXPECT_EQ(pit.face_part.size(), pit.mesh.num_faces());
  // Volume: the 2.0 x 1.6 m footprint times the mean height above the bottom (the lowest point
  // plus kTerrainDepthM below the mean 0).
  const double depth = -pit.terrain->z.minCoeff() + kTerrainDepthM;
  std::cout << "volume " << pit.mesh.Volume() << " m^3, depth below the mean " << depth << " m\n";
  EXPECT_NEAR(pit.mesh.Volume(), 2.0 * 1.6 * depth, 2.0 * 1.6 * 1e-4);
  const Eigen::AlignedBox3d b = pit.mesh.Bounds();
  EXPECT_NEAR(b.min().x(), 0.0, 1e-12);
  EXPECT_NEAR(b.max().y(), 1.3, 1e-12);
}

TEST(scenes_Terrain, SameSeedSameVerticesOtherSeedOtherHeights) {
  const Scene a = PitScene(7), b = PitScene(7), c = PitScene(8);
  const auto& va = a.objects[0].mesh.vertices;
  ASSERT_EQ(va.cols(), b.objects[0].mesh.vertices.cols());
  EXPECT_EQ(std::memcmp(va.data(), b.objects[0].mesh.vertices.data(), sizeof(double) * va.size()), 0);
  const auto& za = a.objects[0].terrain->z;
  const auto& zc = c.objects[0].terrain->z;
  const double rms_diff = std::sqrt((za - zc).squaredNorm() / static_cast<double>(za.size()));
  std::cout << "RMS difference between seeds 7 and 8: " << rms_diff * 1000 << " mm\n";
  // Independent fields of RMS a differ by sqrt(2) a RMS.
  EXPECT_NEAR(rms_diff, std::sqrt(2.0) * kAmplitude, 0.1 * kAmplitude);
}

// The surface's RMS height, measured through HeightField::At on a 2 mm grid (a quadrature of the
// mesh's top), and its correlation at one grain's distance; At agrees with the mesh (rays cast down).
TEST(scenes_Terrain, RmsHeightIsTheAmplitudeAndCorrelationAtOneGrainIsOneOverE) {
  for (int seed : {7, 8, 9}) {
    SCOPED_TRACE(seed);
    const Scene s = PitScene(seed);
    const SceneObject& pit = s.objects[0];
    const HeightField& h = *pit.terrain;
    constexpr double kStep = 0.002;
    double sum = 0, sum2 = 0, sum_lag = 0, n = 0;
    for (double y = -0.8 + kStep / 2; y < 0.8; y += kStep)
      for (double x = -1.0 + kStep / 2; x < 1.0; x += kStep, ++n) {
        const double z = h.At(x, y);
        sum += z, sum2 += z * z;
        if (x + kGrain < 1.0) sum_lag += z * h.At(x + kGrain, y);
      }
    const double mean = sum / n, rms = std::sqrt(sum2 / n), correlation = sum_lag / sum2 * (2.0 / (2.0 - kGrain));
    const core::AabbTree tree(pit.mesh);
    core::Rng rng(1);
    double max_mesh_error = 0;
    for (int i = 0; i < 2000; ++i) {
      const double x = rng.Uniform(-1.0, 1.0), y = rng.Uniform(-0.8, 0.8);
      const auto hit = tree.Raycast(pit.X_WO * Eigen::Vector3d(x, y, 1.0), -Eigen::Vector3d::UnitZ());
      ASSERT_TRUE(hit.has_value());
      max_mesh_error = std::max(max_mesh_error, std::abs((pit.X_WO.inverse() * hit->point).z() - h.At(x, y)));
    }
    std::cout << "seed " << seed << ": mean " << mean * 1000 << " mm, RMS " << rms * 1000
              << " mm, correlation at one grain " << correlation << " (1/e = " << std::exp(-1.0) << "), At vs mesh "
              << max_mesh_error << " m\n";
    EXPECT_LT(max_mesh_error, 1e-9);
    EXPECT_NEAR(mean, 0.0, 1e-5);
    EXPECT_NEAR(rms, kAmplitude, 1.2e-5);  // 19.992 mm measured: the 2 mm quadrature is 8 um off
    EXPECT_NEAR(correlation, std::exp(-1.0), 0.025);  // 0.366-0.384 measured
  }
}

TEST(scenes_Terrain, AtThrowsOutsideAndMatchesTheGridPoints) {
  const Scene s = PitScene(7);
  const HeightField& h = *s.objects[0].terrain;
  EXPECT_EQ(h.At(-1.0, -0.8), h.z(0, 0));
  EXPECT_EQ(h.At(1.0, 0.8), h.z(200, 160));
  EXPECT_DOUBLE_EQ(h.At(h.x0 + 17 * h.dx, h.y0 + 33 * h.dy), h.z(17, 33));
  EXPECT_THROW(h.At(1.01, 0.0), core::Error);
  EXPECT_THROW(h.At(0.0, -0.81), core::Error);
  ObjectSpec box;
  EXPECT_THROW(TerrainHeights(box), core::Error);
}

}  // namespace
}  // namespace s2g::scenes
