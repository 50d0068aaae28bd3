#include "qhull_util.h"

#include "s2g/grasp/convex_hull.h"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace s2g::grasp::internal {

/// Runs Qhull on the columns of `points` with `flags` and calls `visit(qh)` on success; returns
/// Qhull's own message on failure.
template <class Visit>
core::Status RunQhull(const Eigen::MatrixXd& points, const char* flags, Visit&& visit) {
  const int dim = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  if (dim < 2 || n < dim + 1) return core::Status::Fail("ComputeHull: need at least dim + 1 points");
  std::vector<coordT> coords(points.data(), points.data() + points.size());  // column-major = per point
  // Capture Qhull's messages instead of printing them (open_memstream is POSIX).
  char* err_buf = nullptr;
  std::size_t err_len = 0;
  FILE* err_file = open_memstream(&err_buf, &err_len);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err_file);
  std::string flag_copy = flags;
  const int exit_code = qh_new_qhull(qh, dim, n, coords.data(), False, flag_copy.data(), nullptr, err_file);
  if (exit_code == 0) visit(qh);
  qh_freeqhull(qh, !qh_ALL);
  int cur_long = 0, tot_long = 0;
  qh_memfreeshort(qh, &cur_long, &tot_long);
  if (err_file) std::fclose(err_file);
  std::string message = err_buf ? std::string(err_buf, err_len) : std::string();
  std::free(err_buf);
  if (exit_code != 0)
    return core::Status::Fail("Qhull failed (exit code " + std::to_string(exit_code) + "): " + message.substr(0, 400));
  return core::Status::Ok();
}

HullSummary ComputeHull(const Eigen::MatrixXd& points, bool volume) {
  HullSummary out;
  // Qt: triangulated output; FA: compute the total volume.
  out.status = RunQhull(points, volume ? "qhull Qt FA" : "qhull Qt", [&](qhT* qh) {
    double min_dist = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      min_dist = std::min(min_dist, -facet->offset);
      ++out.num_facets;
    }
    out.min_inner_distance = min_dist;
    out.volume = qh->totvol;
  });
  return out;
}

Hull3Facets ComputeHull3Facets(const Eigen::Matrix3Xd& points) {
  Hull3Facets out;
  out.status = RunQhull(points, "qhull Qt", [&](qhT* qh) {
    std::map<unsigned, int> index;
    facetT* facet;
    FORALLfacets {
      index[facet->id] = static_cast<int>(out.normals.size());
      out.normals.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2]);
      out.offsets.push_back(-facet->offset);
    }
    FORALLfacets {
      facetT *neighbor, **neighborp;
      FOREACHneighbor_(facet) {
        if (facet->id < neighbor->id) out.edges.emplace_back(index[facet->id], index[neighbor->id]);
      }
    }
  });
  return out;
}

}  // namespace s2g::grasp::internal

namespace s2g::grasp {

core::Result<core::TriangleMesh> ConvexHullMesh(const Eigen::Matrix3Xd& points) {
  core::TriangleMesh mesh;
  std::vector<Eigen::Vector3i> faces;
  std::map<int, int> index;  // Qhull point id -> mesh vertex
  std::vector<Eigen::Vector3d> vertices;
  const core::Status st = internal::RunQhull(points, "qhull Qt", [&](qhT* qh) {
    facetT* facet;
    FORALLfacets {
      int v[3], k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        auto it = index.find(id);
        if (it == index.end()) {
          it = index.emplace(id, static_cast<int>(vertices.size())).first;
          vertices.push_back(points.col(id));
        }
        if (k < 3) v[k] = it->second;
        ++k;
      }
      if (k != 3) continue;
      // Outward: the triangle's normal along the facet's.
      const Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
      if ((vertices[v[1]] - vertices[v[0]]).cross(vertices[v[2]] - vertices[v[0]]).dot(n) < 0) std::swap(v[1], v[2]);
      faces.emplace_back(v[0], v[1], v[2]);
    }
  });
  if (!st.ok()) return st;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i) mesh.vertices.col(static_cast<Eigen::Index>(i)) = vertices[i];
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) mesh.faces.col(static_cast<Eigen::Index>(f)) = faces[f];
  return mesh;
}

}  // namespace s2g::grasp
