// The simulated Kinect v1 against real Kinect v1 scans (issue 5): the table of five real mOSD scans
// and a simulated scan of the same geometry (the real table's plane, fitted in the camera frame,
// becomes the simulated table seen from the same distance and angle) must agree in three statistics
// of the table's points, computed from the files at test time with sim::MeasurePlaneNoise:
//  - along-ray robust sigma per range bin within 15% of the real mean;
//  - the number of distinct depth levels in 0.95-1.05 m and their spacing within 20%;
//  - the residual's correlation at 1 and 4 columns within +-0.15.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/core/rng.h"
#include "s2g/sim/plane_noise_stats.h"
#include "s2g/sim/sensor.h"
#include "test_paths.h"

namespace s2g::sim {
namespace {
namespace fs = std::filesystem;

const char* const kScans[] = {"learn0", "learn10", "learn22", "learn33", "learn44"};
constexpr double kTableTopZ = 0.75;  // the simulated table's top, world z

fs::path LearnDir() { return fs::path(S2G_SHARED_DIR) / "data" / "real" / "mosd-learn"; }

bool IsTable(std::uint32_t label) { return label >= 1 && label <= 9; }  // mOSD: 1-9 = the table

// The table's plane in the camera frame, n.p + d = 0 with n towards the camera (d > 0): a least-squares
// plane of the table points, refitted once without points beyond 3 cm.
core::Plane FitTable(const core::PointCloud& c) {
  core::Plane plane;
  double cut = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i) || !IsTable(c.label[i])) continue;
      const Eigen::Vector3d p = c.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
      if (pass > 0 && std::abs(plane.SignedDistance(p)) > cut) continue;
      mean += p, cov += p * p.transpose(), ++n;
    }
    mean /= static_cast<double>(n);
    cov = cov / static_cast<double>(n) - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    plane.normal = es.eigenvectors().col(0);
    plane.d = -plane.normal.dot(mean);
    if (plane.d < 0) plane.normal = -plane.normal, plane.d = -plane.d;
    cut = 0.03;
  }
  return plane;
}

