// The autonomous modeller's segments against the PCL peer of issue 6 on the labelled mOSD scans, in
// the same run: a RANSAC support plane (1 cm) and Euclidean clusters of the rest (2 cm, at least 200
// points), the tutorial way. Table and object IoU by eval::ScoreSegmentation for both.
#include <gtest/gtest.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "s2g/core/io.h"
#include "s2g/eval/segmentation_iou.h"
#include "s2g/modeling/autonomous.h"

namespace s2g::modeling {
namespace {
namespace fs = std::filesystem;

// The peer's labels: 1 the plane's inliers, 2.. the clusters, 0 the rest.
std::vector<std::uint32_t> PclPeer(const core::PointCloud& scan) {
  std::vector<std::uint32_t> label(scan.size(), 0);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i)) {
      const Eigen::Vector3f p = scan.xyz.col(static_cast<Eigen::Index>(i));
      cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      where.push_back(i);
    }
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(0.01);
  sac.setMaxIterations(1000);
  sac.setInputCloud(cloud);
  pcl::PointIndices plane;
  pcl::ModelCoefficients coefficients;
  sac.segment(plane, coefficients);
  std::vector<bool> on_plane(cloud->size(), false);
  for (int i : plane.indices) on_plane[static_cast<std::size_t>(i)] = true, label[where[static_cast<std::size_t>(i)]] = 1;
  pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> rest_where;
  for (std::size_t k = 0; k < cloud->size(); ++k)
    if (!on_plane[k]) rest->push_back((*cloud)[k]), rest_where.push_back(where[k]);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(rest);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(200);
  ec.setMaxClusterSize(1000000);
  ec.setSearchMethod(tree);
  ec.setInputCloud(rest);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  std::uint32_t next = 2;
  for (const auto& c : clusters) {
    for (int i : c.indices) label[rest_where[static_cast<std::size_t>(i)]] = next;
    ++next;
  }
  return label;
}

std::vector<std::uint32_t> MosdTruth(const std::vector<std::uint32_t>& label) {
  std::vector<std::uint32_t> out(label.size());
  for (std::size_t i = 0; i < label.size(); ++i)
    out[i] = label[i] == 0 ? 0u : label[i] < 10 ? core::kLabelSupport : label[i] / 10;
  return out;
}

TEST(modeling_Peers, BeatsPclEuclideanClustersOnMosd) {
  const fs::path dir = fs::path(S2G_SHARED_DIR) / "data" / "real" / "mosd-learn";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real scans at " << dir << " (../shared/data absent)";
  struct Row {
    double table = 0, object = 0, seconds = 0;
    int objects = 0;
  } ours, peer;
  int scans = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".pcd") continue;
    const auto cloud = core::ReadPcd(e.path()).value();
    const auto truth = MosdTruth(cloud.label);
    auto t0 = std::chrono::steady_clock::now();
    const ModelingResult r = ModelScan(cloud, AutonomousOptions{});
    ours.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    t0 = std::chrono::steady_clock::now();
    const auto peer_labels = PclPeer(cloud);
    peer.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto [row, labels] : {std::pair{&ours, &r.segments.label}, std::pair{&peer, &peer_labels}}) {
      const auto s = eval::ScoreSegmentation(truth, *labels);
      row->table += s.support_iou;
      for (const auto& [label, iou] : s.object_iou) row->object += iou, ++row->objects;
    }
    ++scans;
  }
  ASSERT_EQ(scans, 11);
  for (auto [name, row] : {std::pair{"s2g", &ours}, std::pair{"pcl_euclidean", &peer}})
    std::cout << "method=" << name << " table_iou=" << row->table / scans << " object_iou=" << row->object / row->objects
              << " s_per_scan=" << row->seconds / scans << "\n";
  EXPECT_GT(ours.object / ours.objects, peer.object / peer.objects);
  EXPECT_GT(ours.table / scans, 0.985);
}

}  // namespace
}  // namespace s2g::modeling
