#include "s2g/modeling/occupancy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "nearest.h"
#include "s2g/core/mesh.h"

namespace s2g::modeling {
using core::Status;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// The grid's voxels along each axis for a region and voxel edge (at least one), as doubles so that
// an oversized region is caught before anything is allocated.
Eigen::Vector3d DimsOf(const Eigen::AlignedBox3d& roi, double voxel_m) {
  return (roi.sizes() / voxel_m).array().ceil().max(1.0);
}

// Calls visit(index) on every voxel that the segment go -> gq (grid units: voxel edges, the grid's
// min corner at 0) crosses inside [0, dims), in order from go, including the voxel holding gq only
// when `last` (or when gq is outside the grid, where the segment's last voxel is where it leaves);
// stops, returning false, when visit does. The segment is clipped to the grid first (slab test), so
// a ray that never enters it costs nothing more.
// Amanatides & Woo's traversal, taking exactly as many steps as there are voxel boundaries between
// the first and the last voxel; the step's axis is chosen without branches (the axes alternate
// irregularly, so branches would be mispredicted). Rounding can only swap two steps where the
// segment passes within rounding of a voxel edge, which the bounds check keeps in the grid.
template <class Visit>
bool Traverse(const Eigen::Vector3d& go, const Eigen::Vector3d& gq, const Eigen::Vector3i& dims, bool last, Visit&& visit) {
  const Eigen::Vector3d d = gq - go;
  double t0 = 0.0, t1 = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (go[a] < 0.0 || go[a] > dims[a]) return true;
      continue;
    }
    double ta = -go[a] / d[a], tb = (dims[a] - go[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return true;
  bool end_inside = true;
  for (int a = 0; a < 3; ++a) end_inside = end_inside && gq[a] >= 0.0 && gq[a] < dims[a];
  const Eigen::Vector3d s = go + t0 * d, e = end_inside ? gq : Eigen::Vector3d(go + t1 * d);
  const std::ptrdiff_t stride[3] = {1, dims.x(), static_cast<std::ptrdiff_t>(dims.x()) * dims.y()};
  std::ptrdiff_t step[3], idx = 0;
  double t_max[3], t_delta[3];
  int total = 0;
  for (int a = 0; a < 3; ++a) {
    const int first = std::clamp(static_cast<int>(std::floor(s[a])), 0, dims[a] - 1);
    const int end = std::clamp(static_cast<int>(std::floor(e[a])), 0, dims[a] - 1);
    idx += first * stride[a];
    total += std::abs(end - first);
    const int dir = end > first ? 1 : -1;
    step[a] = dir * stride[a];
    t_delta[a] = d[a] != 0.0 ? 1.0 / std::abs(d[a]) : kInf;
    // t (along the whole segment) at which the ray leaves the first voxel along this axis; never,
    // for an axis it does not step along.
    const double boundary = dir > 0 ? first + 1.0 : first;
    t_max[a] = end == first ? kInf : (d[a] != 0.0 ? (boundary - go[a]) / d[a] : 0.0);
  }
  const std::size_t voxels = static_cast<std::size_t>(stride[2]) * static_cast<std::size_t>(dims.z());
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  for (int k = 0; k < total; ++k) {
    if (static_cast<std::size_t>(idx) < voxels && !visit(static_cast<std::size_t>(idx))) return false;
    const bool x = (tx <= ty) & (tx <= tz);
    const bool y = !x & (ty <= tz);
    const bool z = !(x | y);
    idx += x ? step[0] : y ? step[1] : step[2];
    tx += x ? t_delta[0] : 0.0;
    ty += y ? t_delta[1] : 0.0;
    tz += z ? t_delta[2] : 0.0;
  }
  if ((last || !end_inside) && static_cast<std::size_t>(idx) < voxels) return visit(static_cast<std::size_t>(idx));
  return true;
}
}  // namespace

Status OccupancyOptions::Validate() const {
  if (roi.isEmpty() || !roi.min().allFinite() || !roi.max().allFinite())
    return Status::Fail("occupancy: roi: empty or not finite");
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m))
    return Status::Fail("occupancy: voxel_m: " + std::to_string(voxel_m) + " (must be > 0)");
  const double voxels = DimsOf(roi, voxel_m).prod();
  if (!(voxels <= static_cast<double>(max_voxels)))
    return Status::Fail("occupancy: roi: " + std::to_string(voxels) + " voxels of " + std::to_string(voxel_m) +
                        " m exceed max_voxels (" + std::to_string(max_voxels) + ")");
  for (std::size_t k = 0; k < view_origins.size(); ++k)
    if (!view_origins[k].allFinite()) return Status::Fail("occupancy: view_origins[" + std::to_string(k) + "]: not finite");
  return Status::Ok();
}

