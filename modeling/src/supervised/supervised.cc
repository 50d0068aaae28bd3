// A seed file's operations run in order into a world model (supervised.h).
#include "s2g/modeling/supervised.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "../plane_geometry.h"
#include "../visible_fraction.h"
#include "s2g/core/mesh.h"

namespace s2g::modeling {
using core::Status;

Status SupervisedOptions::Validate() const {
  if (!(band_sigmas > 0) || !(radius_sigmas > 0)) return Status::Fail("SupervisedOptions: band_sigmas and radius_sigmas must be positive");
  if (!(seed_box_growth >= 1)) return Status::Fail("SupervisedOptions: seed_box_growth must be at least 1");
  if (bins < 2 || !(sparse_bin_fraction >= 0 && sparse_bin_fraction < 1))
    return Status::Fail("SupervisedOptions: need bins >= 2 and sparse_bin_fraction in [0, 1)");
  if (plane_neighbours < 3 || cylinder_neighbours < 5)
    return Status::Fail("SupervisedOptions: need plane_neighbours >= 3 and cylinder_neighbours >= 5");
  if (!(arc_step_deg > 0 && arc_step_deg < 90) || !(sector_deg > 0 && sector_deg <= 180))
    return Status::Fail("SupervisedOptions: need arc_step_deg in (0, 90) and sector_deg in (0, 180]");
  if (!(max_neighbour_residual_ratio >= 1)) return Status::Fail("SupervisedOptions: max_neighbour_residual_ratio must be at least 1");
  if (!(min_neighbour_inlier_fraction >= 0 && min_neighbour_inlier_fraction <= 1))
    return Status::Fail("SupervisedOptions: min_neighbour_inlier_fraction must be in [0, 1]");
  if (!(max_neighbour_offset_sigmas > 0)) return Status::Fail("SupervisedOptions: max_neighbour_offset_sigmas must be positive");
  if (!(max_neighbour_departure_m > 0)) return Status::Fail("SupervisedOptions: max_neighbour_departure_m must be positive");
  if (!(max_arc_noise_ratio >= 1)) return Status::Fail("SupervisedOptions: max_arc_noise_ratio must be at least 1");
  if (!(max_curvature_radius_ratio >= 1)) return Status::Fail("SupervisedOptions: max_curvature_radius_ratio must be at least 1");
  if (mesh_segments < 3) return Status::Fail("SupervisedOptions: mesh_segments must be at least 3");
  return Status::Ok();
}

namespace {

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}
std::string Dir(const Eigen::Vector3d& v) { return "(" + Fixed(v.x(), 3) + ", " + Fixed(v.y(), 3) + ", " + Fixed(v.z(), 3) + ")"; }

// One modeled primitive while the operations run.
struct Item {
  SeedOpKind kind;
  std::optional<SeedPlane> plane;
  std::optional<SeedCylinder> cylinder;
  std::optional<SeedSurface> surface;
  std::optional<core::Box> box;
  std::optional<core::Plane> stands_on;
  std::vector<int> points;  // data columns
  bool support = false;     // a support plane (SeedOp::support)
  bool consumed = false;    // a box from planes replaced it
};

/// The seed of the surface samples of visible_fraction, and the distance within which a box's face
/// counts as seen (assumed: twice the 3-sigma band of the Sandia scanner's 4 mm noise).
constexpr std::uint64_t kVisibleSeed = 1;
constexpr double kBoxSeenM = 0.024;

/// Points this close to a modeled primitive belong to it, not to a random surface: its edges, which
/// its own segmentation leaves (assumed: 3 cm, a board's thickness and a few noise widths).
constexpr double kNearModelM = 0.03;

bool NearModel(const Item& it, const Eigen::Vector3d& p) {
  if (it.consumed) return false;
  if (it.plane) {
    const BoundedPlane& bp = it.plane->plane;
    if (std::abs(bp.plane.SignedDistance(p)) > kNearModelM) return false;
    const internal::PlaneFrame f(bp.plane);
    std::vector<Eigen::Vector2d> poly;
    for (const auto& b : bp.boundary) poly.push_back(f.To2d(b));
    return internal::InsidePolygon(poly, f.To2d(p), kNearModelM);
  }
  if (it.cylinder) {
    const core::Cylinder& c = it.cylinder->cylinder;
    const Eigen::Vector3d w = p - c.center;
    const double t = w.dot(c.axis);
    return std::abs(t) <= 0.5 * c.height + kNearModelM && (w - t * c.axis).norm() <= c.radius + kNearModelM;
  }
  if (it.box) {
    const Eigen::Vector3d q = it.box->rotation.transpose() * (p - it.box->center);
    return ((q.cwiseAbs() - 0.5 * it.box->size).array() <= kNearModelM).all();
  }
  return false;
}

// The mesh of a modeled primitive (empty for random surfaces and used-up planes).
core::TriangleMesh MeshOf(const Item& it, const SupervisedOptions& o) {
  if (it.consumed) return {};
  if (it.plane) return PlaneMesh(it.plane->plane);
  if (it.cylinder) return SeedCylinderMesh(*it.cylinder, o.mesh_segments);
  if (it.box) return core::MakeBoxMesh(*it.box);
  return {};
}

}  // namespace

