#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>
#include <map>
#include <tbb/global_control.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/sim/depth_camera.h"

#include "temp_dir.h"

namespace s2g::sim {
namespace {
using s2g::testing::Slurp;

// A wall (a large thin box) facing the camera at distance `dist` along +y.
scenes::Scene WallScene(double dist) {
  auto spec = scenes::ParseSceneSpec(
      "name: wall\nobjects:\n  - {name: wall, shape: box, size: [4.0, 0.02, 4.0], pose: {position: [0, " +
          std::to_string(dist + 0.01) + ", 0]}}\nsensor: {model: kinect_v1, position: [0, 0, 0], look_at: [0, 1, 0]}\n",
      "wall.yaml", ".");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  auto scene = scenes::CompileScene(spec.value());
  EXPECT_TRUE(scene.ok()) << scene.status().message();
  return scene.value();
}

// Standard deviation of the depth residual of a scanned plane at `dist`, from a least-squares plane fit
// of the central pixels (the noise model is defined on depth z, which is y here).
double PlaneResidualSigma(double dist, std::uint64_t seed) {
  const auto scene = WallScene(dist);
  const SceneRaycaster rc(scene);
  ScanOptions opts;
  opts.seed = seed;
  const auto scan = ScanScene(scene, rc, KinectV1(), core::LookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}), opts);
  std::vector<Eigen::Vector3d> pts;
  for (int v = 140; v < 340; ++v)
    for (int u = 220; u < 420; ++u) {
      const auto i = static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u);
      if (scan.cloud.valid(i)) pts.push_back(scan.cloud.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
    }
  EXPECT_GT(pts.size(), 39000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov / static_cast<double>(pts.size()));
  return std::sqrt(es.eigenvalues()[0]);
}

// The numbers: the model gives 1.9 mm at 1 m and 6.1 mm at 2 m; the scanned plane's residual
// must be within 15% of it.
struct NoiseCase {
  double distance_m, model_sigma_m;
};
class sim_KinectPlaneNoise : public ::testing::TestWithParam<NoiseCase> {};

TEST_P(sim_KinectPlaneNoise, ResidualWithin15PercentOfModel) {
  const auto [dist, expected_model] = GetParam();
  const double model = KinectV1().AxialSigma(dist);
  EXPECT_NEAR(model, expected_model, 0.00002);
  const double sigma = PlaneResidualSigma(dist, 7);
  std::cout << "plane at " << dist << " m: residual sigma " << sigma * 1000 << " mm, model " << model * 1000 << " mm\n";
  EXPECT_NEAR(sigma, model, 0.15 * model) << "sigma " << sigma;
}

INSTANTIATE_TEST_SUITE_P(Distances, sim_KinectPlaneNoise,
                         ::testing::Values(NoiseCase{1.0, 0.00188}, NoiseCase{2.0, 0.00606}));

TEST(sim_KinectNoise, NoNoiseGivesExactPlane) {
  const auto scene = WallScene(1.5);
  const SceneRaycaster rc(scene);
  ScanOptions opts;
  opts.noise = false;
  const auto scan = ScanScene(scene, rc, KinectV1(), core::LookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}), opts);
  double max_err = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i)
    if (scan.cloud.valid(i)) max_err = std::max(max_err, std::abs(scan.cloud.xyz(1, static_cast<Eigen::Index>(i)) - 1.5));
  EXPECT_LT(max_err, 1e-5);
  EXPECT_EQ(scan.returns, 640u * 480u);  // the wall fills the view
}

TEST(sim_DepthCamera, RangeLimitsDropReturns) {
  const auto scene = WallScene(4.5);  // beyond the Kinect's 4 m
  const SceneRaycaster rc(scene);
  const auto scan = ScanScene(scene, rc, KinectV1(), core::LookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}), ScanOptions{});
  EXPECT_EQ(scan.returns, 0u);
}

TEST(sim_DepthCamera, LabelsFollowSceneOrder) {
  auto spec = scenes::LoadSceneSpec("tabletop/box_can");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const auto scene = scenes::CompileScene(spec.value()).value();
  const SceneRaycaster rc(scene);
  const auto scan = ScanScene(scene, rc, KinectV1(), SensorPose(scene.sensor), ScanOptions{});
  std::map<std::uint32_t, int> count;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    ++count[scan.cloud.label[i]];
    if (scan.cloud.label[i] == core::kLabelNone) {
      EXPECT_FALSE(scan.cloud.valid(i));
    }
  }
  EXPECT_GT(count[1], 50000);  // the table
  EXPECT_GT(count[2], 1000);   // the can
  EXPECT_GT(count[3], 3000);   // the box
  // The can's points lie on its surface (radius 0.033 about its axis) within the noise.
  const auto& can = std::get<core::Cylinder>(scene.objects[0].primitive);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) {
    if (scan.cloud.label[i] != 2) continue;
    const Eigen::Vector3d p = scan.cloud.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
    const Eigen::Vector3d d = p - can.center;
    const double r = (d - d.dot(can.axis) * can.axis).norm();
    if (std::abs(d.dot(can.axis)) < can.height / 2 - 0.005) { sum += r; ++n; }
  }
  ASSERT_GT(n, 500);
  EXPECT_NEAR(sum / n, 0.033, 0.002);
}

TEST(sim_DepthCamera, SameSeedSameBytesAnyThreadCount) {
  const auto scene = scenes::CompileScene(scenes::LoadSceneSpec("tabletop/box_can").value()).value();
  const SceneRaycaster rc(scene);
  const auto dir = std::filesystem::temp_directory_path() / ("s2g_sim_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ScanOptions opts;
  opts.seed = 42;
  const auto X = SensorPose(scene.sensor);
  ASSERT_TRUE(WriteScan(dir / "a.pcd", ScanScene(scene, rc, KinectV1(), X, opts)).ok());
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_TRUE(WriteScan(dir / "b.pcd", ScanScene(scene, rc, KinectV1(), X, opts)).ok());
  }
  opts.seed = 43;
  ASSERT_TRUE(WriteScan(dir / "c.pcd", ScanScene(scene, rc, KinectV1(), X, opts)).ok());
  EXPECT_EQ(Slurp(dir / "a.pcd"), Slurp(dir / "b.pcd"));
  EXPECT_NE(Slurp(dir / "a.pcd"), Slurp(dir / "c.pcd"));
  EXPECT_TRUE(std::filesystem::exists(dir / "a.json"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace s2g::sim
