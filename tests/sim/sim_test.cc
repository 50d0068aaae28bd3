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
#include "s2g/sim/sensor.h"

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

std::unique_ptr<Sensor> Kinect() {
  auto s = MakeSensor("kinect_v1");
  EXPECT_TRUE(s.ok()) << s.status().message();
  return std::move(s).value();
}

TEST(sim_KinectNoise, NoNoiseGivesExactPlane) {
  const auto scene = WallScene(1.5);
  const SceneRaycaster rc(scene);
  ScanOptions opts;
  opts.noise = false;
  const auto scan = ScanScene(scene, rc, *Kinect(), core::LookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}), opts);
  double max_err = 0;
  for (std::size_t i = 0; i < scan.cloud.size(); ++i)
    if (scan.cloud.valid(i)) max_err = std::max(max_err, std::abs(scan.cloud.xyz(1, static_cast<Eigen::Index>(i)) - 1.5));
  EXPECT_LT(max_err, 1e-5);
  EXPECT_EQ(scan.returns, 640u * 480u);  // the wall fills the view
}

TEST(sim_DepthCamera, RangeLimitsDropReturns) {
  const auto scene = WallScene(4.5);  // beyond the Kinect's 4 m
  const SceneRaycaster rc(scene);
  const auto scan = ScanScene(scene, rc, *Kinect(), core::LookAt({0, 0, 0}, {0, 1, 0}, {0, 0, 1}), ScanOptions{});
  EXPECT_EQ(scan.returns, 0u);
}

TEST(sim_DepthCamera, LabelsFollowSceneOrder) {
  auto spec = scenes::LoadSceneSpec("tabletop/box_can");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  const auto scene = scenes::CompileScene(spec.value()).value();
  const SceneRaycaster rc(scene);
  const auto scan = ScanScene(scene, rc, *Kinect(), SensorPose(scene.sensor), ScanOptions{});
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

// Every sensor preset: the same seed gives byte-identical scans with one thread and with all of
// them, and another seed differs.
TEST(sim_Sensors, EveryPresetSameSeedSameBytesAnyThreadCount) {
  const auto scene = scenes::CompileScene(scenes::LoadSceneSpec("tabletop/box_can").value()).value();
  const SceneRaycaster rc(scene);
  const auto dir = std::filesystem::temp_directory_path() / ("s2g_sim_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto X = SensorPose(scene.sensor);
  const auto presets = SensorPresets();
  EXPECT_GE(presets.size(), 2u);
  for (const auto& preset : presets) {
    auto sensor = MakeSensor(preset.name);
    ASSERT_TRUE(sensor.ok()) << sensor.status().message();
    ScanOptions opts;
    opts.seed = 42;
    const auto all = ScanScene(scene, rc, *sensor.value(), X, opts);
    ASSERT_TRUE(WriteScan(dir / "a.pcd", all).ok());
    {
      const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
      ASSERT_TRUE(WriteScan(dir / "b.pcd", ScanScene(scene, rc, *sensor.value(), X, opts)).ok());
    }
    opts.seed = 43;
    ASSERT_TRUE(WriteScan(dir / "c.pcd", ScanScene(scene, rc, *sensor.value(), X, opts)).ok());
    std::cout << preset.name << ": " << all.returns << " returns of " << all.cloud.size() << "\n";
    EXPECT_GT(all.returns, 1000u) << preset.name;
    EXPECT_EQ(Slurp(dir / "a.pcd"), Slurp(dir / "b.pcd")) << preset.name;
    EXPECT_NE(Slurp(dir / "a.pcd"), Slurp(dir / "c.pcd")) << preset.name;
    EXPECT_TRUE(std::filesystem::exists(dir / "a.json"));
  }
  std::filesystem::remove_all(dir);
}

// A sensor file of one's own (sim::LoadSensor, the fuzz target fuzz_sensor's entry): a preset's text
// with one parameter changed loads with that value, and a wrong kind is named with the file.
TEST(sim_SensorFile, LoadsAPresetFormatFileByPath) {
  const s2g::testing::TempDir dir("sensor_file");
  std::string text = Slurp(SensorPresetDir() / "kinect_v1.yaml");
  const std::string baseline = "baseline_m: 0.075";
  ASSERT_NE(text.find(baseline), std::string::npos);
  text.replace(text.find(baseline), baseline.size(), "baseline_m: 0.09");
  s2g::testing::Spit(dir / "mine.yaml", text);
  auto s = LoadSensor(dir / "mine.yaml", {{"width", "320", "--set width"}});
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s.value()->name(), "kinect_v1");
  std::map<std::string, std::string> values;
  for (const auto& v : s.value()->Info().params) values[v.key] = v.text;
  EXPECT_EQ(values["baseline_m"], "0.089999999999999997");
  EXPECT_EQ(values["width"], "320");

  s2g::testing::Spit(dir / "bad.yaml", "name: x\nkind: sonar\n");
  auto bad = LoadSensor(dir / "bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), (dir / "bad.yaml").string() +
                                        ": unknown sensor kind 'sonar' (valid: structured_light, "
                                        "scanning_laser, time_of_flight, stereo)");
}

}  // namespace
}  // namespace s2g::sim