core::Result<OccupancyGrid> OccupancyGrid::Build(const core::PointCloud& scan, const OccupancyOptions& options) {
  if (Status s = options.Validate(); !s) return s;
  const bool has_view = scan.view.size() == scan.size();
  OccupancyGrid g;
  g.voxel_m_ = options.voxel_m;
  g.dims_ = DimsOf(options.roi, options.voxel_m).cast<int>();
  g.roi_ = Eigen::AlignedBox3d(options.roi.min(), options.roi.min() + g.dims_.cast<double>() * options.voxel_m);
  const std::size_t voxels = static_cast<std::size_t>(g.dims_.prod());
  g.labels_.assign(voxels, Label::kUnknown);

  // The rays: each traced point and its origin, in grid units.
  const Eigen::Vector3d lo = g.roi_.min();
  const double inv = 1.0 / g.voxel_m_;
  if (options.view_origins.empty()) {
    g.origins_ = {scan.X_WS.translation()};
  } else {
    g.origins_ = options.view_origins;
  }
  std::vector<std::size_t> traced;
  traced.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const Eigen::Vector3d p = scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
    const Eigen::Vector3i v = g.VoxelOf(p);
    if (g.Inside(v)) g.labels_[g.Linear(v)] = Label::kOccupied;
    const std::uint32_t view = has_view ? scan.view[i] : 0u;
    if (options.view_origins.empty()) {
      if (view == 0) traced.push_back(i);
    } else if (view < options.view_origins.size()) {
      traced.push_back(i);
    } else {
      return Status::Fail("occupancy: point " + std::to_string(i) + " is of view " + std::to_string(view) + " but only " +
                          std::to_string(options.view_origins.size()) + " view_origins are given");
    }
  }
  g.rays_ = traced.size();

  // Each half of the rays marks the voxels it crosses in its own buffer; the union is the same
  // whichever thread ran first.
  std::vector<std::uint8_t> crossed[2];
  const bool parallel = traced.size() >= internal::kMinPointsForThreads;
  internal::SplitInTwo(traced.size(), parallel, [&](std::size_t begin, std::size_t end) {
    std::vector<std::uint8_t>& mark = crossed[begin == 0 ? 0 : 1];
    mark.assign(voxels, 0);
    for (std::size_t r = begin; r < end; ++r) {
      const std::size_t i = traced[r];
      const Eigen::Vector3d& o = g.origins_[options.view_origins.empty() || !has_view ? 0 : scan.view[i]];
      const Eigen::Vector3d p = scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
      Traverse((o - lo) * inv, (p - lo) * inv, g.dims_, false, [&mark](std::size_t idx) {
        mark[idx] = 1;
        return true;
      });
    }
  });
  for (std::size_t k = 0; k < voxels; ++k) {
    if (g.labels_[k] == Label::kOccupied) continue;
    const bool free = (!crossed[0].empty() && crossed[0][k]) || (!crossed[1].empty() && crossed[1][k]);
    if (free) g.labels_[k] = Label::kFree;
  }
  return g;
}

bool OccupancyGrid::NextToUnknown(const Eigen::Vector3i& v) const {
  for (int z = v.z() - 1; z <= v.z() + 1; ++z)
    for (int y = v.y() - 1; y <= v.y() + 1; ++y)
      for (int x = v.x() - 1; x <= v.x() + 1; ++x) {
        const Eigen::Vector3i u(x, y, z);
        if (!Inside(u) || labels_[Linear(u)] == Label::kUnknown) return true;
      }
  return false;
}

Eigen::Vector3i OccupancyGrid::VoxelOf(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d g = ((p_world - roi_.min()) / voxel_m_).array().floor();
  // Far outside (or NaN): any index outside the grid.
  if (!((g.array() > -1.0).all() && (g.array() < dims_.cast<double>().array()).all())) return Eigen::Vector3i::Constant(-1);
  return g.cast<int>();
}

OccupancyGrid::Label OccupancyGrid::At(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3i v = VoxelOf(p_world);
  return Inside(v) ? labels_[Linear(v)] : Label::kUnknown;
}

std::size_t OccupancyGrid::Count(Label label) const {
  return static_cast<std::size_t>(std::count(labels_.begin(), labels_.end(), label));
}

FreeSpaceCheck OccupancyGrid::Test(const core::TriangleMesh& mesh, double margin_m, std::size_t n, core::Rng& rng) const {
  FreeSpaceCheck c;
  if (mesh.empty()) return c;
  const Eigen::Matrix3Xd s = core::SampleSurface(mesh, n, rng);
  const Eigen::Vector3d lo = roi_.min();
  const double inv = 1.0 / voxel_m_;
  auto free = [this](std::size_t idx) { return labels_[idx] == Label::kFree; };
  for (Eigen::Index k = 0; k < s.cols(); ++k) {
    const Eigen::Vector3d p = s.col(k);
    const Eigen::Vector3i v = VoxelOf(p);
    if (!Inside(v)) continue;
    ++c.samples;
    // At the edge of the seen-through space (a silhouette's voxels, crossed by the rays passing
    // beside the object): not judged free (on the unorganized box_can scan, 13 of the pipeline's
    // 1500 samples of the can's cylinder are free without this).
    if (NextToUnknown(v)) continue;
    // Seen through from some origin: every voxel of the ray, from where it enters the region to
    // margin_m beyond p, is free (the image test's "the return lies more than the margin beyond").
    for (const Eigen::Vector3d& o : origins_) {
      const Eigen::Vector3d ray = p - o;
      if (!(ray.norm() > 0)) continue;
      const Eigen::Vector3d beyond = p + margin_m * ray.normalized();
      if (Inside(VoxelOf(beyond)) && Traverse((o - lo) * inv, (beyond - lo) * inv, dims_, true, free)) {
        ++c.free;
        break;
      }
    }
  }
  return c;
}

}  // namespace s2g::modeling
