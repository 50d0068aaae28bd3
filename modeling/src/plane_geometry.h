#pragma once
// Geometry in a plane (internal to modeling): a plane's 2-D frame, convex hulls and bounded planes,
// shared by the autonomous support planes and the supervised (seed-point) planes.
#include <Eigen/Core>
#include <vector>

#include "s2g/core/types.h"
#include "s2g/modeling/world_model.h"

namespace s2g::modeling::internal {

/// 2-D convex hull (Andrew's monotone chain), counter-clockwise, without collinear vertices.
std::vector<Eigen::Vector2d> Hull2d(std::vector<Eigen::Vector2d> pts);

/// In-plane frame of a plane: origin o on the plane, u and v with u x v = normal.
struct PlaneFrame {
  Eigen::Vector3d o, u, v;
  explicit PlaneFrame(const core::Plane& pl)
      : o(-pl.d * pl.normal), u(core::AnyOrthogonal(pl.normal)), v(pl.normal.cross(u)) {}
  Eigen::Vector2d To2d(const Eigen::Vector3d& p) const { return {(p - o).dot(u), (p - o).dot(v)}; }
  Eigen::Vector3d To3d(const Eigen::Vector2d& q) const { return o + q.x() * u + q.y() * v; }
};

/// The plane bounded by the convex hull of the points pts.col(idx[k]) projected onto it.
BoundedPlane Bound(const core::Plane& pl, const Eigen::Matrix3Xd& pts, const std::vector<int>& idx);

/// True when p lies inside the convex counter-clockwise polygon, or within `margin` of it.
bool InsidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p, double margin);

/// The columns idx of p.
Eigen::Matrix3Xd Columns(const Eigen::Matrix3Xd& p, const std::vector<int>& idx);

}  // namespace s2g::modeling::internal
