// Model building and edge extrapolation (../shared/papers/supervised-world-modeling-with-primitives.md,
// section 4): plane-plane intersection lines with both hulls cut and extended to meet on them,
// three-plane corners, cylinders standing on planes, and boxes from three adjacent planes.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <string>

#include "../plane_geometry.h"
#include "primed.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {
using core::Status;

namespace {
/// Planes within this angle of parallel have no usable intersection (assumed: 1 degree).
const double kMinSine = std::sin(M_PI / 180.0);
}  // namespace

std::optional<Line3> IntersectPlanes(const core::Plane& a, const core::Plane& b) {
  const Eigen::Vector3d dir = a.normal.cross(b.normal);
  if (dir.norm() < kMinSine) return std::nullopt;
  // The point of the line nearest the origin: on both planes and orthogonal to the direction.
  Eigen::Matrix3d A;
  A.row(0) = a.normal.transpose();
  A.row(1) = b.normal.transpose();
  A.row(2) = dir.transpose();
  const Eigen::Vector3d p = A.lu().solve(Eigen::Vector3d(-a.d, -b.d, 0.0));
  return Line3{p, dir.normalized()};
}

std::optional<Eigen::Vector3d> IntersectPlanes(const core::Plane& a, const core::Plane& b, const core::Plane& c) {
  if (a.normal.cross(b.normal).norm() < kMinSine || b.normal.cross(c.normal).norm() < kMinSine ||
      a.normal.cross(c.normal).norm() < kMinSine)
    return std::nullopt;
  Eigen::Matrix3d A;
  A.row(0) = a.normal.transpose();
  A.row(1) = b.normal.transpose();
  A.row(2) = c.normal.transpose();
  if (std::abs(A.determinant()) < kMinSine * kMinSine * kMinSine) return std::nullopt;
  return A.lu().solve(Eigen::Vector3d(-a.d, -b.d, -c.d));
}

core::Status ExtendToIntersection(BoundedPlane& plane, const core::Plane& other) {
  const auto line = IntersectPlanes(plane.plane, other);
  if (!line) return Status::Fail("intersect: the planes are parallel");
  if (plane.boundary.size() < 3) return Status::Fail("intersect: the plane has no boundary");
  const internal::PlaneFrame f(plane.plane);
  const Eigen::Vector2d p0 = f.To2d(line->point);
  const Eigen::Vector2d d = (f.To2d(line->point + line->direction) - p0).normalized();
  const Eigen::Vector2d m(-d.y(), d.x());
  std::vector<Eigen::Vector2d> poly;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& b : plane.boundary) poly.push_back(f.To2d(b)), centroid += poly.back();
  centroid /= static_cast<double>(poly.size());
  // The side of the line the plane lies on; everything past the line is cut away (one half-plane of
  // Sutherland-Hodgman clipping).
  const double side = (centroid - p0).dot(m) >= 0 ? 1.0 : -1.0;
  auto s = [&](const Eigen::Vector2d& v) { return side * (v - p0).dot(m); };
  std::vector<Eigen::Vector2d> kept;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    if (s(a) >= 0) kept.push_back(a);
    if ((s(a) >= 0) != (s(b) >= 0)) kept.push_back(a + (b - a) * (s(a) / (s(a) - s(b))));
  }
  if (kept.size() < 3) return Status::Fail("intersect: the plane lies past the intersection line");
  // Extended to the line: the projections of its boundary onto the line join it.
  std::vector<Eigen::Vector2d> all = kept;
  for (const auto& v : kept) all.push_back(p0 + (v - p0).dot(d) * d);
  plane.boundary.clear();
  for (const auto& h : internal::Hull2d(all)) plane.boundary.push_back(f.To3d(h));
  return Status::Ok();
}

