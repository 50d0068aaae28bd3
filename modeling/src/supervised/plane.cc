// Bounded planes from seed points (../shared/papers/supervised-world-modeling-with-primitives.md,
// section 3.1): the seeds' least-squares plane, the 1-D segmentation within k sigma_z, the 2-D
// segmentation by ten bins and the 15% rule, wing-point removal and the convex hull.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "../plane_geometry.h"
#include "primed.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {
using core::Status;
using internal::Mm;
using internal::Primed;
using internal::kMinSigmaM;

namespace {

/// The one-seed plane grows in rounds: each takes, in every direction, the farthest point near the
/// mean elevation within a radius that starts at this many times the neighbours' radius and doubles
/// (ours: the paper takes the farthest point at once, which a slightly tilted first plane sends onto
/// any surface it crosses far away).
constexpr double kFirstReachFactor = 4.0;
constexpr int kMaxReachRounds = 12;

std::vector<double> Coordinate(const std::vector<Eigen::Vector3d>& q, const std::vector<int>& idx, int axis) {
  std::vector<double> c;
  c.reserve(idx.size());
  for (int i : idx) c.push_back(q[static_cast<std::size_t>(i)][axis]);
  return c;
}

// One pass of the 2-D segmentation along `axis`: the extent split into `bins` equal bins; from the
// fullest bin outwards, the first bin with fewer than `fraction` of its points is discarded with
// everything beyond it. Returns whether points were discarded.
bool TrimSparseBins(const std::vector<Eigen::Vector3d>& q, std::vector<int>& idx, int axis, int bins, double fraction) {
  if (idx.size() < 2) return false;
  const std::vector<double> c = Coordinate(q, idx, axis);
  const auto [lo_it, hi_it] = std::minmax_element(c.begin(), c.end());
  const double lo = *lo_it, w = (*hi_it - lo) / bins;
  if (!(w > 0)) return false;
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  auto bin = [&](double v) { return std::clamp(static_cast<int>((v - lo) / w), 0, bins - 1); };
  for (double v : c) ++count[static_cast<std::size_t>(bin(v))];
  const int fullest = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  const double limit = fraction * count[static_cast<std::size_t>(fullest)];
  int keep_lo = 0, keep_hi = bins - 1;
  for (int b = fullest - 1; b >= 0; --b)
    if (count[static_cast<std::size_t>(b)] < limit) {
      keep_lo = b + 1;
      break;
    }
  for (int b = fullest + 1; b < bins; ++b)
    if (count[static_cast<std::size_t>(b)] < limit) {
      keep_hi = b - 1;
      break;
    }
  if (keep_lo == 0 && keep_hi == bins - 1) return false;
  std::vector<int> kept;
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (const int b = bin(c[k]); b >= keep_lo && b <= keep_hi) kept.push_back(idx[k]);
  idx.swap(kept);
  return true;
}

// Wing-point removal along `axis` (section 3.1, figure 1): the extent along it is cut to where
// points lie both above and below the mean of the other axis, within the outermost of the `bins`
// regions at each end ("a function inspects the outermost regions for any wing points"), so that a
// plane whose outline is no rectangle keeps its inner part.
void TrimWings(const std::vector<Eigen::Vector3d>& q, std::vector<int>& idx, int axis, int bins) {
  if (idx.size() < 3) return;
  const int other = 1 - axis;
  double mean = 0;
  for (int i : idx) mean += q[static_cast<std::size_t>(i)][other];
  mean /= static_cast<double>(idx.size());
  double lo_above = INFINITY, hi_above = -INFINITY, lo_below = INFINITY, hi_below = -INFINITY;
  for (int i : idx) {
    const auto& p = q[static_cast<std::size_t>(i)];
    double& lo = p[other] > mean ? lo_above : lo_below;
    double& hi = p[other] > mean ? hi_above : hi_below;
    lo = std::min(lo, p[axis]);
    hi = std::max(hi, p[axis]);
  }
  const double lo_all = std::min(lo_above, lo_below), hi_all = std::max(hi_above, hi_below);
  const double region = (hi_all - lo_all) / bins;
  const double lo = std::min(std::max(lo_above, lo_below), lo_all + region);
  const double hi = std::max(std::min(hi_above, hi_below), hi_all - region);
  if (!(lo < hi)) return;
  std::vector<int> kept;
  for (int i : idx)
    if (const double v = q[static_cast<std::size_t>(i)][axis]; v >= lo && v <= hi) kept.push_back(i);
  idx.swap(kept);
}

// Points within band_sigmas x sigma of the plane z' = 0 (the 1-D segmentation), in primed coordinates.
std::vector<int> Band(const std::vector<Eigen::Vector3d>& q, double half_width) {
  std::vector<int> idx;
  for (std::size_t i = 0; i < q.size(); ++i)
    if (std::abs(q[i].z()) <= half_width) idx.push_back(static_cast<int>(i));
  return idx;
}

std::vector<Eigen::Vector3d> ToPrimed(const Primed& f, const Eigen::Matrix3Xd& data) {
  std::vector<Eigen::Vector3d> q(static_cast<std::size_t>(data.cols()));
  for (Eigen::Index i = 0; i < data.cols(); ++i) q[static_cast<std::size_t>(i)] = f.To(data.col(i));
  return q;
}

// The spread of the plane's neighbourhoods: the robust sigma of the z' of the points nearest each seed.
double SigmaZ(const Eigen::Matrix3Xd& data, const core::Plane& plane, const std::vector<Eigen::Vector3d>& seeds, int k) {
  std::vector<double> r;
  for (const auto& s : seeds)
    for (int i : internal::NearestColumns(data, s, k)) r.push_back(plane.SignedDistance(data.col(i)));
  return std::max(kMinSigmaM, internal::RobustSigma(r));
}

struct Initial {
  core::Plane plane;
  std::vector<Eigen::Vector3d> points;  // the seeds the plane is fitted to
  std::vector<int> neighbours;          // one seed: its nearest points (to check at the end)
  double sigma_z = 0;
};

Eigen::Matrix3Xd Matrix(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

// The one-seed start (section 3.1): the plane of the seed's nearest points, then in each direction the
// farthest point closest to their mean elevation angle off the plane, refitted.
std::optional<Initial> OneSeedStart(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& seed, const Eigen::Vector3d& view,
                                    const SupervisedOptions& o) {
  Initial init;
  init.neighbours = internal::NearestColumns(data, seed, o.plane_neighbours);
  init.points = {seed};
  for (int i : init.neighbours) init.points.push_back(data.col(i));
  auto plane = internal::LeastSquaresPlane(Matrix(init.points), view - seed);
  if (!plane) return std::nullopt;
  init.plane = *plane;
  init.sigma_z = SigmaZ(data, init.plane, {seed}, o.plane_neighbours);
  double reach = 0;
  for (int i : init.neighbours) reach = std::max(reach, (data.col(i) - seed).norm());
  reach *= kFirstReachFactor;
  for (int round = 0; round < kMaxReachRounds; ++round, reach *= 2) {
    // Elevation angles are taken from the seed's foot on the plane, where the least-squares plane's
    // points have mean elevation zero (ours: from the noisy seed itself, or averaged over the 50
    // nearest, the mean elevation is off by degrees and tilts the far picks out of the plane).
    const Eigen::Vector3d foot = seed - init.plane.SignedDistance(seed) * init.plane.normal;
    const Primed f = Primed::Along(init.plane.normal, foot, Eigen::Vector3d::UnitX());
    std::vector<double> best(static_cast<std::size_t>(o.plane_directions), 0.0);
    std::vector<int> pick(static_cast<std::size_t>(o.plane_directions), -1);
    bool reached_all = true;
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
      const Eigen::Vector3d q = f.To(data.col(i));
      const double rho = q.head<2>().norm();
      if (rho > reach) {
        reached_all = false;
        continue;
      }
      if (rho < 1e-6) continue;
      // Near the mean elevation: within the angle that band_sigmas x sigma_z subtends at this distance.
      if (std::abs(std::atan2(q.z(), rho)) > std::atan(o.band_sigmas * init.sigma_z / rho)) continue;
      const double phi = std::atan2(q.y(), q.x()) + M_PI;
      const auto dir = static_cast<std::size_t>(std::min<double>(o.plane_directions - 1, phi / (2 * M_PI) * o.plane_directions));
      if (rho > best[dir]) best[dir] = rho, pick[dir] = static_cast<int>(i);
    }
    // The picks of every round stay: each round reaches farther on a better plane.
    for (int i : pick)
      if (i >= 0) init.points.push_back(data.col(i));
    plane = internal::LeastSquaresPlane(Matrix(init.points), view - seed);
    if (!plane) return std::nullopt;
    init.plane = *plane;
    if (reached_all) break;
  }
  return init;
}

}  // namespace

