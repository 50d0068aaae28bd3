#include "s2g/sim/plane_noise_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "s2g/core/io.h"
#include "s2g/core/rng.h"
#include "test_paths.h"

namespace s2g::sim {
namespace {
namespace fs = std::filesystem;

// The ideal pinhole of the synthetic scans (Kinect v1 sized: 640x480, f = 580 px).
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kFocalPx = 580.0;
constexpr double kCx = 319.5;
constexpr double kCy = 239.5;

// A tilted plane seen by the pinhole: 1/z = 1.2 + 0.1 a + 1.35 b in the normalized image
// coordinates (a, b), i.e. depths from 0.57 m (bottom row) to 1.56 m (top row), ranges 0.6-1.7 m.
double PlaneDepth(double a, double b) { return 1.0 / (1.2 + 0.1 * a + 1.35 * b); }

// A sensor pose away from the identity, so that the measurement must undo it.
core::Pose SensorPose() {
  return core::LookAt({0.3, -0.9, 1.35}, {0.0, 0.0, 0.8}, Eigen::Vector3d::UnitZ());
}

// An organized scan of the plane in the world frame; `perturb(u, v, p_S)` moves each exact sensor
// frame point (e.g. adds noise along its ray). All pixels are on the plane.
core::PointCloud PlaneScan(
    const std::function<Eigen::Vector3d(int, int, const Eigen::Vector3d&)>& perturb) {
  core::PointCloud cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  cloud.X_WS = SensorPose();
  cloud.xyz.resize(3, kWidth * kHeight);
  cloud.label.assign(static_cast<std::size_t>(kWidth) * kHeight, core::kLabelSupport);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const double a = (u - kCx) / kFocalPx, b = (v - kCy) / kFocalPx;
      const Eigen::Vector3d p_S = PlaneDepth(a, b) * Eigen::Vector3d(a, b, 1.0);
      cloud.xyz.col(v * kWidth + u) = (cloud.X_WS * perturb(u, v, p_S)).cast<float>();
    }
  return cloud;
}

std::vector<char> AllOnPlane(const core::PointCloud& cloud) {
  return std::vector<char>(cloud.size(), 1);
}

// Moves p along its ray by `offset` metres.
Eigen::Vector3d AlongRay(const Eigen::Vector3d& p, double offset) {
  return p + offset * p.normalized();
}

TEST(SimPlaneNoiseStats, GaussianNoiseGivesItsSigmaAndNoCorrelation) {
  constexpr double kSigma = 0.002;
  core::Rng rng(7);
  const core::PointCloud cloud = PlaneScan(
      [&](int, int, const Eigen::Vector3d& p) { return AlongRay(p, rng.Normal(0, kSigma)); });
  const PlaneNoiseStats stats = MeasurePlaneNoise(cloud, AllOnPlane(cloud), PlaneNoiseOptions{});
  ASSERT_TRUE(stats.status.ok()) << stats.status.message();
  EXPECT_EQ(stats.plane_points, cloud.size());
  ASSERT_EQ(stats.bins.size(), 4u);
  for (const auto& bin : stats.bins) {
    EXPECT_TRUE(bin.measured);
    EXPECT_GT(bin.points, 20000u) << bin.range.min_m;
    EXPECT_GT(bin.fit_inliers, bin.points * 99 / 100);
    EXPECT_NEAR(bin.sigma_m, kSigma, 0.025 * kSigma) << bin.range.min_m;
    EXPECT_NEAR(bin.median_m, 0.0, 0.05 * kSigma) << bin.range.min_m;
  }
  ASSERT_EQ(stats.correlations.size(), 4u);
  for (const auto& corr : stats.correlations) {
    EXPECT_GT(corr.pairs, 30000u) << corr.lag;
    EXPECT_NEAR(corr.correlation, 0.0, 0.02) << corr.lag;
  }
}

TEST(SimPlaneNoiseStats, RoundedDepthsGiveTheStepAndLevelCount) {
  constexpr double kStep = 0.003;
  const core::PointCloud cloud = PlaneScan([&](int, int, const Eigen::Vector3d& p) {
    return p * (std::round(p.z() / kStep) * kStep / p.z());  // z rounded, the point kept on its ray
  });
  const PlaneNoiseStats stats = MeasurePlaneNoise(cloud, AllOnPlane(cloud), PlaneNoiseOptions{});
  ASSERT_TRUE(stats.status.ok()) << stats.status.message();
  // Multiples of 3 mm in [0.95, 1.05): 0.951, 0.954, ..., 1.047.
  EXPECT_EQ(stats.depth_levels_m.size(), 33u);
  ASSERT_FALSE(stats.depth_levels_m.empty());
  EXPECT_NEAR(stats.depth_levels_m.front(), 0.951, 1e-6);
  EXPECT_NEAR(stats.depth_levels_m.back(), 1.047, 1e-6);
  EXPECT_NEAR(stats.median_level_gap_m, kStep, 1e-6);
  EXPECT_NEAR(stats.level_spacing_m, kStep, 1e-6);
  EXPECT_GT(stats.depth_window_points, 10000u);
}

TEST(SimPlaneNoiseStats, MovingAverageNoiseGivesItsCorrelation) {
  // Noise along the ray that is the sum of K i.i.d. normals of consecutive columns, scaled to
  // sigma: the correlation at lag L is (K - L) / K, 0 from L = K on.
  constexpr int kK = 8;
  constexpr double kSigma = 0.002;
  core::Rng rng(11);
  std::vector<double> white(static_cast<std::size_t>(kWidth + kK) * kHeight);
  for (double& w : white) w = rng.Normal();
  const core::PointCloud cloud = PlaneScan([&](int u, int v, const Eigen::Vector3d& p) {
    double sum = 0.0;
    for (int k = 0; k < kK; ++k) sum += white[static_cast<std::size_t>(v) * (kWidth + kK) + u + k];
    return AlongRay(p, kSigma * sum / std::sqrt(kK));
  });
  const PlaneNoiseStats stats = MeasurePlaneNoise(cloud, AllOnPlane(cloud), PlaneNoiseOptions{});
  ASSERT_TRUE(stats.status.ok()) << stats.status.message();
  for (const auto& corr : stats.correlations) {
    const double expected = std::max(0.0, double(kK - corr.lag) / kK);
    EXPECT_NEAR(corr.correlation, expected, 0.03) << "lag " << corr.lag;
  }
  for (const auto& bin : stats.bins) EXPECT_NEAR(bin.sigma_m, kSigma, 0.05 * kSigma);
}

TEST(SimPlaneNoiseStats, FewPointsAndMisuse) {
  const core::PointCloud cloud = PlaneScan([](int, int, const Eigen::Vector3d& p) { return p; });
  std::vector<char> few(cloud.size(), 0);
  std::fill(few.begin(), few.begin() + 50, 1);
  const PlaneNoiseStats stats = MeasurePlaneNoise(cloud, few, PlaneNoiseOptions{});
  EXPECT_FALSE(stats.status.ok());
  EXPECT_EQ(stats.plane_points, 50u);

  EXPECT_THROW(MeasurePlaneNoise(cloud, std::vector<char>(10, 1), PlaneNoiseOptions{}),
               core::Error);
  PlaneNoiseOptions bad;
  bad.lags = {0};
  EXPECT_THROW(MeasurePlaneNoise(cloud, AllOnPlane(cloud), bad), core::Error);
  bad = PlaneNoiseOptions{};
  bad.correlation_range = {1.0, 0.8};
  EXPECT_FALSE(bad.Validate().ok());
  const core::PointCloud flat = core::PointCloud::Unorganized(cloud.size());
  EXPECT_THROW(MeasurePlaneNoise(flat, AllOnPlane(flat), PlaneNoiseOptions{}), core::Error);
}

TEST(SimPlaneNoiseStats, RealKinectScansMatchIssue5) {
  const fs::path dir = fs::path(S2G_SHARED_DIR) / "data" / "real" / "mosd-learn";
  if (!fs::exists(dir)) GTEST_SKIP() << "no real scans at " << dir << " (../shared/data absent)";
  const std::vector<int> scans = {0, 10, 22, 33, 44};
  const PlaneNoiseOptions options;
  std::vector<PlaneNoiseStats> all;
  std::cout << std::fixed << std::setprecision(3)
            << "scan     sigma_mm 0.6-0.8 0.8-1.0 1.0-1.2 1.2-1.5 | levels gap_mm mean_mm |"
               " corr L1 L2 L4 L8\n";
  for (int n : scans) {
    const fs::path path = dir / ("learn" + std::to_string(n) + ".pcd");
    auto cloud = core::ReadPcd(path);
    ASSERT_TRUE(cloud.ok()) << cloud.status().message();
    const core::PointCloud& c = cloud.value();
    ASSERT_TRUE(c.has_labels()) << path;
    std::vector<char> table(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) table[i] = c.label[i] >= 1 && c.label[i] <= 9;
    all.push_back(MeasurePlaneNoise(c, table, options));
    const PlaneNoiseStats& s = all.back();
    ASSERT_TRUE(s.status.ok()) << path << ": " << s.status.message();
    std::cout << "learn" << std::setw(2) << n << "          ";
    for (const auto& bin : s.bins) std::cout << std::setw(8) << bin.sigma_m * 1e3;
    std::cout << " | " << std::setw(6) << s.depth_levels_m.size() << std::setw(7)
              << s.median_level_gap_m * 1e3 << std::setw(8) << s.level_spacing_m * 1e3 << " |     ";
    for (const auto& corr : s.correlations) std::cout << std::setw(6) << corr.correlation;
    std::cout << "\n";
  }
  std::cout
      << "issue 5 (range over the 5 scans): 1.58-1.89 1.94-2.32 2.72-3.11 3.3-5.1 | 34 levels,"
         " 3.0 mm | 0.84 0.75 0.61 0.36-0.40\n";

  // Per range bin: the extremes over the 5 scans within 0.1 mm of the issue's.
  const double kIssueSigmaMm[4][2] = {{1.58, 1.89}, {1.94, 2.32}, {2.72, 3.11}, {3.3, 5.1}};
  for (std::size_t b = 0; b < 4; ++b) {
    double lo = 1e9, hi = 0;
    for (const auto& s : all) {
      ASSERT_TRUE(s.bins[b].measured);
      EXPECT_GT(s.bins[b].points, 15000u);
      lo = std::min(lo, s.bins[b].sigma_m * 1e3);
      hi = std::max(hi, s.bins[b].sigma_m * 1e3);
    }
    EXPECT_NEAR(lo, kIssueSigmaMm[b][0], 0.1) << "bin " << b;
    EXPECT_NEAR(hi, kIssueSigmaMm[b][1], 0.1) << "bin " << b;
  }
  // Depth levels: the issue counts 34, 3.0 mm apart. The driver rounds depths to whole mm, so the
  // levels are whole mm 2 or 3 apart (the disparity step at 1 m is 2.88 mm). We count 35 in
  // [0.95, 1.05): the 35th is the level at exactly 950 mm on the window's edge, which a test of the
  // float z against 0.95 (0.95f < 0.95) drops, probably how the issue got 34.
  for (const auto& s : all) {
    ASSERT_EQ(s.depth_levels_m.size(), 35u);
    EXPECT_NEAR(s.depth_levels_m.front(), 0.950, 1e-9);
    EXPECT_NEAR(s.median_level_gap_m, 0.003, 1e-9);
    EXPECT_NEAR(s.level_spacing_m, 0.00288, 0.00002);
    EXPECT_GT(s.depth_window_points, 5000u);
  }
  // Correlations: lags 1, 2, 4 within 0.05 of the issue's figure in every scan and 0.015 on
  // average; lag 8 within 0.08 of the issue's 0.36-0.40 in every scan and inside it on average.
  const double kIssueCorr[3] = {0.84, 0.75, 0.61};
  for (std::size_t l = 0; l < 4; ++l) {
    double mean = 0;
    for (const auto& s : all) {
      const auto& corr = s.correlations[l];
      EXPECT_GT(corr.pairs, 20000u);
      if (l < 3) {
        EXPECT_NEAR(corr.correlation, kIssueCorr[l], 0.05) << "lag " << corr.lag;
      } else {
        EXPECT_GT(corr.correlation, 0.36 - 0.08);
        EXPECT_LT(corr.correlation, 0.40 + 0.08);
      }
      mean += corr.correlation / static_cast<double>(all.size());
    }
    if (l < 3) {
      EXPECT_NEAR(mean, kIssueCorr[l], 0.015) << "lag " << options.lags[l];
    } else {
      EXPECT_GT(mean, 0.36);
      EXPECT_LT(mean, 0.40);
    }
  }
}

}  // namespace
}  // namespace s2g::sim
