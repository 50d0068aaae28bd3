// Our Euclidean clustering against PCL's EuclideanClusterExtraction, and our normals against PCL's
// NormalEstimation, on the object points of a simulated tabletop: the same clusters, point for point,
// and the same normals.
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "s2g/modeling/clusters.h"
#include "s2g/modeling/normals.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"
#include "kinect_scan.h"

namespace s2g::modeling {
namespace {

struct ObjectPoints {
  core::PointCloud scan;
  Eigen::Matrix3Xd P;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<int> idx;
};
ObjectPoints AboveTheTable() {
  ObjectPoints o;
  o.scan = testing::KinectScan(testing::BuiltInScene("tabletop/mixed"), 0);
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < o.scan.size(); ++i)
    if (o.scan.valid(i) && o.scan.xyz(2, static_cast<Eigen::Index>(i)) > 0.76f)
      pts.push_back(o.scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
  o.P.resize(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    o.P.col(static_cast<Eigen::Index>(k)) = pts[k];
    const Eigen::Vector3f q = pts[k].cast<float>();
    o.cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    o.idx.push_back(static_cast<int>(k));
  }
  return o;
}

TEST(modeling_Normals, SameAsPclNormalEstimation) {
  const ObjectPoints o = AboveTheTable();
  ASSERT_GT(o.idx.size(), 5000u);
  const Eigen::Vector3d eye = o.scan.X_WS.translation();
  for (int k : {10, 30}) {
    const Eigen::Matrix3Xd ours = EstimateNormals(o.P, o.idx, k, eye);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(o.cloud);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(k);
    const Eigen::Vector3f e = eye.cast<float>();
    ne.setViewPoint(e.x(), e.y(), e.z());
    pcl::PointCloud<pcl::Normal> theirs;
    ne.compute(theirs);
    std::size_t close = 0;
    double worst = 0;
    for (std::size_t i = 0; i < o.idx.size(); ++i) {
      const Eigen::Vector3d n(theirs[i].normal_x, theirs[i].normal_y, theirs[i].normal_z);
      const double deg = std::acos(std::clamp(n.normalized().dot(ours.col(static_cast<Eigen::Index>(i))), -1.0, 1.0)) * 180 / M_PI;
      worst = std::max(worst, deg);
      close += deg < 0.01;
    }
    const double share = static_cast<double>(close) / static_cast<double>(o.idx.size());
    std::cout << "k = " << k << ": " << share << " of the normals within 0.01 deg of PCL's, worst " << worst << " deg\n";
    // Measured 0.99980 (k = 10) and 0.99993 (k = 30); the rest: PCL's float arithmetic on
    // near-degenerate neighbourhoods, and ties among the k-th neighbours.
    EXPECT_GT(share, k == 10 ? 0.9997 : 0.9999);
    EXPECT_LT(worst, 0.1);
  }
}

TEST(modeling_Clusters, SameAsPclEuclideanClusterExtraction) {
  // The points above the table top (z 0.75 m), as the pipeline clusters them.
  const ObjectPoints o = AboveTheTable();
  ASSERT_GT(o.idx.size(), 5000u);
  const auto& P = o.P;
  const auto& cloud = o.cloud;
  const auto& idx = o.idx;
  for (double tolerance : {0.005, 0.015, 0.04}) {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(tolerance);
    ec.setMinClusterSize(20);
    ec.setMaxClusterSize(1000000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    std::vector<pcl::PointIndices> theirs;
    ec.extract(theirs);
    const auto ours = EuclideanClusters(P, idx, tolerance, 20, 1000000);
    std::cout << "tolerance " << tolerance << ": " << ours.size() << " clusters (PCL " << theirs.size() << ")\n";
    ASSERT_EQ(ours.size(), theirs.size()) << tolerance;
    // As sets of sorted point lists (PCL's order among clusters of equal size is unspecified).
    std::vector<std::vector<int>> pcl_sets;
    for (auto& c : theirs) {
      std::sort(c.indices.begin(), c.indices.end());
      pcl_sets.push_back(c.indices);
    }
    std::vector<std::vector<int>> our_sets = ours;
    std::sort(pcl_sets.begin(), pcl_sets.end());
    std::sort(our_sets.begin(), our_sets.end());
    EXPECT_EQ(our_sets, pcl_sets) << tolerance;
    for (std::size_t k = 1; k < ours.size(); ++k) EXPECT_GE(ours[k - 1].size(), ours[k].size());
  }
}

}  // namespace
}  // namespace s2g::modeling
