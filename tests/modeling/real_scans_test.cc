// The autonomous modeller on real scans (issue 6, "Real data"): every scan of ../shared/data/real,
// in its camera frame and without --up, is modeled without failing, and the labelled mOSD scans'
// segments are scored by IoU against their labels, beside two PCL peers (Euclidean clusters, and
// supervoxels with LCCP). Also the up detection on simulated scans, in the
// world frame and in the camera frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "s2g/bench/segmentation_peers.h"
#include "s2g/core/io.h"
#include "s2g/eval/segmentation_iou.h"
#include "s2g/modeling/autonomous.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"
#include "kinect_scan.h"
#include "test_paths.h"

namespace s2g::modeling {
namespace {
namespace fs = std::filesystem;

const fs::path kReal = fs::path(S2G_SHARED_DIR) / "data" / "real";

// Calls f(path, cloud) for every real scan; returns how many there were.
template <class F>
int ForEachRealScan(F&& f) {
  int scans = 0;
  for (const auto& e : fs::recursive_directory_iterator(kReal)) {
    if (e.path().extension() != ".pcd") continue;
    auto cloud = core::ReadPcd(e.path());
    EXPECT_TRUE(cloud.ok()) << cloud.status().message();
    if (!cloud.ok()) continue;
    f(e.path(), cloud.value());
    ++scans;
  }
  return scans;
}

double Degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

// mOSD labels (README beside the scans): 0 no return, 1-9 parts of the table, L >= 20 a part of object
// L / 10. As ScoreSegmentation wants them: 0, 1 the table, 2.. the objects.
std::vector<std::uint32_t> MosdTruth(const std::vector<std::uint32_t>& label) {
  std::vector<std::uint32_t> out(label.size());
  for (std::size_t i = 0; i < label.size(); ++i)
    out[i] = label[i] == 0 ? 0u : label[i] < 10 ? core::kLabelSupport : label[i] / 10;
  return out;
}

TEST(modeling_RealScans, EveryRealScanIsModeledWithoutUp) {
  if (!fs::is_directory(kReal)) GTEST_SKIP() << "no real scans at " << kReal << " (../shared/data absent)";
  const int scans = ForEachRealScan([](const fs::path& path, const core::PointCloud& cloud) {
    const ModelingResult r = ModelScan(cloud, AutonomousOptions{});
    ASSERT_TRUE(r.status.ok()) << path << ": " << r.status.message();
    EXPECT_EQ(r.world.derived.up_source, "detected");
    EXPECT_EQ(r.world.support_planes.size(), 1u) << path;  // a tabletop each: no shelf found
    // The support's normal is the detected up to within the support fit's tilt.
    const double off = Degrees(r.world.support_planes[0].plane.plane.normal, r.world.derived.up);
    EXPECT_LT(off, 1.0) << path;  // at most 0.67 deg measured (the stereo mug)
    std::cout << path.filename().string() << ": support " << off << " deg from the detected up, up "
              << r.world.derived.up_from_image_up_deg
              << " deg from the image's up, " << r.world.objects.size() << " objects, " << r.seconds << " s\n";
  });
  EXPECT_EQ(scans, 12);  // 11 mOSD learn scans and the PCL stereo mug
}

// The same scans without their image grid (as an unorganized PCD holds them): verified in the
// occupancy grid, and what no primitive explains triangulated by greedy projection. Measured: as many
// objects as from the organized scans on all 12, small remainders triangulated on learn22 and learn36.
TEST(modeling_RealScans, UnorganizedCopiesAreModeledToo) {
  if (!fs::is_directory(kReal)) GTEST_SKIP() << "no real scans at " << kReal << " (../shared/data absent)";
  const int scans = ForEachRealScan([](const fs::path& path, const core::PointCloud& cloud) {
    const ModelingResult organized = ModelScan(cloud, AutonomousOptions{});
    const ModelingResult r = ModelScan(testing::Unorganized(cloud), AutonomousOptions{});
    ASSERT_TRUE(r.status.ok()) << path << ": " << r.status.message();
    std::size_t faces = 0, remainder_faces = 0;
    for (const auto& o : r.world.objects) {
      faces += o.mesh.num_faces();
      for (const auto& part : o.remainder) remainder_faces += part.faces;
    }
    std::cout << path.filename().string() << " unorganized: " << r.world.objects.size() << " objects ("
              << organized.world.objects.size() << " organized), " << faces << " faces, " << remainder_faces
              << " of them remainders, " << r.seconds << " s\n";
    EXPECT_GT(faces, 0u) << path;
    EXPECT_EQ(r.world.objects.size(), organized.world.objects.size()) << path;  // equal on all 12 measured
  });
  EXPECT_EQ(scans, 12);
}

// Our segments, and beside them issue 6's two PCL peers on the same scans, each after a RANSAC
// support plane (1 cm): Euclidean clusters, and supervoxels merged by LCCP.
TEST(modeling_RealScans, MosdSegmentsAgainstTheirLabelsAndThePclPeers) {
  const fs::path dir = kReal / "mosd-learn";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real scans at " << dir << " (../shared/data absent)";
  struct Row {
    double table = 0, table_min = 1, object = 0;
    int objects = 0;
  } ours, peer, lccp;
  int scans = 0;
  // The model types against the scene category (README beside the scans): learn 0-16 boxes, 17-24
  // stacked boxes, 25-32 occluded objects (boxes and cylinders), 33-44 cylindric objects.
  int right_type = 0, typed = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".pcd") continue;
    auto cloud = core::ReadPcd(e.path());
    ASSERT_TRUE(cloud.ok()) << cloud.status().message();
    ASSERT_TRUE(cloud.value().has_labels()) << e.path();
    const ModelingResult r = ModelScan(cloud.value(), AutonomousOptions{});
    ASSERT_TRUE(r.status.ok()) << e.path() << ": " << r.status.message();
    const auto truth = MosdTruth(cloud.value().label);
    const int number = std::stoi(e.path().stem().string().substr(std::string("learn").size()));
    if (number <= 24 || number >= 33) {
      std::ostringstream types;
      for (const auto& o : r.world.objects) {
        const bool right = number <= 24 ? o.type() == "box" : o.type() == "cylinder" || o.type() == "rotational";
        right_type += right, ++typed;
        types << " " << o.type();
      }
      std::cout << e.path().filename().string() << ": models" << types.str() << "\n";
    }
    const auto peer_labels = bench::PclEuclideanSegments(cloud.value());
    const auto lccp_labels = bench::PclLccpSegments(cloud.value());
    for (auto [row, labels] :
         {std::pair{&ours, &r.segments.label}, std::pair{&peer, &peer_labels}, std::pair{&lccp, &lccp_labels}}) {
      const eval::SegmentationIoU s = eval::ScoreSegmentation(truth, *labels);
      row->table += s.support_iou;
      row->table_min = std::min(row->table_min, s.support_iou);
      for (const auto& [label, iou] : s.object_iou) row->object += iou, ++row->objects;
      if (row != &ours) continue;
      std::ostringstream line;
      line << std::fixed << std::setprecision(3) << e.path().filename().string() << ": table IoU " << s.support_iou
           << ", objects";
      for (const auto& [label, iou] : s.object_iou) line << " " << iou;
      std::cout << line.str() << "\n";
    }
    ++scans;
  }
  ASSERT_EQ(scans, 11);
  for (auto [name, row] : {std::pair{"s2g", &ours}, std::pair{"pcl_euclidean", &peer}, std::pair{"pcl_lccp", &lccp}})
    std::cout << "method=" << name << " table_iou=" << row->table / scans << " (min " << row->table_min
              << ") object_iou=" << row->object / row->objects << " over " << row->objects << " objects\n";
  // Measured on this release (issue 6's goals are 0.98 and 0.90, above both peers).
  EXPECT_GT(ours.table / scans, 0.985);
  EXPECT_GT(ours.table_min, 0.97);
  EXPECT_GT(ours.object / ours.objects, 0.925);  // 0.932 measured
  EXPECT_GT(ours.object / ours.objects, peer.object / peer.objects);
  EXPECT_GT(ours.object / ours.objects, lccp.object / lccp.objects);
  // Boxes for the box scenes, cylinders or surfaces of revolution for the cylindric ones: all 25 of the
  // objects modeled on them, measured.
  std::cout << "types right for the category: " << right_type << " of " << typed << "\n";
  EXPECT_EQ(right_type, typed);
  EXPECT_GE(typed, 25);
}

