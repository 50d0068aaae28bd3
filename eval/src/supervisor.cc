#include "s2g/eval/supervisor.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "s2g/core/rng.h"

namespace s2g::eval {
using core::Status;
using modeling::SeedOp;
using modeling::SeedOpKind;

Status SupervisorOptions::Validate() const {
  if (!(plane_seeds == 1 || plane_seeds >= 3)) return Status::Fail("supervisor: plane_seeds must be 1 or at least 3");
  if (cylinder_seeds != 1 && cylinder_seeds != 4) return Status::Fail("supervisor: cylinder_seeds must be 1 or 4");
  if (!(pick_error_m >= 0)) return Status::Fail("supervisor: pick_error_m must not be negative");
  if (min_points < 1) return Status::Fail("supervisor: min_points must be at least 1");
  return Status::Ok();
}

namespace {

/// Faces meet when they come this close (assumed: the scans' noise is millimetres, a gap this wide
/// is no shared edge) and lie at least this far from parallel.
constexpr double kMeetM = 0.02;
const double kMinMeetSine = std::sin(30.0 * M_PI / 180.0);
/// A cylinder stands on a face whose plane holds its base centre within this and whose normal is
/// within this angle of its axis (assumed).
constexpr double kStandM = 0.01;
const double kStandCos = std::cos(5.0 * M_PI / 180.0);
/// The observed extent of a surface: these quantiles of its points' coordinates (robust to strays).
constexpr double kExtentQuantile = 0.02;
/// Even seeds lie on an ellipse of this fraction of the observed extent about its middle; clustered
/// ones on one of this (assumed).
constexpr double kEvenSpread = 0.4;
constexpr double kClusteredSpread = 0.1;
/// A random surface's region stays this far inside the terrain's footprint and this far beyond its
/// heights (assumed: a few noise widths).
constexpr double kRegionInsetM = 0.02;
const char* const kFaceNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};

double Quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

SupervisedTarget BoxFace(const core::Box& b, int face) {
  SupervisedTarget t;
  const int a = face / 2;
  const double sign = face % 2 ? 1.0 : -1.0;
  const Eigen::Vector3d n = sign * b.rotation.col(a);
  t.face_center = b.center + 0.5 * b.size[a] * n;
  t.plane = {n, -n.dot(t.face_center)};
  t.face_u = b.rotation.col((a + 1) % 3);
  t.face_v = b.rotation.col((a + 2) % 3);
  t.face_size = Eigen::Vector2d(b.size[(a + 1) % 3], b.size[(a + 2) % 3]);
  return t;
}

// A target that is a whole object (a cylinder's side, a terrain: part 0), named as the object.
SupervisedTarget WholeObject(SupervisedTarget::Kind kind, const scenes::SceneObject& obj, std::size_t points) {
  SupervisedTarget t;
  t.kind = kind;
  t.id = obj.name;
  t.label = obj.label;
  t.points = points;
  return t;
}

// Distance from p to the face rectangle of t.
double DistanceToFace(const SupervisedTarget& t, const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - t.face_center;
  const double u = std::clamp(w.dot(t.face_u), -0.5 * t.face_size.x(), 0.5 * t.face_size.x());
  const double v = std::clamp(w.dot(t.face_v), -0.5 * t.face_size.y(), 0.5 * t.face_size.y());
  return (p - (t.face_center + u * t.face_u + v * t.face_v)).norm();
}

// Whether a's border comes within kMeetM of b's rectangle (sampled along a's edges).
bool BorderNear(const SupervisedTarget& a, const SupervisedTarget& b) {
  constexpr int kSamples = 40;
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k <= kSamples; ++k) {
      const double s = -0.5 + static_cast<double>(k) / kSamples;
      const Eigen::Vector2d uv = e < 2 ? Eigen::Vector2d(s, e == 0 ? -0.5 : 0.5) : Eigen::Vector2d(e == 2 ? -0.5 : 0.5, s);
      const Eigen::Vector3d p = a.face_center + uv.x() * a.face_size.x() * a.face_u + uv.y() * a.face_size.y() * a.face_v;
      if (DistanceToFace(b, p) <= kMeetM) return true;
    }
  return false;
}