core::Status StandOnPlane(SeedCylinder& s, const core::Plane& plane) {
  core::Cylinder& c = s.cylinder;
  const double na = plane.normal.dot(c.axis);
  if (std::abs(na) < kMinSine) return Status::Fail("cylinder_on_plane: the axis is parallel to the plane");
  const int sectors = static_cast<int>(s.heights.size());
  if (sectors == 0) return Status::Fail("cylinder_on_plane: the cylinder has no height boundary");
  const Eigen::Vector3d ux = core::AnyOrthogonal(c.axis), uy = c.axis.cross(ux);
  // Where each sector's line along the axis (through its middle on the surface) meets the plane.
  std::vector<double> t(static_cast<std::size_t>(sectors));
  double mean_t = 0;
  for (int k = 0; k < sectors; ++k) {
    const double a = (k + 0.5) * 2 * M_PI / sectors - M_PI;
    const Eigen::Vector3d p = c.center + c.radius * (std::cos(a) * ux + std::sin(a) * uy);
    t[static_cast<std::size_t>(k)] = -plane.SignedDistance(p) / na;
    mean_t += t[static_cast<std::size_t>(k)] / sectors;
  }
  // The end nearer the plane moves onto it; sectors without points take the other end's extremes.
  const int end = mean_t < 0 ? 0 : 1, far = 1 - end;
  double far_fill = end == 0 ? -INFINITY : INFINITY;
  for (const auto& h : s.heights)
    if (!std::isnan(h[far])) far_fill = end == 0 ? std::max(far_fill, h[far]) : std::min(far_fill, h[far]);
  if (!std::isfinite(far_fill)) far_fill = (end == 0 ? 0.5 : -0.5) * c.height;
  for (int k = 0; k < sectors; ++k) {
    Eigen::Vector2d& h = s.heights[static_cast<std::size_t>(k)];
    if (std::isnan(h[far])) h[far] = far_fill;
    h[end] = t[static_cast<std::size_t>(k)];
  }
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& h : s.heights) lo = std::min(lo, h[0]), hi = std::max(hi, h[1]);
  if (!(hi > lo)) return Status::Fail("cylinder_on_plane: the plane lies beyond the cylinder's far end");
  c.center += 0.5 * (lo + hi) * c.axis;
  c.height = hi - lo;
  for (auto& h : s.heights) h.array() -= 0.5 * (lo + hi);
  return Status::Ok();
}

namespace {

/// A box's three adjacent faces are perpendicular: planes further than this from perpendicular are
/// not faces of one box (ours. Measured on the mOSD Kinect boxes modeled from seeded faces: 0.6-5.3
/// degrees for the four that agree with the autonomous boxes within 1 cm; 9.87 for one 28 mm off;
/// on learn0 a narrow side face's plane took the big face beside it, 3.1 degrees from parallel to
/// it, and made a box 95 mm and 43 degrees off).
constexpr double kMaxFaceSkewDeg = 8.0;

}  // namespace

core::Result<core::Box> BoxFromPlanes(const BoundedPlane& a, const BoundedPlane& b, const BoundedPlane& c) {
  const std::array<const BoundedPlane*, 3> P = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& n = P[static_cast<std::size_t>(i)]->plane.normal;
    const Eigen::Vector3d& m = P[static_cast<std::size_t>((i + 1) % 3)]->plane.normal;
    const double skew = std::asin(std::min(1.0, std::abs(n.normalized().dot(m.normalized())))) * 180 / M_PI;
    if (skew > kMaxFaceSkewDeg)
      return Status::Fail("box_from_planes: planes " + std::to_string(i + 1) + " and " + std::to_string((i + 1) % 3 + 1) + " are " +
                          internal::Deg(skew) + " from perpendicular (at most " + internal::Deg(kMaxFaceSkewDeg) +
                          "): not adjacent faces of one box");
  }
  const auto origin = IntersectPlanes(a.plane, b.plane, c.plane);
  if (!origin) return Status::Fail("box_from_planes: two of the planes are parallel");
  // Axis k runs along the line of the two planes other than k, towards their boundaries.
  Eigen::Matrix3d E;
  Eigen::Vector3d extent;
  for (int k = 0; k < 3; ++k) {
    const BoundedPlane& p = *P[static_cast<std::size_t>((k + 1) % 3)];
    const BoundedPlane& q = *P[static_cast<std::size_t>((k + 2) % 3)];
    Eigen::Vector3d e = p.plane.normal.cross(q.plane.normal).normalized();
    double mean = 0, n = 0;
    for (const auto* bp : {&p, &q})
      for (const auto& v : bp->boundary) mean += (v - *origin).dot(e), ++n;
    if (n == 0) return Status::Fail("box_from_planes: a plane has no boundary");
    if (mean < 0) e = -e;
    E.col(k) = e;
  }
  // The nearest orthonormal axes (the planes of a box are perpendicular up to the noise).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Signed towards the data, so possibly left-handed (by the order the planes are given in).
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  for (int k = 0; k < 3; ++k) {
    extent[k] = 0;
    for (int j : {(k + 1) % 3, (k + 2) % 3})
      for (const auto& v : P[static_cast<std::size_t>(j)]->boundary) extent[k] = std::max(extent[k], (v - *origin).dot(R.col(k)));
  }
  if (!(extent.minCoeff() > 0)) return Status::Fail("box_from_planes: the planes' boundaries do not extend from their corner");
  core::Box box;
  box.rotation = R;
  if (R.determinant() < 0) box.rotation.col(2) = -R.col(2);  // a box is symmetric: any proper frame of its axes
  box.size = extent;
  box.center = *origin + R * (0.5 * extent);
  return box;
}

}  // namespace s2g::modeling