SeedPlane SegmentPlane(const Eigen::Matrix3Xd& data, const std::vector<Eigen::Vector3d>& seeds_in,
                       const Eigen::Vector3d& view_point, const SupervisedOptions& o) {
  SeedPlane out;
  if (data.cols() < o.plane_neighbours || seeds_in.empty() || seeds_in.size() == 2) {
    out.status = Status::Fail("plane: needs one seed or at least three, and at least " +
                              std::to_string(o.plane_neighbours) + " scan points");
    return out;
  }
  // Each seed snaps to the nearest scan point.
  std::vector<Eigen::Vector3d> seeds;
  for (const auto& s : seeds_in) seeds.push_back(data.col(internal::NearestColumn(data, s)));
  const Eigen::Vector3d centre = Matrix(seeds).rowwise().mean();
  const bool one_seed = seeds.size() == 1;

  Initial init;
  if (one_seed) {
    auto start = OneSeedStart(data, seeds[0], view_point, o);
    if (!start) {
      out.status = Status::Fail("plane: the points nearest the seed are collinear");
      return out;
    }
    init = std::move(*start);
  } else {
    auto plane = internal::LeastSquaresPlane(Matrix(seeds), view_point - centre);
    if (!plane) {
      out.status = Status::Fail("plane: the seeds, snapped to the scan, are collinear");
      return out;
    }
    init.plane = *plane;
    init.points = seeds;
    init.sigma_z = SigmaZ(data, init.plane, seeds, o.plane_neighbours);
  }

  // The data rotated so that the plane is z' = 0 (x' horizontal where the plane is not), then the
  // 1-D segmentation.
  const Eigen::Vector3d on_plane = centre - init.plane.SignedDistance(centre) * init.plane.normal;
  // A level plane has no horizontal direction: x' then follows the seeds' longest spread, so that the
  // bins run along the sides of a rectangle the seeds were spread over.
  Eigen::Vector3d x_hint = Eigen::Vector3d::UnitX();
  if (!one_seed) {
    const Eigen::Matrix3Xd c = Matrix(seeds).colwise() - centre;
    x_hint = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c * c.transpose()).eigenvectors().col(2);
  }
  const Primed f = Primed::Along(init.plane.normal, on_plane, x_hint);
  const std::vector<Eigen::Vector3d> q = ToPrimed(f, data);
  std::vector<int> T = Band(q, o.band_sigmas * init.sigma_z);

  // 2-D segmentation: the seeds' bounding box grown about its centre, then the sparse bins.
  if (!one_seed) {
    Eigen::AlignedBox2d box;
    for (const auto& s : seeds) box.extend(f.To(s).head<2>());
    const Eigen::Vector2d c = box.center(), h = 0.5 * o.seed_box_growth * box.sizes();
    std::vector<int> kept;
    for (int i : T)
      if (((q[static_cast<std::size_t>(i)].head<2>() - c).array().abs() <= h.array()).all()) kept.push_back(i);
    T.swap(kept);
  }
  for (bool changed = true; changed;) {
    changed = TrimSparseBins(q, T, 0, o.bins, o.sparse_bin_fraction);
    changed |= TrimSparseBins(q, T, 1, o.bins, o.sparse_bin_fraction);
  }
  if (o.remove_wings) {
    TrimWings(q, T, 0, o.bins);
    TrimWings(q, T, 1, o.bins);
  }
  if (T.size() < 3) {
    out.status = Status::Fail("plane: fewer than 3 points left after the segmentation (sigma_z " + Mm(init.sigma_z) + ")");
    return out;
  }

  // The plane refitted on the segmented points (ours: the paper keeps the seeds' plane; thousands of
  // points fix its orientation far better than a few seeds), the band taken again about it within
  // the segmented extent, and the convex hull.
  auto refit = internal::LeastSquaresPlane(internal::Columns(data, T), init.plane.normal);
  if (!refit) {
    out.status = Status::Fail("plane: the segmented points are collinear");
    return out;
  }
  std::vector<double> res;
  for (int i : T) res.push_back(refit->SignedDistance(data.col(i)));
  const double sigma = std::max(kMinSigmaM, internal::RobustSigma(res));
  const internal::PlaneFrame pf(*refit);
  std::vector<Eigen::Vector2d> hull2;
  for (const auto& b : internal::Bound(*refit, data, T).boundary) hull2.push_back(pf.To2d(b));
  std::vector<int> inliers;
  for (Eigen::Index i = 0; i < data.cols(); ++i)
    if (std::abs(refit->SignedDistance(data.col(i))) <= o.band_sigmas * sigma &&
        internal::InsidePolygon(hull2, pf.To2d(data.col(i)), 0.0))
      inliers.push_back(static_cast<int>(i));
  auto final_plane = internal::LeastSquaresPlane(internal::Columns(data, inliers), refit->normal);
  out.plane = internal::Bound(final_plane ? *final_plane : *refit, data, inliers);
  out.inliers = std::move(inliers);
  out.sigma_z_m = init.sigma_z;
  double ss = 0;
  for (int i : out.inliers) ss += std::pow(out.plane.plane.SignedDistance(data.col(i)), 2);
  out.rms_m = std::sqrt(ss / static_cast<double>(out.inliers.size()));

  if (one_seed) {
    // The paper's caveat: the one-seed method needs the seed's nearest points on the plane. They are
    // when they lie about as close to it as to their own least-squares plane.
    std::vector<double> found, own;
    const auto own_plane = internal::LeastSquaresPlane(internal::Columns(data, init.neighbours), out.plane.plane.normal);
    for (int i : init.neighbours) {
      found.push_back(out.plane.plane.SignedDistance(data.col(i)));
      own.push_back(own_plane ? own_plane->SignedDistance(data.col(i)) : 0.0);
    }
    out.status = internal::NeighboursOnSurface("plane", found, own, o.max_neighbour_residual_ratio);
  }
  return out;
}

}  // namespace s2g::modeling
