#include "remainder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "freeform.h"
#include "point_grid.h"
#include "robust_stats.h"
#include "s2g/core/mesh.h"
#include "s2g/modeling/clusters.h"

namespace s2g::modeling::internal {
namespace {
// A point is off the model beyond kRemainderDistance inlier thresholds (3 sigma x 3: not the model's
// noise); parts are Euclidean clusters at kRemainderGapM (a handle's points lie 2-4 mm apart at 1 m
// on a Kinect) of at least kRemainderMinPoints (as a box face must have, kFaceMinPoints). Assumed.
constexpr double kRemainderDistance = 3.0;
constexpr double kRemainderGapM = 0.01;
constexpr std::size_t kRemainderMinPoints = 30;
// The mirror (all assumed): planes through the axis every kMirrorStepDeg, refined to kMirrorFineDeg,
// scored by the median distance from the mirrored points to the observed ones (searched up to
// kSymmetryCapM: a plane whose median reaches it is no symmetry of the parts). The most symmetric
// plane, of those within kMirrorMaxSymmetryRatio of the best, whose mirror image is plausible (the
// verification's bounds, kPlausibleFreeFraction and kFreeMargin in candidates.h; kMirrorSamples
// samples) is taken.
constexpr double kMirrorStepDeg = 5.0;
constexpr double kMirrorFineDeg = 1.0;
constexpr double kSymmetryCapM = 0.02;
constexpr double kMirrorMaxSymmetryRatio = 2.0;
constexpr std::size_t kMirrorSamples = 1000;

Eigen::Vector3d Reflect(const core::Plane& plane, const Eigen::Vector3d& p) {
  return p - 2.0 * plane.SignedDistance(p) * plane.normal;
}

// Median distance from the points mirrored about `plane` to the nearest point of Q (capped).
double SymmetryDistance(const Eigen::Matrix3Xd& Q, const PointGrid& grid, const core::Plane& plane) {
  const int reach = static_cast<int>(std::ceil(kSymmetryCapM / grid.cell));
  std::vector<double> d(static_cast<std::size_t>(Q.cols()));
  for (Eigen::Index i = 0; i < Q.cols(); ++i) {
    const Eigen::Vector3d m = Reflect(plane, Q.col(i));
    double best = kSymmetryCapM * kSymmetryCapM;
    grid.ForCube(grid.Key(m), reach, [&](int c) {
      for (int k : grid.members[static_cast<std::size_t>(c)]) best = std::min(best, (Q.col(k) - m).squaredNorm());
    });
    d[static_cast<std::size_t>(i)] = std::sqrt(best);
  }
  return Median(std::move(d));
}
}  // namespace

core::TriangleMesh Mirrored(const core::TriangleMesh& mesh, const core::Plane& plane) {
  core::TriangleMesh m = mesh;
  for (Eigen::Index v = 0; v < m.vertices.cols(); ++v) m.vertices.col(v) = Reflect(plane, m.vertices.col(v));
  m.faces.row(1).swap(m.faces.row(2));  // a reflection turns the winding
  return m;
}

namespace {
struct AxisLine {
  Eigen::Vector3d point, direction;
};
// The axis of a model with one (cylinders, surfaces of revolution).
std::optional<AxisLine> AxisOf(const ObjectParams& model) {
  if (const auto* c = std::get_if<core::Cylinder>(&model)) return AxisLine{c->center, c->axis.normalized()};
  if (const auto* r = std::get_if<core::Rotational>(&model)) return AxisLine{r->base, r->axis.normalized()};
  return std::nullopt;
}
// The plane through the axis whose normal is at `deg` from a fixed direction orthogonal to it.
core::Plane ThroughAxis(const AxisLine& a, double deg) {
  const Eigen::Vector3d e1 = core::AnyOrthogonal(a.direction), e2 = a.direction.cross(e1);
  const double t = deg * M_PI / 180;
  const Eigen::Vector3d n = std::cos(t) * e1 + std::sin(t) * e2;
  return {n, -n.dot(a.point)};
}
double AngleAbout(const AxisLine& a, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d e1 = core::AnyOrthogonal(a.direction), e2 = a.direction.cross(e1);
  return std::atan2(normal.dot(e2), normal.dot(e1)) * 180 / M_PI;
}
}  // namespace

std::vector<core::Plane> SymmetryPlanes(const ObjectParams& model, const Eigen::Vector3d& up, const Eigen::Vector3d& towards) {
  std::vector<core::Plane> planes;
  if (const auto a = AxisOf(model)) {
    for (double deg = 0; deg < 180.0; deg += kMirrorStepDeg) planes.push_back(ThroughAxis(*a, deg));
    // The plane through the axis and `towards` (a part lying in the object's plane of symmetry).
    const Eigen::Vector3d r = (towards - a->point) - (towards - a->point).dot(a->direction) * a->direction;
    if (r.norm() > 1e-9) planes.push_back(ThroughAxis(*a, AngleAbout(*a, a->direction.cross(r))));
  }
  if (const auto* b = std::get_if<core::Box>(&model)) {
    // The vertical mid-planes: through the centre, along the two box axes farthest from up.
    int vertical = 0;
    (b->rotation.transpose() * up).cwiseAbs().maxCoeff(&vertical);
    for (int k = 0; k < 3; ++k)
      if (k != vertical) planes.push_back({b->rotation.col(k), -b->rotation.col(k).dot(b->center)});
  }
  return planes;
}

Remainder ModelRemainder(const RemainderInput& in, core::Rng& rng) {
  Remainder out;
  const OrientedPoints& op = in.points;
  std::vector<int> off;
  for (Eigen::Index i = 0; i < op.p.cols(); ++i)
    if (in.model.distance(op.p.col(i)) > kRemainderDistance * in.threshold_m) off.push_back(static_cast<int>(i));
  if (off.size() < kRemainderMinPoints) return out;
  // Of those, the ones outside the model (not a cavity's inner wall that the model closes over).
  const core::AabbTree tree(in.model.mesh);
  off.erase(std::remove_if(off.begin(), off.end(), [&](int i) { return tree.Contains(op.p.col(i)); }), off.end());
  const auto parts = EuclideanClusters(op.p, off, kRemainderGapM, kRemainderMinPoints, op.size());
  std::vector<int>& all = out.points;  // EuclideanClusters returns columns of op.p
  for (const auto& part : parts) {
    std::vector<int> scan_index;
    for (int k : part) scan_index.push_back(in.scan_index[static_cast<std::size_t>(k)]);
    // A part too thin for the stride (a handle a few pixels wide) is tried at finer strides.
    core::TriangleMesh surface;
    for (int stride = in.stride; stride >= 1 && surface.empty(); stride /= 2)
      surface = TriangulateSurface(in.scan, scan_index, op, part, stride, in.max_edge_m);
    if (surface.empty()) continue;
    RemainderPart rp;
    rp.points = part.size();
    rp.faces = surface.num_faces();
    out.parts.push_back(rp);
    out.mesh.Append(surface);
    all.insert(all.end(), part.begin(), part.end());
  }
  if (out.parts.empty() || !in.free_space) return out;

  // The mirror: one plane for the whole object (a teapot's handle and spout share it).
  Eigen::Matrix3Xd Q(3, static_cast<Eigen::Index>(all.size()));
  for (std::size_t k = 0; k < all.size(); ++k) Q.col(static_cast<Eigen::Index>(k)) = op.p.col(all[k]);
  std::vector<int> members(all.size());
  for (std::size_t k = 0; k < members.size(); ++k) members[k] = static_cast<int>(k);
  const PointGrid grid(Q, members, kRemainderGapM);
  // The planes by symmetry, the best refined; the first (the most symmetric) whose mirror image passes
  // the verification is taken, among those within kMirrorMaxSymmetryRatio of the best.
  std::vector<Mirror> planes;
  for (const core::Plane& plane : SymmetryPlanes(in.model.params, in.support.normal, Q.rowwise().mean()))
    planes.push_back({plane, SymmetryDistance(Q, grid, plane)});
  if (planes.empty()) return out;
  auto by_symmetry = [](const Mirror& a, const Mirror& b) { return a.symmetry_m < b.symmetry_m; };
  std::stable_sort(planes.begin(), planes.end(), by_symmetry);
  // Through an axis, the planes are refined in kMirrorFineDeg steps within one coarse step.
  if (const auto a = AxisOf(in.model.params)) {
    const std::size_t coarse = planes.size();
    for (std::size_t k = 0; k < coarse && planes[k].symmetry_m <= kMirrorMaxSymmetryRatio * planes[0].symmetry_m; ++k) {
      const double at = AngleAbout(*a, planes[k].plane.normal);
      for (double deg = at - kMirrorStepDeg + kMirrorFineDeg; deg < at + kMirrorStepDeg; deg += kMirrorFineDeg) {
        const core::Plane plane = ThroughAxis(*a, deg);
        planes.push_back({plane, SymmetryDistance(Q, grid, plane)});
      }
    }
    std::stable_sort(planes.begin(), planes.end(), by_symmetry);
  }
  std::optional<Mirror> best;
  core::TriangleMesh mirror;
  for (const Mirror& m : planes) {
    if (m.symmetry_m > kMirrorMaxSymmetryRatio * planes[0].symmetry_m || m.symmetry_m >= kSymmetryCapM) break;
    mirror = Mirrored(out.mesh, m.plane);
    const auto check = in.free_space->Test(mirror, kFreeMargin * in.threshold_m, kMirrorSamples, rng);
    const double plausibility = 1.0 - check.free_fraction();
    if (!best || plausibility > best->plausibility) best = Mirror{m.plane, m.symmetry_m, plausibility, false};
    if (plausibility >= 1.0 - kPlausibleFreeFraction) {
      best->accepted = true;
      break;
    }
  }
  out.mirror = best;
  if (!best || !best->accepted) return out;
  out.mesh.Append(mirror);
  return out;
}

}  // namespace s2g::modeling::internal