// A large table seen by the sensor as the real one was: camera at the plane's distance above it,
// turned so that the plane's normal in the camera frame is the table's +z.
core::PointCloud SimulateTable(const core::Plane& real, std::uint64_t seed, const std::string& sensor_name = "kinect_v1") {
  const auto spec = scenes::ParseSceneSpec(
      "name: kinect_vs_real\nsupport: {size: [8.0, 8.0, 0.05], height: " + std::to_string(kTableTopZ) +
          "}\nobjects: []\n",
      "kinect_vs_real.yaml", ".");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  const auto scene = scenes::CompileScene(spec.value()).value();
  core::Pose X_WS = core::Pose::Identity();
  X_WS.linear() = Eigen::Quaterniond::FromTwoVectors(real.normal, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WS.translation() = Eigen::Vector3d(0, 0, kTableTopZ + real.d);
  const SceneRaycaster rc(scene);
  auto sensor = MakeSensor(sensor_name);
  EXPECT_TRUE(sensor.ok()) << sensor.status().message();
  ScanOptions o;
  o.seed = seed;
  return ScanScene(scene, rc, *sensor.value(), X_WS, o).cloud;
}

PlaneNoiseStats Measure(const core::PointCloud& c) {
  std::vector<char> on(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) on[i] = IsTable(c.label[i]) ? 1 : 0;
  const auto s = MeasurePlaneNoise(c, on, PlaneNoiseOptions{});
  EXPECT_TRUE(s.status.ok()) << s.status.message();
  return s;
}

struct Summary {
  std::vector<double> sigma_mm;  // per range bin
  double levels = 0, spacing_mm = 0;
  std::vector<double> correlation;  // per lag
  void Add(const PlaneNoiseStats& s, double w) {
    sigma_mm.resize(s.bins.size()), correlation.resize(s.correlations.size());
    for (std::size_t b = 0; b < s.bins.size(); ++b) sigma_mm[b] += w * s.bins[b].sigma_m * 1000;
    levels += w * static_cast<double>(s.depth_levels_m.size());
    spacing_mm += w * s.median_level_gap_m * 1000;
    for (std::size_t k = 0; k < s.correlations.size(); ++k) correlation[k] += w * s.correlations[k].correlation;
  }
  std::string Text() const {
    std::ostringstream o;
    o << std::fixed << std::setprecision(2) << "sigma mm";
    for (double x : sigma_mm) o << " " << x;
    o << " | levels " << levels << " spacing " << spacing_mm << " mm | corr";
    for (double x : correlation) o << " " << x;
    return o.str();
  }
};

TEST(sim_KinectVsReal, TableStatisticsMatchRealKinectScans) {
  if (!fs::is_directory(LearnDir())) GTEST_SKIP() << "no real scans at " << LearnDir() << " (../shared/data absent)";
  Summary real, simulated;
  const double w = 1.0 / std::size(kScans);
  std::uint64_t seed = 1;
  for (const char* name : kScans) {
    auto cloud = core::ReadPcd(LearnDir() / (std::string(name) + ".pcd"));
    ASSERT_TRUE(cloud.ok()) << cloud.status().message();
    const core::Plane plane = FitTable(cloud.value());
    const auto r = Measure(cloud.value());
    const auto s = Measure(SimulateTable(plane, seed++));
    real.Add(r, w);
    simulated.Add(s, w);
    Summary one_r, one_s;
    one_r.Add(r, 1), one_s.Add(s, 1);
    std::cout << name << " table at " << std::setprecision(3) << plane.d << " m, "
              << std::acos(std::abs(plane.normal.z())) * 180 / M_PI << " deg from the optical axis\n  real: "
              << one_r.Text() << "\n  sim:  " << one_s.Text() << "\n";
  }
  std::cout << "mean real: " << real.Text() << "\nmean sim:  " << simulated.Text() << "\n";
  for (std::size_t b = 0; b < real.sigma_mm.size(); ++b)
    EXPECT_NEAR(simulated.sigma_mm[b], real.sigma_mm[b], 0.15 * real.sigma_mm[b]) << "range bin " << b;
  EXPECT_NEAR(simulated.levels, real.levels, 0.2 * real.levels);
  EXPECT_NEAR(simulated.spacing_mm, real.spacing_mm, 0.2 * real.spacing_mm);
  const PlaneNoiseOptions defaults;
  for (std::size_t k = 0; k < defaults.lags.size(); ++k)
    if (defaults.lags[k] == 1 || defaults.lags[k] == 4) {
      EXPECT_NEAR(simulated.correlation[k], real.correlation[k], 0.15) << "lag " << defaults.lags[k];
    }
}

// The stereo preset against the shared real stereo scan (PCL's table_scene_mug_stereo_textured: a
// 9 cm, 1/16 px stereo camera, not known to be a STOC): its table, found as the largest plane
// (RANSAC, 1 cm), against a simulated table of the same geometry seen by `stoc`. Measured: sigma
// 1.23 / 1.84 mm real against 1.29 / 1.87 simulated at 0.8-1.0 / 1.0-1.2 m; correlation at 1 / 2 /
// 4 / 8 columns 0.91 / 0.85 / 0.74 / 0.46 against 0.89 / 0.84 / 0.71 / 0.48.
TEST(sim_StereoVsReal, TableStatisticsMatchTheRealStereoScan) {
  const fs::path file = fs::path(S2G_SHARED_DIR) / "data" / "real" / "table_scene_mug_stereo_textured.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << "no real stereo scan at " << file << " (../shared/data absent)";
  auto read = core::ReadPcd(file);
  ASSERT_TRUE(read.ok()) << read.status().message();
  core::PointCloud real = std::move(read).value();
  // The points are in the camera frame; the file's VIEWPOINT (a half turn about x) is PCL's display
  // convention, not the camera pose.
  real.X_WS = core::Pose::Identity();
  std::vector<int> valid;
  for (std::size_t i = 0; i < real.size(); ++i)
    if (real.valid(i)) valid.push_back(static_cast<int>(i));
  core::Rng rng(1);
  core::Plane table;
  std::size_t best = 0;
  auto inlier = [&](const core::Plane& p, int i) { return std::abs(p.SignedDistance(real.xyz.col(i).cast<double>())) < 0.01; };
  for (int it = 0; it < 300; ++it) {
    Eigen::Vector3d q[3];
    for (auto& x : q) x = real.xyz.col(valid[rng.UniformInt(valid.size())]).cast<double>();
    const Eigen::Vector3d n = (q[1] - q[0]).cross(q[2] - q[0]);
    if (n.norm() < 1e-9) continue;
    const core::Plane p{n.normalized(), -n.normalized().dot(q[0])};
    std::size_t count = 0;
    for (int i : valid) count += inlier(p, i);
    if (count > best) best = count, table = p;
  }
  if (table.d < 0) table.normal = -table.normal, table.d = -table.d;
  std::vector<char> on(real.size(), 0);
  for (int i : valid) on[static_cast<std::size_t>(i)] = inlier(table, i) ? 1 : 0;
  const auto r = MeasurePlaneNoise(real, on, PlaneNoiseOptions{});
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const core::PointCloud sim = SimulateTable(table, 1, "stoc");
  const auto s = Measure(sim);
  Summary one_r, one_s;
  one_r.Add(r, 1), one_s.Add(s, 1);
  std::cout << "stereo table at " << table.d << " m (" << best << " points)\n  real: " << one_r.Text()
            << "\n  sim:  " << one_s.Text() << "\n";
  for (std::size_t b = 0; b < r.bins.size(); ++b) {
    if (!r.bins[b].measured || !s.bins[b].measured) continue;  // stoc starts at 0.8 m, the real table ends at 1.2 m
    EXPECT_NEAR(s.bins[b].sigma_m, r.bins[b].sigma_m, 0.1 * r.bins[b].sigma_m) << "range bin " << b;
  }
  EXPECT_TRUE(r.bins[1].measured && s.bins[1].measured && r.bins[2].measured && s.bins[2].measured);
  for (std::size_t k = 0; k < r.correlations.size(); ++k)
    EXPECT_NEAR(s.correlations[k].correlation, r.correlations[k].correlation, 0.06) << "lag " << r.correlations[k].lag;
}

}  // namespace
}  // namespace s2g::sim
