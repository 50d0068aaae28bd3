// Random surfaces (../shared/papers/supervised-world-modeling-with-primitives.md, section 3.3): the
// selected points rotated so that the viewing plane is (x', y'), a 2-D Delaunay triangulation of
// (x', y') (the dual of the paper's Voronoi tessellation; CGAL), z' restored, back to the world.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "../plane_geometry.h"
#include "primed.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;
}  // namespace

SeedSurface TriangulateRegion(const Eigen::Matrix3Xd& data, const std::vector<int>& candidates,
                              const Eigen::AlignedBox3d& region, const Eigen::Vector3d& view_normal) {
  SeedSurface out;
  const internal::Primed f = internal::Primed::Along(view_normal, region.center(), Eigen::Vector3d::UnitX());
  std::vector<std::pair<K::Point_2, int>> pts;
  for (int i : candidates)
    if (region.contains(data.col(i))) {
      const Eigen::Vector3d q = f.To(data.col(i));
      pts.emplace_back(K::Point_2(q.x(), q.y()), static_cast<int>(out.points.size()));
      out.points.push_back(i);
    }
  if (out.points.size() < 3) {
    out.status = core::Status::Fail("random_surface: fewer than 3 unclaimed points in the region");
    return out;
  }
  Delaunay dt;
  dt.insert(pts.begin(), pts.end());
  // Points with the same (x', y') are one vertex: only the first carries a position.
  out.mesh.vertices = internal::Columns(data, out.points);
  std::vector<Eigen::Vector3i> faces;
  for (auto fit = dt.finite_faces_begin(); fit != dt.finite_faces_end(); ++fit) {
    // Counter-clockwise in (x', y'): the triangle faces +z', towards the viewing side.
    faces.emplace_back(fit->vertex(0)->info(), fit->vertex(1)->info(), fit->vertex(2)->info());
  }
  if (faces.empty()) {
    out.status = core::Status::Fail("random_surface: the region's points are collinear in the viewing plane");
    return out;
  }
  out.mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t k = 0; k < faces.size(); ++k) out.mesh.faces.col(static_cast<Eigen::Index>(k)) = faces[k];
  return out;
}

}  // namespace s2g::modeling
