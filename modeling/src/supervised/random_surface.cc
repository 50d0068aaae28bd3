// Random surfaces (../shared/papers/supervised-world-modeling-with-primitives.md, section 3.3): the
// selected points rotated so that the viewing plane is (x', y'), a 2-D Delaunay triangulation of
// (x', y') (the dual of the paper's Voronoi tessellation; CGAL), z' restored, back to the world; the
// primitives modeled before incorporated along their outlines (the paper's example 2, step 3).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <map>
#include <set>

#include "../plane_geometry.h"
#include "primed.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;


// A primitive's outline seen along `normal`: its hull's vertices and the points along it (world
// frame). Computed in a frame of its own (at its first vertex), so that it is the same whatever
// region it is incorporated into.
struct Footprint {
  std::vector<Eigen::Vector3d> corners;  // the hull's vertices, counter-clockwise about `normal`
  std::vector<Eigen::Vector3d> outline;  // around the hull
};

Footprint FootprintOf(const core::TriangleMesh& mesh, const Eigen::Vector3d& normal, double step) {
  Footprint fp;
  if (mesh.vertices.cols() == 0) return fp;
  const internal::Primed f = internal::Primed::Along(normal, mesh.vertices.col(0), Eigen::Vector3d::UnitX());
  std::map<std::pair<double, double>, Eigen::Vector3d> lift;  // hull vertex -> the mesh vertex it came from
  std::vector<Eigen::Vector2d> q;
  for (Eigen::Index v = 0; v < mesh.vertices.cols(); ++v) {
    const Eigen::Vector2d xy = f.To(mesh.vertices.col(v)).head<2>();
    q.push_back(xy);
    lift.emplace(std::make_pair(xy.x(), xy.y()), Eigen::Vector3d(mesh.vertices.col(v)));
  }
  for (const auto& h : internal::Hull2d(q)) fp.corners.push_back(lift.at({h.x(), h.y()}));
  for (std::size_t k = 0; k < fp.corners.size(); ++k) {
    const Eigen::Vector3d& a = fp.corners[k];
    const Eigen::Vector3d& b = fp.corners[(k + 1) % fp.corners.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int i = 0; i < n; ++i) fp.outline.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  return fp;
}

}  // namespace

std::vector<Eigen::Vector3d> Outline(const core::TriangleMesh& mesh, const Eigen::Vector3d& view_normal, double step_m) {
  return FootprintOf(mesh, view_normal, step_m).outline;
}

SeedSurface TriangulateRegion(const Eigen::Matrix3Xd& data, const std::vector<int>& candidates,
                              const Eigen::AlignedBox3d& region, const Eigen::Vector3d& view_normal,
                              const std::vector<core::TriangleMesh>& primitives) {
  SeedSurface out;
  const internal::Primed f = internal::Primed::Along(view_normal, region.center(), Eigen::Vector3d::UnitX());
  // The region's extent in the viewing plane, and the primitives whose footprints reach into it.
  Eigen::AlignedBox2d area;
  for (int c = 0; c < 8; ++c) area.extend(f.To(region.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))).head<2>());
  struct Foot {
    std::vector<Eigen::Vector2d> hull;  // in f
    std::vector<Eigen::Vector3d> outline;
  };
  std::vector<Foot> feet;
  for (const auto& m : primitives) {
    if (m.empty()) continue;
    Footprint fp = FootprintOf(m, f.Axis(2), kOutlineStepM);
    Foot foot{{}, std::move(fp.outline)};
    Eigen::AlignedBox2d box;
    for (const auto& c : fp.corners) foot.hull.push_back(f.To(c).head<2>()), box.extend(foot.hull.back());
    if (foot.hull.size() >= 3 && area.intersects(box)) feet.push_back(std::move(foot));
  }
  auto under_a_primitive = [&](const Eigen::Vector2d& xy) {
    for (const auto& fp : feet)
      if (internal::InsidePolygon(fp.hull, xy, 0.0)) return true;
    return false;
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::pair<K::Point_2, int>> pts;
  for (int i : candidates)
    if (region.contains(data.col(i))) {
      const Eigen::Vector2d xy = f.To(data.col(i)).head<2>();
      if (under_a_primitive(xy)) continue;
      pts.emplace_back(K::Point_2(xy.x(), xy.y()), static_cast<int>(vertices.size()));
      vertices.push_back(data.col(i));
      out.points.push_back(i);
    }
  if (out.points.size() < 3) {
    out.status = core::Status::Fail("random_surface: fewer than 3 unclaimed points in the region");
    return out;
  }
  Cdt cdt;
  cdt.insert(pts.begin(), pts.end());
  std::set<Cdt::Vertex_handle> known;  // vertices whose info is an index into `vertices`
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) known.insert(v);
  // Each outline as constrained edges, its points as vertices (-1: of no scan point).
  std::vector<Eigen::Vector3d> outline_q;  // every outline point, primed
  for (const auto& fp : feet) {
    std::vector<Cdt::Vertex_handle> ring;
    for (const auto& p : fp.outline) {
      const Eigen::Vector3d q = f.To(p);
      outline_q.push_back(q);
      const Cdt::Vertex_handle v = cdt.insert(K::Point_2(q.x(), q.y()));
      if (known.insert(v).second) {
        v->info() = static_cast<int>(vertices.size());
        vertices.push_back(p);
        out.points.push_back(-1);
      }
      ring.push_back(v);
    }
    for (std::size_t k = 0; k < ring.size(); ++k)
      if (ring[k] != ring[(k + 1) % ring.size()]) cdt.insert_constraint(ring[k], ring[(k + 1) % ring.size()]);
  }
  // Where two outlines cross, the constraints made a vertex: it takes the height of the nearest
  // outline point.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    if (known.count(v)) continue;
    const Eigen::Vector2d xy(v->point().x(), v->point().y());
    double best = INFINITY, z = 0;
    for (const auto& q : outline_q)
      if ((q.head<2>() - xy).squaredNorm() < best) best = (q.head<2>() - xy).squaredNorm(), z = q.z();
    v->info() = static_cast<int>(vertices.size());
    vertices.push_back(f.From(Eigen::Vector3d(xy.x(), xy.y(), z)));
    out.points.push_back(-1);
    known.insert(v);
  }
  out.mesh.vertices.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t k = 0; k < vertices.size(); ++k) out.mesh.vertices.col(static_cast<Eigen::Index>(k)) = vertices[k];
  std::vector<Eigen::Vector3i> faces;
  for (auto fit = cdt.finite_faces_begin(); fit != cdt.finite_faces_end(); ++fit) {
    // Counter-clockwise in (x', y'): the triangle faces +z', towards the viewing side; none inside a
    // primitive's outline, which the primitive fills.
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) centroid += Eigen::Vector2d(fit->vertex(k)->point().x(), fit->vertex(k)->point().y()) / 3;
    if (under_a_primitive(centroid)) continue;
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
