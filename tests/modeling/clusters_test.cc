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

#include "nearest.h"  // internal: the k-d tree
#include "s2g/core/rng.h"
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

// Denser than a Kinect: two sheets of points 0.5 mm apart, each cell of the clustering holding
// hundreds, so that cell pairs are searched by their boxes (CloseTest). They are one cluster exactly
// when their least distance (pair by pair) is less than the tolerance: gaps just below and above it,
// sheets square to an axis and diagonal to the cells.
TEST(modeling_Clusters, DenseSheetsJoinExactlyWhenTheirGapIsLessThanTheTolerance) {
  constexpr double kTolerance = 0.01, kSpacing = 0.0005;
  constexpr int kSide = 60;  // 3 cm sheets, five cells across
  for (const bool diagonal : {false, true}) {
    // The sheet's two directions and its normal.
    const Eigen::Vector3d u = diagonal ? Eigen::Vector3d(1, -1, 0).normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d v = Eigen::Vector3d::UnitZ() * (diagonal ? 1.0 : 0.0) + Eigen::Vector3d::UnitY() * (diagonal ? 0.0 : 1.0);
    const Eigen::Vector3d n = u.cross(v).normalized();
    for (const double gap : {0.0099, 0.00999999, 0.01000001, 0.0101}) {
      Eigen::Matrix3Xd P(3, 2 * kSide * kSide);
      Eigen::Index k = 0;
      for (int sheet = 0; sheet < 2; ++sheet)
        for (int i = 0; i < kSide; ++i)
          for (int j = 0; j < kSide; ++j)
            P.col(k++) = Eigen::Vector3d(0.0013, 0.0027, 0.0041) + i * kSpacing * u + j * kSpacing * v + sheet * gap * n;
      std::vector<int> idx(static_cast<std::size_t>(P.cols()));
      for (std::size_t m = 0; m < idx.size(); ++m) idx[m] = static_cast<int>(m);
      const Eigen::Index half = kSide * kSide;
      double least2 = std::numeric_limits<double>::infinity();
      for (Eigen::Index a = 0; a < half; ++a)
        least2 = std::min(least2, (P.rightCols(half).colwise() - P.col(a)).colwise().squaredNorm().minCoeff());
      const auto clusters = EuclideanClusters(P, idx, kTolerance, 1, idx.size());
      EXPECT_EQ(clusters.size(), least2 < kTolerance * kTolerance ? 1u : 2u)
          << "gap " << gap << (diagonal ? " diagonal" : "") << ", least " << std::sqrt(least2);
      // Both outcomes are tried: the gap's side of the tolerance decides.
      EXPECT_EQ(least2 < kTolerance * kTolerance, gap < kTolerance) << gap;
    }
  }
}

// The k-d tree's nearest point within a box, against trying every point, on points with exact ties.
TEST(modeling_PointTree, NearestInABoxIsTheOneFoundByTryingEveryPoint) {
  core::Rng rng(5, 0);
  Eigen::Matrix3Xd P(3, 4000);
  for (Eigen::Index k = 0; k < P.cols(); ++k)
    // On a 2 mm lattice, so that many points are equally near a query.
    P.col(k) = Eigen::Vector3d(std::floor(rng.Uniform(0, 50)), std::floor(rng.Uniform(0, 50)), std::floor(rng.Uniform(0, 5))) * 0.002;
  std::vector<int> idx;
  for (int k = 0; k < P.cols(); k += 2) idx.push_back(k);  // every other point
  const internal::PointTree tree(P, idx);
  int found_in_box = 0, ties = 0;
  for (int query = 0; query < 300; ++query) {
    const Eigen::Vector3d q(rng.Uniform(-0.01, 0.11), rng.Uniform(-0.01, 0.11), rng.Uniform(-0.01, 0.02));
    const Eigen::Vector3d half(rng.Uniform(0.001, 0.03), rng.Uniform(0.001, 0.03), rng.Uniform(0.001, 0.03));
    const Eigen::AlignedBox3d box(q - half, q + half);
    // Nearest in the box; of equal ones, the lowest position.
    int brute = -1;
    double best = std::numeric_limits<double>::infinity();
    int equal = 0;
    for (std::size_t m = 0; m < idx.size(); ++m) {
      const Eigen::Vector3d p = P.col(idx[m]);
      if (!box.contains(p)) continue;
      const double d2 = (p - q).squaredNorm();
      if (d2 < best) best = d2, brute = static_cast<int>(m), equal = 0;
      else if (d2 == best) ++equal;
    }
    int nearest = -1;
    double tree_best = std::numeric_limits<double>::infinity();
    std::size_t visited = 0;
    tree.Search(q, box, [&](int m, double d2) {
      ++visited;
      if (!box.contains(Eigen::Vector3d(P.col(idx[static_cast<std::size_t>(m)])))) return tree_best;
      if (d2 < tree_best || (d2 == tree_best && m < nearest)) tree_best = d2, nearest = m;
      return tree_best;
    });
    EXPECT_EQ(nearest, brute) << "query " << query;
    found_in_box += brute >= 0;
    ties += equal > 0;
    EXPECT_LT(visited, idx.size() / 4) << "query " << query;  // the tree prunes
  }
  // The queries try both cases: boxes with points and without, nearest points with ties.
  EXPECT_GT(found_in_box, 100);
  EXPECT_LT(found_in_box, 300);
  EXPECT_GT(ties, 10);
}

}  // namespace
}  // namespace s2g::modeling