// Scans of a simulated tabletop: in the world frame (z up) and moved into the camera's own frame, as a
// real camera delivers them (VIEWPOINT identity). Up is detected in both.
TEST(modeling_DetectUp, FindsTheTableInWorldAndCameraFrames) {
  const auto scene = testing::BuiltInScene("tabletop/mixed");
  const core::Pose X_WS = sim::SensorPose(scene.sensor);
  const core::PointCloud cloud = testing::KinectScan(scene, 0);
  const ModelingResult world = ModelScan(cloud, AutonomousOptions{});
  ASSERT_TRUE(world.status.ok()) << world.status.message();
  std::cout << "world frame: up " << Degrees(world.world.derived.up, Eigen::Vector3d::UnitZ()) << " deg off\n";
  EXPECT_LT(Degrees(world.world.derived.up, Eigen::Vector3d::UnitZ()), 0.3);  // 0.17 measured

  core::PointCloud camera = cloud;
  camera.xyz = (X_WS.inverse().cast<float>() * cloud.xyz.colwise().homogeneous()).eval();
  camera.X_WS = core::Pose::Identity();
  const ModelingResult cam = ModelScan(camera, AutonomousOptions{});
  ASSERT_TRUE(cam.status.ok()) << cam.status.message();
  const Eigen::Vector3d up_S = X_WS.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::cout << "camera frame: up " << Degrees(cam.world.derived.up, up_S) << " deg off\n";
  EXPECT_LT(Degrees(cam.world.derived.up, up_S), 0.3);
  EXPECT_EQ(cam.world.objects.size(), world.world.objects.size());
}

TEST(modeling_DetectUp, CloudWithoutAPlaneSaysSo) {
  core::PointCloud c = core::PointCloud::Unorganized(3000);
  core::Rng rng(7, 0);
  for (Eigen::Index i = 0; i < c.xyz.cols(); ++i) {  // points filling a 2 m cube: no plane holds 5% of them
    const double z = rng.Uniform(1, 3), y = rng.Uniform(-1, 1), x = rng.Uniform(-1, 1);  // z first: as GCC drew them
    c.xyz.col(i) = Eigen::Vector3d(x, y, z).cast<float>();
  }
  const ModelingResult r = ModelScan(c, AutonomousOptions{});  // a valid cloud, no scene: an empty model that says why
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(r.world.objects.empty());
  EXPECT_TRUE(r.world.support_planes.empty());
  EXPECT_NE(r.world.empty_reason.find("up cannot be detected"), std::string::npos) << r.world.empty_reason;
}

}  // namespace
}  // namespace s2g::modeling