bool FacesMeet(const SupervisedTarget& a, const SupervisedTarget& b) {
  return a.plane.normal.cross(b.plane.normal).norm() >= kMinMeetSine && (BorderNear(a, b) || BorderNear(b, a));
}

// The scan point (of `pts`) nearest to each 2-D target in the coordinates `coord` gives the points.
Eigen::Vector3d NearestPick(const core::PointCloud& scan, const std::vector<int>& pts, const std::vector<Eigen::Vector2d>& coord,
                            const Eigen::Vector2d& target) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < pts.size(); ++k)
    if ((coord[k] - target).squaredNorm() < (coord[best] - target).squaredNorm()) best = k;
  return scan.xyz.col(pts[best]).cast<double>();
}

// Targets in a surface's 2-D coordinates: n on an ellipse about the middle of the observed extent
// (one: the middle).
std::vector<Eigen::Vector2d> Layout(const std::vector<Eigen::Vector2d>& coord, int n, SeedLayout layout) {
  std::vector<double> xs, ys;
  for (const auto& c : coord) xs.push_back(c.x()), ys.push_back(c.y());
  const Eigen::Vector2d lo(Quantile(xs, kExtentQuantile), Quantile(ys, kExtentQuantile));
  const Eigen::Vector2d hi(Quantile(xs, 1 - kExtentQuantile), Quantile(ys, 1 - kExtentQuantile));
  const Eigen::Vector2d mid = 0.5 * (lo + hi), half = (layout == SeedLayout::kEven ? kEvenSpread : kClusteredSpread) * (hi - lo);
  if (n == 1) return {mid};
  std::vector<Eigen::Vector2d> out;
  for (int k = 0; k < n; ++k) {
    const double a = M_PI / 4 + 2 * M_PI * k / n;
    out.push_back(mid + Eigen::Vector2d(half.x() * std::cos(a), half.y() * std::sin(a)));
  }
  return out;
}

}  // namespace

