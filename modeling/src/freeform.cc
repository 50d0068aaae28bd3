#include "freeform.h"

#include <unordered_map>

namespace s2g::modeling::internal {

core::TriangleMesh TriangulateOnGrid(const core::PointCloud& scan, const std::vector<int>& scan_index, int stride,
                                     double max_edge_m) {
  core::TriangleMesh mesh;
  if (!scan.organized() || stride < 1) return mesh;
  const int w = scan.width, h = scan.height;
  // Vertex of each grid node that belongs to the cluster.
  std::unordered_map<int, int> vertex;
  std::vector<Eigen::Vector3d> verts;
  for (int i : scan_index) {
    const int r = i / w, c = i % w;
    if (r % stride || c % stride) continue;
    vertex.emplace(i, static_cast<int>(verts.size()));
    verts.push_back(scan.xyz.col(i).cast<double>());
  }
  auto node = [&](int r, int c) {
    if (r >= h || c >= w) return -1;
    const auto it = vertex.find(r * w + c);
    return it == vertex.end() ? -1 : it->second;
  };
  const Eigen::Vector3d eye = scan.X_WS.translation();
  std::vector<Eigen::Vector3i> faces;
  auto add = [&](int a, int b, int c) {
    if (a < 0 || b < 0 || c < 0) return;
    const Eigen::Vector3d &pa = verts[static_cast<std::size_t>(a)], &pb = verts[static_cast<std::size_t>(b)],
                          &pc = verts[static_cast<std::size_t>(c)];
    if ((pa - pb).norm() > max_edge_m || (pb - pc).norm() > max_edge_m || (pc - pa).norm() > max_edge_m) return;
    // Facing the sensor: the normal points to the eye.
    if ((pb - pa).cross(pc - pa).dot(eye - pa) < 0) std::swap(b, c);
    faces.emplace_back(a, b, c);
  };
  for (int r = 0; r < h; r += stride)
    for (int c = 0; c < w; c += stride) {
      const int a = node(r, c), b = node(r, c + stride), d = node(r + stride, c), e = node(r + stride, c + stride);
      add(a, b, e);
      add(a, e, d);
      if (e < 0) add(a, b, d);  // a corner missing: the triangle of the other three
      if (a < 0) add(b, e, d);
    }
  // Only the vertices that the faces use.
  std::vector<int> remap(verts.size(), -1);
  int used = 0;
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k)
      if (remap[static_cast<std::size_t>(f[k])] < 0) remap[static_cast<std::size_t>(f[k])] = used++;
  mesh.vertices.resize(3, used);
  for (std::size_t v = 0; v < verts.size(); ++v)
    if (remap[v] >= 0) mesh.vertices.col(remap[v]) = verts[v];
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) mesh.faces(k, static_cast<Eigen::Index>(f)) = remap[static_cast<std::size_t>(faces[f][k])];
  return mesh;
}

}  // namespace s2g::modeling::internal
