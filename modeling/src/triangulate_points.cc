// Greedy projection triangulation of unorganized points (PCL's GreedyProjectionTriangulation), in a
// file of its own so that only it compiles PCL's surface headers.
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <cmath>

#include "freeform.h"
#include "s2g/core/io.h"
#include "nearest.h"
#include "point_grid.h"
#include "robust_stats.h"

namespace s2g::modeling::internal {
namespace {
// PCL's tutorial values for its greedy projection (pcl.readthedocs.io, "Fast triangulation of
// unordered point clouds"): the search reaches mu times the nearest neighbour's distance, at most
// kGp3Neighbours neighbours, surfaces bending up to 45 deg, triangle angles 10-120 deg.
constexpr double kGp3Mu = 2.5;
constexpr int kGp3Neighbours = 100;
constexpr double kGp3MaxSurfaceAngle = M_PI / 4;
constexpr double kGp3MinAngle = M_PI / 18;
constexpr double kGp3MaxAngle = 2 * M_PI / 3;

// One point per cube of side `leaf`: each occupied cell's first in idx's order (deterministic).
std::vector<int> Thinned(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double leaf) {
  const PointGrid grid(P, idx, leaf);
  std::vector<int> out;
  for (const auto& members : grid.members) out.push_back(idx[static_cast<std::size_t>(members.front())]);
  return out;
}
}  // namespace

core::TriangleMesh TriangulatePoints(const OrientedPoints& points, const std::vector<int>& idx, int stride,
                                     double max_edge_m) {
  core::TriangleMesh mesh;
  if (idx.size() < 3 || stride < 1) return mesh;
  const KNearest nn = FindKNearest(points.p, idx, 2);
  std::vector<double> spacing;
  for (std::size_t q = 0; q < idx.size() && nn.k == 2; ++q) spacing.push_back(std::sqrt(nn.SquaredOf(q)[1]));
  if (spacing.empty()) return mesh;
  const double median = Median(std::move(spacing));
  const std::vector<int> kept = stride > 1 && median > 0 ? Thinned(points.p, idx, stride * median) : idx;
  if (kept.size() < 3) return mesh;
  core::SilencePclConsole();
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  cloud->reserve(kept.size());
  for (int i : kept) {
    pcl::PointNormal pn;
    pn.getVector3fMap() = points.p.col(i).cast<float>();
    pn.getNormalVector3fMap() = points.n.col(i).cast<float>();
    cloud->push_back(pn);
  }
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  tree->setInputCloud(cloud);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  gp3.setSearchRadius(max_edge_m);
  gp3.setMu(kGp3Mu);
  gp3.setMaximumNearestNeighbors(kGp3Neighbours);
  gp3.setMaximumSurfaceAngle(kGp3MaxSurfaceAngle);
  gp3.setMinimumAngle(kGp3MinAngle);
  gp3.setMaximumAngle(kGp3MaxAngle);
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(cloud);
  gp3.setSearchMethod(tree);
  std::vector<pcl::Vertices> polygons;
  gp3.reconstruct(polygons);
  // Only the points that the faces use.
  std::vector<int> remap(kept.size(), -1);
  std::vector<Eigen::Vector3i> faces;
  int used = 0;
  for (const auto& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      int& r = remap[poly.vertices[static_cast<std::size_t>(k)]];
      if (r < 0) r = used++;
      f[k] = r;
    }
    faces.push_back(f);
  }
  mesh.vertices.resize(3, used);
  Eigen::Matrix3Xd normal(3, used);
  for (std::size_t v = 0; v < kept.size(); ++v)
    if (remap[v] >= 0) {
      mesh.vertices.col(remap[v]) = points.p.col(kept[v]);
      normal.col(remap[v]) = points.n.col(kept[v]);
    }
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t k = 0; k < faces.size(); ++k) {
    Eigen::Vector3i f = faces[k];
    const Eigen::Vector3d a = mesh.vertices.col(f[0]), b = mesh.vertices.col(f[1]), c = mesh.vertices.col(f[2]);
    if ((b - a).cross(c - a).dot(normal.col(f[0]) + normal.col(f[1]) + normal.col(f[2])) < 0) std::swap(f[1], f[2]);
    mesh.faces.col(static_cast<Eigen::Index>(k)) = f;
  }
  return mesh;
}

core::TriangleMesh TriangulateSurface(const core::PointCloud& scan, const std::vector<int>& scan_index,
                                      const OrientedPoints& points, const std::vector<int>& idx, int stride,
                                      double max_edge_m) {
  return scan.organized() ? TriangulateOnGrid(scan, scan_index, stride, max_edge_m)
                          : TriangulatePoints(points, idx, stride, max_edge_m);
}

}  // namespace s2g::modeling::internal