SupervisedResult ModelSupervised(const core::PointCloud& cloud, const SeedFile& seeds, const SupervisedOptions& o) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  SupervisedResult result;
  std::vector<int> point_of_column;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.valid(i)) point_of_column.push_back(static_cast<int>(i));
  Eigen::Matrix3Xd data(3, static_cast<Eigen::Index>(point_of_column.size()));
  for (std::size_t k = 0; k < point_of_column.size(); ++k)
    data.col(static_cast<Eigen::Index>(k)) = cloud.xyz.col(point_of_column[k]).cast<double>();
  const Eigen::Vector3d view_point = cloud.X_WS.translation();
  std::vector<std::uint32_t> views;
  if (cloud.view.size() == cloud.size())
    for (int i : point_of_column) views.push_back(cloud.view[static_cast<std::size_t>(i)]);

  std::map<std::string, Item> items;
  std::vector<std::string> order;  // ids of the items, in operation order
  std::vector<bool> claimed(static_cast<std::size_t>(data.cols()), false);
  auto claim = [&](const std::vector<int>& pts) {
    for (int i : pts) claimed[static_cast<std::size_t>(i)] = true;
  };

  for (const SeedOp& op : seeds.ops) {
    SupervisedStep step;
    step.id = op.id;
    step.op = SeedOpName(op.kind);
    const std::string at = op.where.empty() ? op.id : op.where + " '" + op.id + "'";
    // Operations on others need them modeled.
    std::string missing;
    for (const auto& r : op.refs)
      if (!items.count(r) || items.at(r).consumed) missing += (missing.empty() ? "" : ", ") + r;
    if (!missing.empty()) {
      step.status = Status::Fail(at + ": " + step.op + ": needs " + missing + ", which failed or was used up");
      result.steps.push_back(step);
      continue;
    }
    Item item{op.kind, {}, {}, {}, {}, {}, {}, op.support, false};
    Status status;
    switch (op.kind) {
      case SeedOpKind::kPlane: {
        item.plane = SegmentPlane(data, op.seeds, view_point, o);
        status = item.plane->status;
        item.points = item.plane->inliers;
        step.rms_m = item.plane->rms_m;
        step.summary = "plane normal " + Dir(item.plane->plane.plane.normal) + ", d " + Fixed(item.plane->plane.plane.d, 4) + " m";
        break;
      }
      case SeedOpKind::kCylinder: {
        item.cylinder = SegmentCylinder(data, op.seeds, o, views);
        status = item.cylinder->status;
        item.points = item.cylinder->inliers;
        step.rms_m = item.cylinder->rms_m;
        const core::Cylinder& c = item.cylinder->cylinder;
        step.summary = "cylinder radius " + Fixed(c.radius * 1e3, 1) + " mm, axis " + Dir(c.axis) + ", height " + Fixed(c.height, 3) + " m";
        break;
      }
      case SeedOpKind::kRandomSurface: {
        const Eigen::Vector3d n = op.view_normal ? *op.view_normal : items.at(op.refs.at(0)).plane->plane.plane.normal;
        // The points no primitive claimed and none lies next to (its edges and ends, which its
        // segmentation left): the surface then runs under the primitives, which stand on it.
        std::vector<int> free;
        for (Eigen::Index i = 0; i < data.cols(); ++i)
          if (!claimed[static_cast<std::size_t>(i)] &&
              std::none_of(order.begin(), order.end(), [&](const std::string& id) { return NearModel(items.at(id), data.col(i)); }))
            free.push_back(static_cast<int>(i));
        std::vector<core::TriangleMesh> primitives;
        for (const auto& id : order) primitives.push_back(MeshOf(items.at(id), o));
        // (the mesh of a box from planes replaces those planes', which are used up)
        item.surface = TriangulateRegion(data, free, op.region, n, primitives);
        status = item.surface->status;
        for (int c : item.surface->points)
          if (c >= 0) item.points.push_back(c);  // the outlines' points are of no scan point
        step.summary = "random surface of " + std::to_string(item.surface->mesh.num_faces()) + " triangles";
        break;
      }
      case SeedOpKind::kIntersect:
      case SeedOpKind::kCorner: {
        // Each plane cut and extended at its line with each other one; twice, so that a plane's second
        // extension cannot leave it past its first line.
        for (int round = 0; round < 2 && status.ok(); ++round)
          for (const auto& a : op.refs)
            for (const auto& b : op.refs)
              if (a != b && status.ok())
                status = ExtendToIntersection(items.at(a).plane->plane, items.at(b).plane->plane.plane);
        if (status.ok() && op.kind == SeedOpKind::kCorner) {
          const auto corner = IntersectPlanes(items.at(op.refs[0]).plane->plane.plane, items.at(op.refs[1]).plane->plane.plane,
                                              items.at(op.refs[2]).plane->plane.plane);
          if (!corner) status = Status::Fail("corner: two of the planes are parallel");
          else step.summary = "corner at (" + Fixed(corner->x(), 4) + ", " + Fixed(corner->y(), 4) + ", " + Fixed(corner->z(), 4) + ") m";
        } else if (status.ok()) {
          const auto line = IntersectPlanes(items.at(op.refs[0]).plane->plane.plane, items.at(op.refs[1]).plane->plane.plane);
          step.summary = "intersection line along " + Dir(line->direction);
        }
        break;
      }
      case SeedOpKind::kCylinderOnPlane: {
        Item& cyl = items.at(op.refs[0]);
        const core::Plane& pl = items.at(op.refs[1]).plane->plane.plane;
        status = StandOnPlane(*cyl.cylinder, pl);
        if (status.ok()) {
          cyl.stands_on = pl;
          step.summary = op.refs[0] + " stands on " + op.refs[1] + ", height " + Fixed(cyl.cylinder->cylinder.height, 3) + " m";
        }
        break;
      }
      case SeedOpKind::kBoxFromPlanes: {
        auto box = BoxFromPlanes(items.at(op.refs[0]).plane->plane, items.at(op.refs[1]).plane->plane,
                                 items.at(op.refs[2]).plane->plane);
        status = box.status();
        if (box.ok()) {
          item.box = box.value();
          for (const auto& r : op.refs) {
            Item& p = items.at(r);
            p.consumed = true;
            item.points.insert(item.points.end(), p.points.begin(), p.points.end());
          }
          const Eigen::Vector3d sz = box.value().size * 1e3;
          step.summary = "box " + Fixed(sz.x(), 1) + " x " + Fixed(sz.y(), 1) + " x " + Fixed(sz.z(), 1) + " mm";
        }
        break;
      }
    }
    step.status = status.ok() ? status : Status::Fail(at + ": " + status.message());
    step.points = item.points.size();
    result.steps.push_back(step);
    if (!status.ok()) continue;
    if (item.plane || item.cylinder || item.surface || item.box) {
      claim(item.points);
      items[op.id] = std::move(item);
      order.push_back(op.id);
    }
  }

  // The world model: every primitive not used up, labelled 2.. in operation order.
  result.segment.assign(cloud.size(), core::kLabelNone);
  std::uint32_t label = core::kFirstObjectLabel;
  // Support planes (label 1) first: objects stand on the first, unless one says otherwise.
  for (const auto& id : order) {
    const Item& it = items.at(id);
    if (!it.plane || it.consumed || !it.support) continue;
    result.world.support_planes.push_back({core::kLabelSupport, it.plane->plane});
    for (int c : it.points) {
      std::uint32_t& s = result.segment[static_cast<std::size_t>(point_of_column[static_cast<std::size_t>(c)])];
      if (s == core::kLabelNone) s = core::kLabelSupport;
    }
  }
  std::optional<core::Plane> lowest_up;  // the first support, or else the lowest plane facing up
  if (!result.world.support_planes.empty()) lowest_up = result.world.support_planes.front().plane.plane;
  for (const auto& id : order) {
    const Item& it = items.at(id);
    if (!result.world.support_planes.empty() || !it.plane || it.consumed || it.plane->plane.plane.normal.z() <= std::cos(M_PI / 9))
      continue;
    const core::Plane& p = it.plane->plane.plane;
    if (!lowest_up || -p.d < -lowest_up->d) lowest_up = p;
  }
  for (const auto& id : order) {
    const Item& it = items.at(id);
    if (it.consumed || it.support) continue;
    ModeledObject m;
    m.label = label++;
    m.id = id;
    m.completion = "primitive";
    m.mesh = MeshOf(it, o);
    if (it.plane) {
      m.params = it.plane->plane;
      m.fit_rms_m = it.plane->rms_m;
    } else if (it.cylinder) {
      m.params = it.cylinder->cylinder;
      m.height_boundary = it.cylinder->heights;
      m.height_sector_deg = it.cylinder->sector_deg;
      m.fit_rms_m = it.cylinder->rms_m;
    } else if (it.surface) {
      m.params = Freeform{};
      m.mesh = it.surface->mesh;
      m.completion = "none";
    } else if (it.box) {
      m.params = *it.box;
    }
    m.stands_on = it.stands_on ? *it.stands_on : lowest_up.value_or(core::Plane{});
    m.fit_inliers = it.points.size();
    // A plane bounded by its own inliers' hull is seen by construction (as in the autonomous modeller);
    // the other primitives' surfaces are seen where a point they took lies within twice their band.
    if (it.plane || it.surface) {
      m.visible_fraction = 1.0;
    } else if (it.cylinder) {
      m.visible_fraction = internal::VisibleFraction(m.mesh, internal::Columns(data, it.points),
                                                     2.0 * o.radius_sigmas * it.cylinder->sigma_r_m, kVisibleSeed);
    } else if (it.box) {
      m.visible_fraction = internal::VisibleFraction(m.mesh, internal::Columns(data, it.points), kBoxSeenM, kVisibleSeed);
    }
    for (int c : it.points) {
      std::uint32_t& s = result.segment[static_cast<std::size_t>(point_of_column[static_cast<std::size_t>(c)])];
      if (s == core::kLabelNone) s = m.label, ++m.segment_points;
    }
    result.world.objects.push_back(std::move(m));
  }
  result.world.derived.up_source = "given";
  return result;
}

}  // namespace s2g::modeling
