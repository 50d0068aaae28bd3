#include "s2g/bench/segmentation_peers.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <map>

namespace s2g::bench {
namespace {
// What both PCL peers start from: a RANSAC plane (1 cm) whose inliers are the table (label 1), and
// the rest of the points with a return, with the scan index of each.
struct PlaneAndRest {
  std::vector<std::uint32_t> label;
  pcl::PointCloud<pcl::PointXYZ>::Ptr rest{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<std::size_t> rest_where;
};
PlaneAndRest PclPlane(const core::PointCloud& scan) {
  PlaneAndRest out;
  out.label.assign(scan.size(), 0);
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
  for (int i : plane.indices) on_plane[static_cast<std::size_t>(i)] = true, out.label[where[static_cast<std::size_t>(i)]] = 1;
  for (std::size_t k = 0; k < cloud->size(); ++k)
    if (!on_plane[k]) out.rest->push_back((*cloud)[k]), out.rest_where.push_back(where[k]);
  return out;
}

// The tutorial peer: Euclidean clusters of the rest (2 cm, at least 200 points) as objects 2...
}  // namespace

std::vector<std::uint32_t> PclEuclideanSegments(const core::PointCloud& scan) {
  PlaneAndRest pr = PclPlane(scan);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(pr.rest);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(200);
  ec.setMaxClusterSize(1000000);
  ec.setSearchMethod(tree);
  ec.setInputCloud(pr.rest);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  std::uint32_t next = 2;
  for (const auto& c : clusters) {
    for (int i : c.indices) pr.label[pr.rest_where[static_cast<std::size_t>(i)]] = next;
    ++next;
  }
  return pr.label;
}

// The model-free peer the issue names: supervoxels of the rest (voxel 7.5 mm, seeds 3 cm, normal
// importance 4, no colour) merged by LCCP (concavity tolerance 10 deg); segment s is object s + 2.
std::vector<std::uint32_t> PclLccpSegments(const core::PointCloud& scan) {
  PlaneAndRest pr = PclPlane(scan);
  pcl::SupervoxelClustering<pcl::PointXYZ> super(0.0075f, 0.03f);
  super.setInputCloud(pr.rest);
  super.setColorImportance(0.0f);
  super.setSpatialImportance(1.0f);
  super.setNormalImportance(4.0f);
  std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZ>::Ptr> supervoxels;
  super.extract(supervoxels);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  super.getSupervoxelAdjacency(adjacency);
  pcl::LCCPSegmentation<pcl::PointXYZ> lccp;
  lccp.setConcavityToleranceThreshold(10.0f);
  lccp.setInputSupervoxels(supervoxels, adjacency);
  lccp.segment();
  pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = super.getLabeledCloud();
  lccp.relabelCloud(*labelled);
  for (std::size_t k = 0; k < labelled->size() && k < pr.rest_where.size(); ++k)
    if ((*labelled)[k].label > 0) pr.label[pr.rest_where[k]] = (*labelled)[k].label + 1;
  return pr.label;
}

}  // namespace s2g::bench