core::Result<Supervision> Supervise(const scenes::Scene& scene, const core::PointCloud& scan, const SupervisorOptions& o) {
  if (Status s = o.Validate(); !s) return s;
  if (scan.part.size() != scan.size() || !scan.has_labels())
    return Status::Fail("supervise: the scan needs the label and part fields (s2g scans of scenes have them)");
  // The scan's points of each (label, part).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<int>> points;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i) && scan.label[i] != core::kLabelNone) points[{scan.label[i], scan.part[i]}].push_back(static_cast<int>(i));
  auto visible = [&](std::uint32_t label, std::uint32_t part) -> const std::vector<int>* {
    const auto it = points.find({label, part});
    return it != points.end() && it->second.size() >= o.min_points ? &it->second : nullptr;
  };

  core::Rng rng(o.seed, 0x5EED);
  auto pick_error = [&] {
    // z first: the order GCC evaluated the three draws in as the constructor's arguments (C++ leaves it
    // unspecified; clang's is x first), kept so that each seed gives the picks it gave.
    const double z = rng.Normal(0, o.pick_error_m), y = rng.Normal(0, o.pick_error_m), x = rng.Normal(0, o.pick_error_m);
    return Eigen::Vector3d(x, y, z);
  };
  Supervision out;
  out.seeds.source = "the simulated supervisor";
  std::vector<SeedOp> planes, cylinders, surfaces;
  std::vector<int> plane_target, cylinder_target;  // indices into out.targets

  auto add_face = [&](SupervisedTarget t, const std::string& name, std::uint32_t label, int face) {
    const auto* pts = visible(label, static_cast<std::uint32_t>(face));
    if (!pts || t.face_size.minCoeff() < o.min_face_size_m) return;
    t.kind = SupervisedTarget::Kind::kPlane;
    t.id = name + kFaceNames[face];
    t.label = label;
    t.part = static_cast<std::uint32_t>(face);
    t.points = pts->size();
    std::vector<Eigen::Vector2d> coord;
    for (int i : *pts) {
      const Eigen::Vector3d w = scan.xyz.col(i).cast<double>() - t.face_center;
      coord.emplace_back(w.dot(t.face_u), w.dot(t.face_v));
    }
    SeedOp op;
    op.kind = SeedOpKind::kPlane;
    op.id = t.id;
    op.support = label == core::kLabelSupport && face == 5;  // the support's top
    for (const auto& target : Layout(coord, o.plane_seeds, o.layout)) op.seeds.push_back(NearestPick(scan, *pts, coord, target) + pick_error());
    planes.push_back(op);
    plane_target.push_back(static_cast<int>(out.targets.size()));
    out.targets.push_back(t);
  };

  if (scene.support)
    for (int f = 0; f < 6; ++f) add_face(BoxFace(*scene.support, f), "support", core::kLabelSupport, f);
  for (const auto& obj : scene.objects) {
    if (const auto* box = std::get_if<core::Box>(&obj.primitive)) {
      for (int f = 0; f < 6; ++f) add_face(BoxFace(*box, f), obj.name, obj.label, f);
    } else if (const auto* cyl = std::get_if<core::Cylinder>(&obj.primitive)) {
      const auto* pts = visible(obj.label, 0);
      if (!pts) continue;
      SupervisedTarget t = WholeObject(SupervisedTarget::Kind::kCylinder, obj, pts->size());
      t.cylinder = *cyl;
      // Seeds in (angle x radius, height) about the true axis: the first two along it.
      const Eigen::Vector3d ux = core::AnyOrthogonal(cyl->axis), uy = cyl->axis.cross(ux);
      Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
      for (int i : *pts) {
        const Eigen::Vector3d w = scan.xyz.col(i).cast<double>() - cyl->center;
        mean_dir += Eigen::Vector2d(w.dot(ux), w.dot(uy)).normalized();
      }
      const double a0 = std::atan2(mean_dir.y(), mean_dir.x());
      std::vector<Eigen::Vector2d> coord;
      for (int i : *pts) {
        const Eigen::Vector3d w = scan.xyz.col(i).cast<double>() - cyl->center;
        const double a = std::remainder(std::atan2(w.dot(uy), w.dot(ux)) - a0, 2 * M_PI);
        coord.emplace_back(a * cyl->radius, w.dot(cyl->axis));
      }
      std::vector<Eigen::Vector2d> targets = Layout(coord, 1, o.layout);
      if (o.cylinder_seeds == 4) {
        const Eigen::Vector2d mid = targets[0];
        const auto ring = Layout(coord, 4, o.layout);  // ring[k] = mid + half (cos, sin)(45 + 90 k)
        const Eigen::Vector2d half((ring[0] - mid).x() * std::sqrt(2.0), (ring[0] - mid).y() * std::sqrt(2.0));
        targets = {mid - Eigen::Vector2d(0, half.y()), mid + Eigen::Vector2d(0, half.y()), mid - Eigen::Vector2d(half.x(), 0),
                   mid + Eigen::Vector2d(half.x(), 0)};
      }
      SeedOp op;
      op.kind = SeedOpKind::kCylinder;
      op.id = t.id;
      for (const auto& target : targets) op.seeds.push_back(NearestPick(scan, *pts, coord, target) + pick_error());
      cylinders.push_back(op);
      cylinder_target.push_back(static_cast<int>(out.targets.size()));
      out.targets.push_back(t);
    } else if (obj.terrain) {
      const auto* pts = visible(obj.label, 0);
      if (!pts) continue;
      const SupervisedTarget t = WholeObject(SupervisedTarget::Kind::kTerrain, obj, pts->size());
      SeedOp op;
      op.kind = SeedOpKind::kRandomSurface;
      op.id = t.id;
      // The box a person drags over the rough surface: its footprint, inset so that the solid's
      // vertical skirts stay out, from just below its lowest point to just above its highest.
      op.view_normal = obj.X_WO.rotation().col(2);
      const auto& h = *obj.terrain;
      const Eigen::Vector3d lo(h.x0 + kRegionInsetM, h.y0 + kRegionInsetM, h.z.minCoeff() - kRegionInsetM);
      const Eigen::Vector3d hi(h.x0 + (h.z.rows() - 1) * h.dx - kRegionInsetM, h.y0 + (h.z.cols() - 1) * h.dy - kRegionInsetM,
                               h.z.maxCoeff() + kRegionInsetM);
      op.region = Eigen::AlignedBox3d(obj.X_WO * lo, obj.X_WO * hi);
      surfaces.push_back(op);
      out.targets.push_back(t);
    }
  }
  for (auto* ops : {&planes, &cylinders, &surfaces}) out.seeds.ops.insert(out.seeds.ops.end(), ops->begin(), ops->end());
  if (!o.build) return out;

  // Model building: corners of three mutually meeting planes, intersections of the other meeting
  // pairs, cylinders on the planes their bases stand on, and boxes from three visible faces.
  const std::size_t P = plane_target.size();
  auto T = [&](std::size_t k) -> const SupervisedTarget& { return out.targets[static_cast<std::size_t>(plane_target[k])]; };
  std::vector<std::vector<bool>> meet(P, std::vector<bool>(P, false));
  for (std::size_t a = 0; a < P; ++a)
    for (std::size_t b = a + 1; b < P; ++b) meet[a][b] = meet[b][a] = FacesMeet(T(a), T(b));
  std::vector<std::vector<bool>> in_corner(P, std::vector<bool>(P, false));
  int corners = 0;
  for (std::size_t a = 0; a < P; ++a)
    for (std::size_t b = a + 1; b < P; ++b)
      for (std::size_t c = b + 1; c < P; ++c)
        if (meet[a][b] && meet[a][c] && meet[b][c]) {
          SeedOp op;
          op.kind = SeedOpKind::kCorner;
          op.id = "corner" + std::to_string(++corners);
          op.refs = {T(a).id, T(b).id, T(c).id};
          out.seeds.ops.push_back(op);
          in_corner[a][b] = in_corner[b][a] = in_corner[a][c] = in_corner[c][a] = in_corner[b][c] = in_corner[c][b] = true;
        }
  for (std::size_t a = 0; a < P; ++a)
    for (std::size_t b = a + 1; b < P; ++b)
      if (meet[a][b] && !in_corner[a][b]) {
        SeedOp op;
        op.kind = SeedOpKind::kIntersect;
        op.id = T(a).id + "^" + T(b).id;
        op.refs = {T(a).id, T(b).id};
        out.seeds.ops.push_back(op);
      }
  for (int ci : cylinder_target) {
    const core::Cylinder& c = out.targets[static_cast<std::size_t>(ci)].cylinder;
    for (std::size_t k = 0; k < P; ++k) {
      const SupervisedTarget& f = T(k);
      bool stands = false;
      for (double end : {-0.5, 0.5}) {
        const Eigen::Vector3d base = c.center + end * c.height * c.axis;
        stands |= std::abs(f.plane.SignedDistance(base)) <= kStandM && std::abs(f.plane.normal.dot(c.axis)) >= kStandCos &&
                  DistanceToFace(f, base) <= kStandM;
      }
      if (!stands) continue;
      SeedOp op;
      op.kind = SeedOpKind::kCylinderOnPlane;
      op.id = out.targets[static_cast<std::size_t>(ci)].id + "_on_" + f.id;
      op.refs = {out.targets[static_cast<std::size_t>(ci)].id, f.id};
      out.seeds.ops.push_back(op);
      break;
    }
  }
  // A box with three visible faces on different axes: one from each axis, the most seen.
  std::map<std::uint32_t, std::array<int, 3>> box_faces;  // label -> plane index per box axis
  for (std::size_t k = 0; k < P; ++k) {
    const SupervisedTarget& f = T(k);
    if (f.label == core::kLabelSupport) continue;
    auto& slot = box_faces.try_emplace(f.label, std::array<int, 3>{-1, -1, -1}).first->second[f.part / 2];
    if (slot < 0 || T(static_cast<std::size_t>(slot)).points < f.points) slot = static_cast<int>(k);
  }
  for (const auto& [label, faces] : box_faces) {
    if (std::any_of(faces.begin(), faces.end(), [](int k) { return k < 0; })) continue;
    SeedOp op;
    op.kind = SeedOpKind::kBoxFromPlanes;
    const SupervisedTarget& first = T(static_cast<std::size_t>(faces[0]));
    op.id = first.id.substr(0, first.id.size() - 2) + "_box";
    for (int k : faces) op.refs.push_back(T(static_cast<std::size_t>(k)).id);
    out.seeds.ops.push_back(op);
  }
  return out;
}

}  // namespace s2g::eval
