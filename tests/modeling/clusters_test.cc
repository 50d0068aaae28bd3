// Our Euclidean clustering against PCL's EuclideanClusterExtraction, on the object points of a
// simulated tabletop: the same clusters, point for point.
#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>

#include "s2g/modeling/clusters.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/sensor.h"
#include "kinect_scan.h"

namespace s2g::modeling {
namespace {

TEST(modeling_Clusters, SameAsPclEuclideanClusterExtraction) {
  const core::PointCloud scan = testing::KinectScan(testing::BuiltInScene("tabletop/mixed"), 0);
  // The points above the table top (z 0.75 m), as the pipeline clusters them.
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i) && scan.xyz(2, static_cast<Eigen::Index>(i)) > 0.76f)
      pts.push_back(scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>());
  ASSERT_GT(pts.size(), 5000u);
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(pts.size()));
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> idx(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    P.col(static_cast<Eigen::Index>(k)) = pts[k];
    const Eigen::Vector3f q = pts[k].cast<float>();
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    idx[k] = static_cast<int>(k);
  }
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
