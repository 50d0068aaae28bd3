#include "plane_geometry.h"

#include <algorithm>

namespace s2g::modeling::internal {

std::vector<Eigen::Vector2d> Hull2d(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

BoundedPlane Bound(const core::Plane& pl, const Eigen::Matrix3Xd& pts, const std::vector<int>& idx) {
  const PlaneFrame f(pl);
  std::vector<Eigen::Vector2d> q;
  q.reserve(idx.size());
  for (int i : idx) q.push_back(f.To2d(pts.col(i)));
  BoundedPlane bp{pl, {}};
  for (const auto& h : Hull2d(q)) bp.boundary.push_back(f.To3d(h));
  return bp;
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, double margin) {
  // Convex, counter-clockwise: inside when left of (or within margin of) every edge.
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = (b - a).normalized();
    if (e.x() * (p - a).y() - e.y() * (p - a).x() < -margin) return false;
  }
  return true;
}

Eigen::Matrix3Xd Columns(const Eigen::Matrix3Xd& p, const std::vector<int>& idx) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = p.col(idx[k]);
  return out;
}

}  // namespace s2g::modeling::internal
