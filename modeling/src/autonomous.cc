#include "s2g/modeling/autonomous.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <utility>
#include <cmath>

#include "candidates.h"
#include "freeform.h"
#include "nearest.h"
#include "remainder.h"
#include "union_find.h"
#include "plane_geometry.h"
#include "point_grid.h"
#include "visible_fraction.h"
#include "robust_stats.h"
#include "s2g/modeling/clusters.h"
#include "s2g/modeling/free_space.h"
#include "s2g/modeling/normals.h"
#include "s2g/modeling/preprocess.h"
#include "s2g/modeling/rsd.h"
#include "s2g/core/mesh.h"

namespace s2g::modeling {
using core::Status;

Status AutonomousOptions::Validate() const {
  if (up && !(up->norm() > 0.5)) return Status::Fail("AutonomousOptions: up must be a non-zero direction");
  if (up_sample_points < 100 || up_plane_threshold_m <= 0 || up_max_planes < 1 ||
      !(up_min_plane_fraction > 0 && up_min_plane_fraction < 1) ||
      !(up_max_from_image_up_deg > 0 && up_max_from_image_up_deg <= 180))
    return Status::Fail("AutonomousOptions: up detection needs up_sample_points >= 100, up_plane_threshold_m > 0, "
                        "up_max_planes >= 1, up_min_plane_fraction in (0, 1), up_max_from_image_up_deg in (0, 180]");
  if (mesh_segments < 3) return Status::Fail("AutonomousOptions: mesh_segments must be at least 3");
  if (freeform_stride < 1) return Status::Fail("AutonomousOptions: freeform_stride must be at least 1");
  if (Status s = clean.Validate(); !s) return Status::Fail("AutonomousOptions: " + s.message());
  if (normal_neighbours < 3) return Status::Fail("AutonomousOptions: normal_neighbours must be at least 3");
  if (!(jump_edge_max_angle_deg >= 0 && jump_edge_max_angle_deg < 90))
    return Status::Fail("AutonomousOptions: jump_edge_max_angle_deg must be in [0, 90)");
  if (support_threshold_m <= 0 || cluster_tolerance_m <= 0 || min_inlier_threshold_m <= 0)
    return Status::Fail("AutonomousOptions: thresholds must be positive");
  if (max_supports < 1 || !(shelf_min_length_m > 0))
    return Status::Fail("AutonomousOptions: need max_supports >= 1 and shelf_min_length_m > 0");
  if (min_cluster_points < 1 || max_cluster_points < min_cluster_points)
    return Status::Fail("AutonomousOptions: need 1 <= min_cluster_points <= max_cluster_points");
  return Status::Ok();
}

namespace {
using internal::MadSigma;
using internal::RobustExtreme;
using internal::Candidate;
using internal::Bound;
using internal::Columns;
using internal::InsidePolygon;
using internal::PlaneFrame;

// 0, 1, ..., n - 1: every point of a set.
std::vector<int> AllOf(std::size_t n) {
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return all;
}


}  // namespace

double AngleFromImageUp(const Eigen::Vector3d& direction, const core::Pose& X_WS) {
  const Eigen::Vector3d image_up = -(X_WS.linear() * Eigen::Vector3d::UnitY());
  return std::acos(std::clamp(direction.normalized().dot(image_up), -1.0, 1.0)) * 180 / M_PI;
}

UpDetection DetectUp(const Eigen::Matrix3Xd& points, const core::Pose& X_WS, const AutonomousOptions& o,
                     core::Rng& rng) {
  UpDetection out;
  const Eigen::Index n = points.cols();
  const Eigen::Index step = std::max<Eigen::Index>(1, n / o.up_sample_points);
  Eigen::Matrix3Xd sample(3, (n + step - 1) / step);
  for (Eigen::Index i = 0, k = 0; i < n; i += step) sample.col(k++) = points.col(i);
  const Eigen::Vector3d viewpoint = X_WS.translation();
  const auto min_inliers = static_cast<std::size_t>(o.up_min_plane_fraction * static_cast<double>(sample.cols()));
  struct Found {
    Eigen::Vector3d normal;
    double angle_deg;
    std::size_t inliers;
  };
  std::vector<Found> planes;
  PlaneFitOptions po;
  po.inlier_threshold_m = o.up_plane_threshold_m;
  for (int round = 0; round < o.up_max_planes && static_cast<std::size_t>(sample.cols()) >= std::max<std::size_t>(min_inliers, 3); ++round) {
    const PlaneFit fit = FitPlane(sample, po, rng);
    if (!fit.status.ok() || fit.inliers.size() < min_inliers) break;
    Eigen::Vector3d normal = fit.plane.normal;
    if (fit.plane.SignedDistance(viewpoint) < 0) normal = -normal;  // towards the sensor
    planes.push_back({normal, AngleFromImageUp(normal, X_WS), fit.inliers.size()});
    std::vector<bool> inlier(static_cast<std::size_t>(sample.cols()), false);
    for (int i : fit.inliers) inlier[static_cast<std::size_t>(i)] = true;
    Eigen::Matrix3Xd rest(3, sample.cols() - static_cast<Eigen::Index>(fit.inliers.size()));
    for (Eigen::Index i = 0, k = 0; i < sample.cols(); ++i)
      if (!inlier[static_cast<std::size_t>(i)]) rest.col(k++) = sample.col(i);
    sample = std::move(rest);
  }
  if (planes.empty()) {
    out.status = Status::Fail("no plane holds " + std::to_string(static_cast<int>(100 * o.up_min_plane_fraction)) +
                              "% of the points, so up cannot be detected (give --up)");
    return out;
  }
  const Found* best = nullptr;
  for (const auto& p : planes)  // the largest below the sensor...
    if (p.angle_deg <= o.up_max_from_image_up_deg && (!best || p.inliers > best->inliers)) best = &p;
  if (!best)  // ...or the one nearest to below it
    best = &*std::min_element(planes.begin(), planes.end(), [](const Found& a, const Found& b) { return a.angle_deg < b.angle_deg; });
  out.up = best->normal;
  return out;
}

namespace {
// ---------------------------------------------------------------------------------------- stages
// The scan's points with a return, as doubles, and the index of each in the scan.
struct ValidPoints {
  Eigen::Matrix3Xd P;
  std::vector<int> index;
};
// Stage "valid points": the points with a return, without the veiling points of an organized scan.
ValidPoints Valid(const core::PointCloud& scan, double jump_edge_max_angle_deg) {
  ValidPoints v;
  v.index.reserve(scan.size());
  const std::vector<bool> veil = jump_edge_max_angle_deg > 0 ? JumpEdgePoints(scan, jump_edge_max_angle_deg) : std::vector<bool>{};
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid(i) && (veil.empty() || !veil[i])) v.index.push_back(static_cast<int>(i));
  v.P.resize(3, static_cast<Eigen::Index>(v.index.size()));
  for (std::size_t k = 0; k < v.index.size(); ++k) v.P.col(static_cast<Eigen::Index>(k)) = scan.xyz.col(v.index[k]).cast<double>();
  return v;
}

// A modeled object and its points (indices into the valid points).
struct Segment {
  ModeledObject object;
  std::vector<int> points;
};

// Fewer returns than this hold no scene to model (a support plane and an object need more; chosen,
// not from the papers): the model is empty, with that reason.
constexpr std::size_t kMinScenePoints = 100;

// Stage "support": the dominant plane within support_max_tilt_deg of up. A first fit at the nominal
// threshold measures the noise on it; the final inliers lie within 3 sigma of the noise at their range.
// Range sensors' noise grows with range (the Kinect's with its square), so the noise is measured per
// kRangeBinM of range: robust sigma (1.4826 x median |d|) of the support's points near the plane.
constexpr double kRangeBinM = 0.25;
// A support surface: its plane (normal up, towards the sensor), its points and their bounds. A point
// is over the board when its projection lies within kHullMarginM of the bounds (assumed).
constexpr double kHullMarginM = 0.02;
struct Board {
  core::Plane plane;
  std::vector<int> inliers;
  BoundedPlane bounded;
  std::vector<Eigen::Vector2d> hull;  // the bounds in PlaneFrame(plane)
  void SetBounds(const Eigen::Matrix3Xd& P) {
    bounded = Bound(plane, P, inliers);
    const PlaneFrame f(plane);
    hull.clear();
    for (const auto& b : bounded.boundary) hull.push_back(f.To2d(b));
  }
  bool Holds(const Eigen::Vector3d& p) const { return InsidePolygon(hull, PlaneFrame(plane).To2d(p), kHullMarginM); }
};
struct Support {
  std::vector<Board> boards;  // the dominant one first, then the shelves (FindShelves)
  double noise_sigma_m = 0.0, threshold_m = 0.0;
  std::vector<double> sigma_by_range;  // per kRangeBinM bin (the overall sigma where a bin is sparse)
  Status status;
  double Sigma(double range) const {
    const auto b = static_cast<std::size_t>(range / kRangeBinM);
    return b < sigma_by_range.size() ? sigma_by_range[b] : sigma_by_range.back();
  }
};
// The supports are found by RANSAC with normals (issue 6, step 4) on an even subsample of the scan
// (kSupportSamplePoints, assumed: a table holds thousands of them, and the normals of more cost more
// than the rest of the stage), each point's normal from its normal_neighbours nearest in the
// sample: an inlier lies within the threshold and its normal within kSupportNormalDeg of the plane's,
// so that neither an object's side near the table nor the strip of a table's front edge counts
// (assumed; PCA normals on the Kinect's noise are a few degrees off). The supports' points are then
// taken from the whole scan by their distance.
constexpr double kSupportNormalDeg = 20.0;
constexpr Eigen::Index kSupportSamplePoints = 8000;
struct NormalSample {
  std::vector<int> index;  // into the points
  Eigen::Matrix3Xd p, n;
};
NormalSample SampleNormals(const Eigen::Matrix3Xd& P, const Eigen::Vector3d& viewpoint, const AutonomousOptions& o) {
  NormalSample s;
  const Eigen::Index step = std::max<Eigen::Index>(1, P.cols() / kSupportSamplePoints);
  for (Eigen::Index i = 0; i < P.cols(); i += step) s.index.push_back(static_cast<int>(i));
  s.p = Columns(P, s.index);
  s.n = EstimateNormals(P, s.index, o.normal_neighbours, viewpoint);
  return s;
}
// The sample's points for which keep(index) holds.
NormalSample Subset(const NormalSample& s, const std::function<bool(int)>& keep) {
  std::vector<int> cols;
  for (std::size_t k = 0; k < s.index.size(); ++k)
    if (keep(s.index[k])) cols.push_back(static_cast<int>(k));
  NormalSample out{{}, Columns(s.p, cols), Columns(s.n, cols)};
  for (int k : cols) out.index.push_back(s.index[static_cast<std::size_t>(k)]);
  return out;
}
// The plane of the sample's RANSAC with normals, refined on the points `P` by their distance.
PlaneFit FitWithNormals(const NormalSample& s, const Eigen::Matrix3Xd& P, PlaneFitOptions po, core::Rng& rng) {
  PlaneFitOptions with = po;
  with.normals = &s.n;
  with.normal_threshold_deg = kSupportNormalDeg;
  const PlaneFit found = FitPlane(s.p, with, rng);
  return found.status.ok() ? RefinePlane(P, found.plane, po) : found;
}

Support FindSupport(const Eigen::Matrix3Xd& P, const NormalSample& sample, const Eigen::Vector3d& viewpoint,
                    const Derived& derived, const AutonomousOptions& o, core::Rng& rng) {
  Support s;
  PlaneFitOptions po;
  po.inlier_threshold_m = o.support_threshold_m;
  po.normal_prior = derived.up;
  po.max_angle_deg = o.support_max_tilt_deg;
  const PlaneFit fit = FitWithNormals(sample, P, po, rng);
  if (!fit.status.ok() || fit.inliers.size() < 0.05 * static_cast<double>(P.cols())) {
    s.status = Status::Fail("no support plane within " + std::to_string(static_cast<int>(o.support_max_tilt_deg)) +
                            " deg of up (" + derived.up_source + ") holds 5% of the points" +
                            (fit.status.ok() ? "" : ": " + fit.status.message()));
    return s;
  }
  auto bin_of = [&](Eigen::Index i) { return static_cast<std::size_t>((P.col(i) - viewpoint).norm() / kRangeBinM); };
  std::vector<std::vector<double>> near_by_bin;
  std::vector<double> near;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const double d = std::abs(fit.plane.SignedDistance(P.col(i)));
    if (d >= 3 * o.support_threshold_m) continue;
    near.push_back(d);
    const std::size_t b = bin_of(i);
    if (near_by_bin.size() <= b) near_by_bin.resize(b + 1);
    near_by_bin[b].push_back(d);
  }
  s.noise_sigma_m = MadSigma(near);
  s.sigma_by_range.assign(near_by_bin.size(), s.noise_sigma_m);
  for (std::size_t b = 0; b < near_by_bin.size(); ++b)
    if (near_by_bin[b].size() >= 200) s.sigma_by_range[b] = MadSigma(near_by_bin[b]);
  s.threshold_m = std::max(o.min_inlier_threshold_m, 3.0 * s.noise_sigma_m);
  Board table;
  table.plane = fit.plane;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const double d = fit.plane.SignedDistance(P.col(i)), sigma = s.Sigma((P.col(i) - viewpoint).norm());
    if (std::abs(d) < std::max(3.0 * sigma, o.support_threshold_m)) table.inliers.push_back(static_cast<int>(i));
  }
  table.SetBounds(P);
  s.boards.push_back(std::move(table));
  return s;
}

// The extent of a plane's points along their own principal directions, the smaller first (the
// hull's bounding box in a fixed frame would over-estimate a diagonal strip): a uniform strip of
// width w has variance w^2 / 12.
Eigen::Vector2d Extents(const Eigen::Matrix3Xd& R, const std::vector<int>& idx, const core::Plane& plane) {
  const PlaneFrame f(plane);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int i : idx) mean += f.To2d(R.col(i));
  mean /= static_cast<double>(idx.size());
  for (int i : idx) {
    const Eigen::Vector2d q = f.To2d(R.col(i)) - mean;
    cov += q * q.transpose();
  }
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov / static_cast<double>(idx.size())).eigenvalues();
  return (12.0 * ev.cwiseMax(0.0)).cwiseSqrt();
}

// A plane's points are one surface (a wall, a shelf) when connected within this many cluster
// tolerances, wider than an object's (assumed: the Kinect's depth steps at 2-2.5 m break a wall's
// points into rows 1-2 cm apart).
constexpr double kPlaneConnectFactor = 3.0;

// Stage "shelves": more support surfaces in the scan (issue 6, step 4: "tables, shelves, several per
// scan"). Among the points on no board yet, the largest plane within kShelfMaxTiltDeg of the first
// board's normal (at the support's threshold) is a shelf when the sensor is above it and its largest
// connected part (connected as walls are, ExtractStructure) holds structure_plane_min_points, is
// shelf_min_length_m long (an object's top is a horizontal plane too, but shorter) and kShelfMinDepthM
// deep (the front face of a table is a strip whose points also fit tilted planes). A plane that is no
// shelf leaves the pool and the next is tried, kShelfTries in all. All assumed.
constexpr int kShelfTries = 4;
constexpr double kShelfMaxTiltDeg = 5.0;
constexpr double kShelfMinDepthM = 0.1;
void FindShelves(const Eigen::Matrix3Xd& P, const NormalSample& sample, const Eigen::Vector3d& viewpoint, Support& s,
                 const AutonomousOptions& o, core::Rng& rng) {
  std::vector<char> taken(static_cast<std::size_t>(P.cols()), 0);
  for (int i : s.boards.front().inliers) taken[static_cast<std::size_t>(i)] = 1;
  const auto min_points = static_cast<std::size_t>(o.structure_plane_min_points);
  for (int attempt = 0; attempt < kShelfTries && s.boards.size() < static_cast<std::size_t>(o.max_supports); ++attempt) {
    const NormalSample free = Subset(sample, [&](int i) { return !taken[static_cast<std::size_t>(i)]; });
    if (free.index.size() < 3) return;
    PlaneFitOptions po;
    po.inlier_threshold_m = s.threshold_m;
    po.normal_prior = s.boards.front().plane.normal;
    po.max_angle_deg = kShelfMaxTiltDeg;
    std::vector<int> pool;
    for (Eigen::Index i = 0; i < P.cols(); ++i)
      if (!taken[static_cast<std::size_t>(i)]) pool.push_back(static_cast<int>(i));
    const Eigen::Matrix3Xd R = Columns(P, pool);
    const PlaneFit fit = FitWithNormals(free, R, po, rng);
    if (!fit.status.ok() || fit.inliers.size() < min_points) return;
    const std::vector<int>& near = fit.inliers;  // into pool
    for (int k : near) taken[static_cast<std::size_t>(pool[static_cast<std::size_t>(k)])] = 1;
    Board b;
    b.plane = fit.plane;  // its normal towards the first board's (the prior)
    if (b.plane.SignedDistance(viewpoint) <= 0) continue;  // seen from below: no support
    const auto parts = EuclideanClusters(R, near, kPlaneConnectFactor * o.cluster_tolerance_m, 1, near.size());
    if (parts.empty() || parts.front().size() < min_points) continue;
    const Eigen::Vector2d extent = Extents(R, parts.front(), b.plane);
    if (extent.y() < o.shelf_min_length_m || extent.x() < kShelfMinDepthM) continue;
    for (int k : parts.front()) b.inliers.push_back(pool[static_cast<std::size_t>(k)]);
    b.SetBounds(P);
    s.boards.push_back(std::move(b));
  }
}

// Stage "above": the points on no board that lie clearly above one (above_support_m, and 3 sigma
// of the noise at their range), but not in a board's own body: within kBoardBodyM under a board and
// inside its bounds lies its front edge (assumed: boards are thinner; an object whose top comes this
// close to the shelf above it loses its top).
constexpr double kBoardBodyM = 0.05;
std::vector<int> AboveBoards(const Eigen::Matrix3Xd& P, const Eigen::Vector3d& viewpoint, const Support& s,
                             const AutonomousOptions& o) {
  std::vector<char> on(static_cast<std::size_t>(P.cols()), 0);
  for (const Board& b : s.boards)
    for (int i : b.inliers) on[static_cast<std::size_t>(i)] = 1;
  std::vector<int> above;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    if (on[static_cast<std::size_t>(i)]) continue;
    const double thr = std::max(o.above_support_m, 3.0 * s.Sigma((P.col(i) - viewpoint).norm()));
    bool over = false, body = false;
    for (const Board& b : s.boards) {
      const double d = b.plane.SignedDistance(P.col(i));
      over = over || d > thr;
      body = body || (d <= thr && d > -kBoardBodyM && b.Holds(P.col(i)));
    }
    if (over && !body) above.push_back(static_cast<int>(i));
  }
  return above;
}

// Stage "structure": large connected planes among the points `rest` (walls); removes their points
// from `rest`.
std::vector<Segment> ExtractStructure(const Eigen::Matrix3Xd& P, std::vector<int>& rest, double thr,
                                      const AutonomousOptions& o, core::Rng& rng) {
  std::vector<Segment> walls;
  for (int round = 0; round < 4 && rest.size() >= static_cast<std::size_t>(o.structure_plane_min_points); ++round) {
    const Eigen::Matrix3Xd R = Columns(P, rest);
    PlaneFitOptions wo;
    wo.inlier_threshold_m = thr;
    PlaneFit wall = FitPlane(R, wo, rng);
    if (!wall.status.ok() || wall.inliers.size() < static_cast<std::size_t>(o.structure_plane_min_points)) break;
    // A wall is one connected region: keep the largest connected part of the inliers, so that a
    // plane through several separate objects (two pipes) does not pass as one.
    const auto parts = EuclideanClusters(R, wall.inliers, kPlaneConnectFactor * o.cluster_tolerance_m, 1, wall.inliers.size());
    if (parts.empty()) break;
    wall.inliers = parts.front();
    if (wall.inliers.size() < static_cast<std::size_t>(o.structure_plane_min_points)) break;
    const BoundedPlane bp = Bound(wall.plane, R, wall.inliers);
    if (Extents(R, wall.inliers, wall.plane).x() < o.structure_plane_min_extent_m) break;
    Segment seg;
    std::vector<int> keep;
    std::vector<bool> is_in(rest.size(), false);
    for (int i : wall.inliers) is_in[static_cast<std::size_t>(i)] = true;
    for (std::size_t k = 0; k < rest.size(); ++k) (is_in[k] ? seg.points : keep).push_back(rest[k]);
    seg.object.params = bp;
    seg.object.mesh = PlaneMesh(bp);
    seg.object.completion = "none";
    seg.object.fit_inliers = seg.points.size();
    seg.object.fit_rms_m = wall.rms_m;
    seg.object.visible_fraction = 1.0;  // a plane bounded by its own inliers' hull is seen by construction
    walls.push_back(std::move(seg));
    rest = std::move(keep);
  }
  return walls;
}

// Stage "over supports": each point of `rest` to the nearest board below it whose bounds hold its
// projection (`board`, per valid point: its index in s.boards, or -1); the points with one.
std::vector<int> OverSupports(const Eigen::Matrix3Xd& P, const std::vector<int>& rest, const Support& s,
                              std::vector<int>& board) {
  board.assign(static_cast<std::size_t>(P.cols()), -1);
  std::vector<int> inside;
  for (int i : rest) {
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < s.boards.size(); ++k) {
      const double d = s.boards[k].plane.SignedDistance(P.col(i));
      if (d > 0 && d < nearest && s.boards[k].Holds(P.col(i))) nearest = d, board[static_cast<std::size_t>(i)] = static_cast<int>(k);
    }
    if (board[static_cast<std::size_t>(i)] >= 0) inside.push_back(i);
  }
  return inside;
}

// Stage "clusters": Euclidean clusters of the points `rest`, each cleaned (outliers removed, smoothed
// by MLS, with its normals; preprocess.h) as the paper processes its object hypotheses.
struct Cluster {
  OrientedPoints points;
  std::vector<int> index;  // into the valid points
  Eigen::Vector3d lo, hi;  // bounding box of the points
  // The statistical outliers (into the valid points), each beside its nearest kept point: not fitted,
  // but labelled with that point's object.
  std::vector<std::pair<int, int>> outliers;
  double outlier_distance_m = 0.0;  // the outliers' limit
};
std::vector<Cluster> ClusterObjects(const core::PointCloud& scan, const ValidPoints& valid, const std::vector<int>& rest,
                                    const AutonomousOptions& o) {
  const Eigen::Matrix3Xd& P = valid.P;
  const Eigen::Vector3d viewpoint = scan.X_WS.translation();
  const Eigen::Matrix3Xd Q = Columns(P, rest);
  const Eigen::Matrix3Xd normals = o.clean.mls ? Eigen::Matrix3Xd() : EstimateNormals(P, rest, o.normal_neighbours, viewpoint);
  const auto clusters = EuclideanClusters(Q, AllOf(rest.size()), o.cluster_tolerance_m, static_cast<std::size_t>(o.min_cluster_points),
                                          static_cast<std::size_t>(o.max_cluster_points));
  std::vector<Cluster> out;
  for (const auto& cl : clusters) {
    Cluster c;
    ImagePixels image{scan.width, scan.height, {}};
    for (int k : cl) image.pixel.push_back(valid.index[static_cast<std::size_t>(rest[static_cast<std::size_t>(k)])]);
    Cleaned clean = CleanPoints(Q, cl, viewpoint, o.clean, scan.organized() ? &image : nullptr);
    if (!o.clean.mls)
      for (std::size_t k = 0; k < clean.kept.size(); ++k)
        clean.points.n.col(static_cast<Eigen::Index>(k)) = normals.col(cl[static_cast<std::size_t>(clean.kept[k])]);
    // Only points with a normal (PCA's need 3 points; MLS's always have one).
    std::vector<int> with_normal;
    for (std::size_t k = 0; k < clean.kept.size(); ++k)
      if (std::isfinite(clean.points.n(0, static_cast<Eigen::Index>(k)))) with_normal.push_back(static_cast<int>(k));
    if (with_normal.size() < static_cast<std::size_t>(o.min_cluster_points)) continue;
    c.points = clean.points.Select(with_normal);
    std::vector<int> kept;
    for (int k : with_normal) kept.push_back(clean.kept[static_cast<std::size_t>(k)]);
    auto valid_of = [&](int k) { return rest[static_cast<std::size_t>(cl[static_cast<std::size_t>(k)])]; };
    for (int k : kept) c.index.push_back(valid_of(k));
    for (std::size_t r = 0; r < clean.removed.size(); ++r)
      if (clean.removed_near[r] >= 0) c.outliers.emplace_back(valid_of(clean.removed[r]), valid_of(clean.removed_near[r]));
    c.outlier_distance_m = std::isfinite(clean.outlier_distance_m) ? clean.outlier_distance_m : 0.0;
    c.lo = c.points.p.rowwise().minCoeff();
    c.hi = c.points.p.rowwise().maxCoeff();
    out.push_back(std::move(c));
  }
  return out;
}

// Stage "rsd": each cluster's per-point minimal surface radius, after its normals (the paper, Sec. IV:
// "at each point the surface normal and the minimal curve radius are estimated"), with the default
// RsdOptions (3 cm, capped at 0.2 m). It goes with the points into every part, union and refit of
// the cluster (OrientedPoints::Select, Append), for the fits.
void EstimateClusterRsd(std::vector<Cluster>& clusters) {
  const RsdOptions rsd_options;
  for (Cluster& c : clusters) {
    c.points.r_min = EstimateRsd(c.points.p, AllOf(c.points.size()), c.points.n, rsd_options).r_min;
    c.points.r_cap_m = rsd_options.plane_radius_m;
  }
}

// The faces of a box (bit k for face k: -x, +x, -y, +y, -z, +z of the box frame) on which at least
// kFaceMinPoints, or kFaceMinShare of the cluster, lie within `thr` with their normal (turned to the
// sensor) within kFaceNormalDeg of the face's outward normal (all assumed).
constexpr std::size_t kFaceMinPoints = 30;
constexpr double kFaceMinShare = 0.05;
constexpr double kFaceNormalDeg = 30;
int SeenFaces(const core::Box& box, const OrientedPoints& op, double thr) {
  std::array<std::size_t, 6> count{};
  const Eigen::Vector3d h = 0.5 * box.size;
  const double cos_max = std::cos(kFaceNormalDeg * M_PI / 180);
  for (Eigen::Index i = 0; i < op.p.cols(); ++i) {
    const Eigen::Vector3d q = box.rotation.transpose() * (op.p.col(i) - box.center);
    const Eigen::Vector3d n = box.rotation.transpose() * op.n.col(i);
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (std::abs(q[u]) > h[u] + thr || std::abs(q[v]) > h[v] + thr) continue;
      // The points' normals face the sensor, as a seen face's outward normal does.
      if (n[axis] < -cos_max && std::abs(q[axis] + h[axis]) < thr) ++count[static_cast<std::size_t>(2 * axis)];
      if (n[axis] > cos_max && std::abs(q[axis] - h[axis]) < thr) ++count[static_cast<std::size_t>(2 * axis + 1)];
    }
  }
  const auto min_points = std::max(kFaceMinPoints, static_cast<std::size_t>(kFaceMinShare * static_cast<double>(op.size())));
  int seen = 0;
  for (std::size_t k = 0; k < count.size(); ++k)
    if (count[k] >= min_points) seen |= 1 << k;
  return seen;
}
// Seen from one side only: of the faces, just one vertical one (neither the top nor a second side);
// `up` is the support's normal.
bool OneSideOnly(const core::Box& box, int seen, const Eigen::Vector3d& up) {
  int vertical = 0, horizontal = 0;
  for (int k = 0; k < 6; ++k) {
    if (!(seen >> k & 1)) continue;
    const bool is_horizontal = std::abs(box.rotation.col(k / 2).dot(up)) > std::cos(M_PI / 4);
    (is_horizontal ? horizontal : vertical) += 1;
  }
  return vertical == 1 && horizontal == 0;
}

// Verification (the paper's free-space check): a candidate with more than kMaxFreeFraction of its
// surface in observed free space (kFreeMargin inlier thresholds in front of the measured depth) is
// rejected when another has at most kPlausibleFreeFraction there; kFreeSamples surface samples per
// candidate. All assumed: correct models of the real mOSD objects keep 80-99% of their surface out
// of free space; the cylinders over a bowl's cavity (tabletop/mixed) and in front of a concave panel
// have 42-50% of theirs in it.
constexpr double kMaxFreeFraction = 0.4;
using internal::kFreeMargin;
using internal::kPlausibleFreeFraction;
constexpr std::size_t kFreeSamples = 1500;
// A candidate explains its cluster when at least this share of the points are its inliers (assumed).
// When none explains it plausibly, the paper falls back to triangulating the points (Sec. IV, iii):
// every AutonomousOptions::freeform_stride-th pixel of the organized scan, edges up to
// kFreeformMaxEdge inlier thresholds (assumed).
constexpr double kMinExplainedShare = 0.5;
constexpr double kFreeformMaxEdge = 5.0;

// The choice (the paper: by inliers, residual and verification): the score of a candidate is its
// inliers, each weighted by how well its minimal radius fits the model (RadiusFit, with the RSD),
// times its plausibility; a candidate with more parameters replaces a simpler one only
// when it scores kRicherModelGain more (a surface of revolution also fits a can, by a few points);
// equal scores go to the smaller residual. The gain is assumed: on simulated Kinect scans (mixed,
// seeds 1-3) a can's surface of revolution scores between 0.3% below and 1.6% above its cylinder (the
// plausibility's sampling noise), a mug's 13% above.
constexpr double kRicherModelGain = 0.05;
double Score(const Candidate& c) { return c.weighted_inliers * c.plausibility; }
bool Explains(const Candidate& c, std::size_t cluster_points) {
  return static_cast<double>(c.inliers) >= kMinExplainedShare * static_cast<double>(cluster_points);
}
bool Better(const Candidate& a, const Candidate& b) {
  const double need = a.parameters > b.parameters ? (1 + kRicherModelGain) * Score(b) : Score(b);
  return Score(a) > need || (Score(a) == need && a.parameters <= b.parameters && a.rms < b.rms);
}

// What the fits of every cluster share.
struct FitContext {
  const core::Plane& support;
  const Support& noise;  // the noise measured on the support, by range
  Eigen::Vector3d viewpoint;
  int mesh_segments;
  int freeform_stride;
  const FreeSpace* free_space;  // null when the scan cannot tell (FreeSpace's status says why)
  // The same context for an object standing on another plane (the face of the object it stands on).
  FitContext On(const core::Plane& plane) const {
    return {plane, noise, viewpoint, mesh_segments, freeform_stride, free_space};
  }
  // A cluster's inlier threshold: 3 sigma of the support's noise at the cluster's median range, and at
  // least the support's threshold.
  double ThresholdFor(const OrientedPoints& op) const {
    std::vector<double> range(op.size());
    for (std::size_t i = 0; i < op.size(); ++i) range[i] = (op.p.col(static_cast<Eigen::Index>(i)) - viewpoint).norm();
    return std::max(noise.threshold_m, 3.0 * noise.Sigma(internal::Median(std::move(range))));
  }
};

// A cluster's verified candidates, fitted at its inlier threshold.
struct Fits {
  std::vector<Candidate> cands;
  std::vector<RejectedModel> rejected;  // by the verification
  double threshold_m = 0.0;
  const Candidate& Best() const {
    const Candidate* best = &cands.front();
    for (const Candidate& c : cands)
      if (Better(c, *best)) best = &c;
    return *best;
  }
};

// How well a point's measured minimal radius r_min fits the model's minimal surface radius there
// (both capped at the RSD's plane cap): kRadiusFitFloor + (1 - kRadiusFitFloor) min(1, model / r_min).
// One-sided, because range noise only turns normals more, so that the RSD reads radii below the
// surface's (measured on simulated Kinect scans, tabletop/box_can: box faces 30 mm median, not the
// 0.2 m cap; a 33 mm can 24 mm, modeling_Rsd.OnKinectPointsWithPcaAndMlsNormals): a point reading a
// smaller radius than the model's tells little, one reading a larger radius (flatter than the model
// says) contradicts it. A box (flat) is never contradicted; a cylinder or surface of revolution is
// where its points read flatter than its radius. The floor keeps the weighting soft, as the Kinect's
// r_min is noise-limited. Assumed: floors 0, 0.25 and 0.5 measured the same on the modeling tests'
// figures (it changed one refit: the teapot scene's mug, seed 2, axis 2.5 -> 1.6 mm off), 0.8 lost
// that; 0.5 is the softer of the equal ones.
constexpr double kRadiusFitFloor = 0.5;
double RadiusFit(double r_min, double model_radius, double cap) {
  if (!std::isfinite(r_min) || !(r_min > 0)) return 1.0;
  return kRadiusFitFloor + (1 - kRadiusFitFloor) * std::min(1.0, std::min(model_radius, cap) / std::min(r_min, cap));
}

// Every registered fitter's candidate (closed, completed on the unseen side), scored by the cluster
// points on its surface.
// A candidate's inliers (cluster points within t of its surface) and their rms distance.
// With the RSD, each inlier is also weighted by how well its radius fits the model (the paper, Sec.
// III-B: "The inliers are also weighted by how well their radius fits the model"): RadiusFit.
void CountInliers(Candidate& c, const OrientedPoints& op, double t) {
  double ss = 0;
  c.inliers = 0;
  c.weighted_inliers = 0;
  const bool rsd = op.has_rsd() && c.surface_radius;
  for (Eigen::Index i = 0; i < op.p.cols(); ++i) {
    const double d = c.distance(op.p.col(i));
    if (d < t) {
      ++c.inliers;
      c.weighted_inliers += rsd ? RadiusFit(op.r_min[i], c.surface_radius(op.p.col(i)), op.r_cap_m) : 1.0;
      ss += d * d;
    }
  }
  c.rms = c.inliers ? std::sqrt(ss / static_cast<double>(c.inliers)) : 0.0;
}

std::vector<Candidate> FitAll(const OrientedPoints& op, const FitContext& ctx, double t, core::Rng& rng) {
  std::vector<Candidate> cands;
  const internal::CandidateInput input{op, ctx.support, t, ctx.mesh_segments};
  for (const auto& fitter : internal::CandidateFitters())
    if (auto c = fitter.fit(input, rng)) cands.push_back(std::move(*c));
  for (auto& c : cands) CountInliers(c, op, t);
  return cands;
}

// The verification against the free space the sensor saw: each candidate's plausibility, and those
// mostly in free space rejected in favour of a plausible one; otherwise (a bowl's cavity is free
// space for both primitives) the choice stays with the scores and the object is flagged by its
// plausibility.
void Verify(Fits& fits, std::size_t cluster_points, const FreeSpace& free_space, core::Rng& rng) {
  auto& cands = fits.cands;
  for (auto& c : cands)
    c.plausibility = 1.0 - free_space.Test(c.mesh, kFreeMargin * fits.threshold_m, kFreeSamples, rng).free_fraction();
  auto implausible = [](const Candidate& c) { return c.plausibility < 1.0 - kMaxFreeFraction; };
  if (std::none_of(cands.begin(), cands.end(), [&](const Candidate& c) {
        return c.plausibility >= 1.0 - kPlausibleFreeFraction && Explains(c, cluster_points);
      }))
    return;
  for (const auto& c : cands)
    if (implausible(c)) fits.rejected.push_back({ObjectType(c.params), c.plausibility, c.inliers});
  cands.erase(std::remove_if(cands.begin(), cands.end(), implausible), cands.end());
}

// Stage "fits": a cluster's candidates, verified; nullopt when none fits.
std::optional<Fits> FitCandidates(const OrientedPoints& op, const FitContext& ctx, core::Rng& rng) {
  Fits fits;
  fits.threshold_m = ctx.ThresholdFor(op);
  fits.cands = FitAll(op, ctx, fits.threshold_m, rng);
  if (fits.cands.empty()) return std::nullopt;
  if (ctx.free_space) Verify(fits, op.size(), *ctx.free_space, rng);
  return fits;
}

// The paper's loop fits the data that the primitive leaves (Sec. IV): what the best candidate does not
// explain (a handle, a spout) also pulls its fit, so its fitter runs once more without those points,
// and the refit is kept when it scores (inliers on the whole cluster x plausibility) at least as high.
std::optional<Candidate> RefitWithout(const Candidate& best, const OrientedPoints& op, const std::vector<int>& drop,
                                      const FitContext& ctx, double t, core::Rng& rng) {
  std::vector<bool> dropped(op.size(), false);
  for (int k : drop) dropped[static_cast<std::size_t>(k)] = true;
  std::vector<int> keep;
  for (std::size_t k = 0; k < op.size(); ++k)
    if (!dropped[k]) keep.push_back(static_cast<int>(k));
  const OrientedPoints rest = op.Select(keep);
  const std::string type = ObjectType(best.params);
  for (const auto& fitter : internal::CandidateFitters()) {
    if (fitter.name != type) continue;
    auto c = fitter.fit({rest, ctx.support, t, ctx.mesh_segments}, rng);
    if (!c) return std::nullopt;
    CountInliers(*c, op, t);
    if (ctx.free_space)
      c->plausibility = 1.0 - ctx.free_space->Test(c->mesh, kFreeMargin * t, kFreeSamples, rng).free_fraction();
    if (Score(*c) >= Score(best)) return c;
  }
  return std::nullopt;
}

// Stage "choose": the object from its best verified candidate, with the faces a box was seen on, what
// the candidate does not explain triangulated beside it (and mirrored, remainder.h), and the
// fraction of the model that the scan observed; or, when that candidate does not explain the cluster
// plausibly and the scan is organized, the triangulated points (`freeform`, open).
ModeledObject Choose(const Fits& fits, const Cluster& cluster, const core::PointCloud& scan, const ValidPoints& valid,
                     const FitContext& ctx, std::uint64_t seed) {
  const OrientedPoints& op = cluster.points;
  const Candidate& best = fits.Best();
  ModeledObject obj;
  obj.stands_on = ctx.support;
  obj.rejected = fits.rejected;
  obj.fit_threshold_m = fits.threshold_m;
  obj.outlier_distance_m = cluster.outlier_distance_m;
  std::vector<int> scan_index;
  for (int i : cluster.index) scan_index.push_back(valid.index[static_cast<std::size_t>(i)]);
  const double max_edge = kFreeformMaxEdge * fits.threshold_m;
  if (!Explains(best, op.size()) || best.plausibility < 1.0 - kMaxFreeFraction) {
    core::TriangleMesh surface = internal::TriangulateSurface(scan, scan_index, op, AllOf(op.size()), ctx.freeform_stride, max_edge);
    if (!surface.empty()) {
      for (const auto& c : fits.cands) obj.rejected.push_back({ObjectType(c.params), c.plausibility, c.inliers});
      obj.params = Freeform{};
      obj.mesh = std::move(surface);
      obj.completion = "none";
      obj.fit_inliers = op.size();
      obj.visible_fraction = internal::VisibleFraction(obj.mesh, op.p, 2.0 * fits.threshold_m, seed);
      return obj;
    }
  }
  core::Rng rng(seed, 2);
  auto remainder = [&](const Candidate& model) {
    return internal::ModelRemainder(
        {model, op, scan_index, scan, ctx.support, fits.threshold_m, ctx.free_space, ctx.freeform_stride, max_edge}, rng);
  };
  internal::Remainder rest = remainder(best);
  std::optional<Candidate> refit;
  if (!rest.points.empty() && (refit = RefitWithout(best, op, rest.points, ctx, fits.threshold_m, rng))) rest = remainder(*refit);
  const Candidate& model = refit ? *refit : best;
  obj.plausibility = model.plausibility;
  if (const auto* box = std::get_if<core::Box>(&model.params)) {
    const int seen = SeenFaces(*box, op, fits.threshold_m);
    for (int k = 0; k < 6; ++k) obj.seen_faces += seen >> k & 1;
    obj.one_side_only = OneSideOnly(*box, seen, ctx.support.normal);
  }
  obj.params = model.params;
  obj.mesh = model.mesh;
  obj.completion = "primitive";
  obj.fit_inliers = model.inliers;
  obj.fit_rms_m = model.rms;
  obj.remainder = std::move(rest.parts);
  obj.mirror = rest.mirror;
  obj.mesh.Append(rest.mesh);
  obj.visible_fraction = internal::VisibleFraction(obj.mesh, op.p, 2.0 * fits.threshold_m, seed);
  return obj;
}

// Stage "join": pieces of one object that a gap in the data split into several clusters (a dropout
// along an edge, an occluder in front) are joined when one primitive explains them together: for
// clusters whose bounding boxes come within kJoinGapM, the union is fitted, and kept when its best
// verified candidate has at least kJoinInlierShare of the inliers of the two pieces' best together (issue 6, step 4: "joined where one
// primitive explains several pieces"). Both constants are assumed, not from the paper.
constexpr double kJoinGapM = 0.03;
constexpr double kJoinInlierShare = 0.9;
struct Fitted {
  Fits fits;
  Cluster cluster;
  int id = 0;  // new for every union, so that a pair tried once is not fitted again
  core::Plane support;  // what it stands on: a board, or the face of the object under it
};
bool Near(const Cluster& a, const Cluster& b, double gap) {
  return ((a.lo.array() - gap) <= b.hi.array()).all() && ((b.lo.array() - gap) <= a.hi.array()).all();
}
Cluster Union(const Cluster& a, const Cluster& b) {
  Cluster u;
  u.points = a.points.Append(b.points);
  u.index = a.index;
  u.index.insert(u.index.end(), b.index.begin(), b.index.end());
  u.lo = a.lo.cwiseMin(b.lo);
  u.hi = a.hi.cwiseMax(b.hi);
  u.outlier_distance_m = std::max(a.outlier_distance_m, b.outlier_distance_m);
  return u;
}
bool SamePlane(const core::Plane& a, const core::Plane& b) { return a.normal == b.normal && a.d == b.d; }
void JoinPieces(std::vector<Fitted>& fitted, const FitContext& ctx, core::Rng& rng) {
  int next_id = 0;
  for (Fitted& f : fitted) f.id = next_id++;
  std::set<std::pair<int, int>> tried;  // pairs whose union did not pass
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < fitted.size() && !joined; ++i)
      for (std::size_t j = i + 1; j < fitted.size() && !joined; ++j) {
        if (!Near(fitted[i].cluster, fitted[j].cluster, kJoinGapM) || !SamePlane(fitted[i].support, fitted[j].support) ||
            !tried.insert({fitted[i].id, fitted[j].id}).second)
          continue;
        Cluster u = Union(fitted[i].cluster, fitted[j].cluster);
        auto fits = FitCandidates(u.points, ctx.On(fitted[i].support), rng);
        const double apart = static_cast<double>(fitted[i].fits.Best().inliers + fitted[j].fits.Best().inliers);
        if (!fits || static_cast<double>(fits->Best().inliers) < kJoinInlierShare * apart) continue;
        fitted[i] = {std::move(*fits), std::move(u), next_id++, fitted[i].support};
        fitted.erase(fitted.begin() + static_cast<std::ptrdiff_t>(j));
        joined = true;
      }
  }
}

// Stage "split": objects stacked on others (the mOSD "stacked boxes"), which Euclidean clustering
// merges. A horizontal face inside a cluster, below its top (a lower box's top, partly covered by
// the box on it), is a candidate cut: the points up to it are one object on the support, the points
// above another standing on that face. The cut is made when the two parts' best verified models
// together have kSplitGain more inliers than the whole's (issue 6, step 4: "split where fitted
// primitives say two objects touch"); a part may be cut again. Faces: points with normals within
// kSplitNormalDeg of up, binned by height (kSplitBinM), local maxima with at least kSplitMinFace of
// the cluster (and kFaceMinPoints), kSplitMarginM above the support and below the top; at most
// kSplitMaxCuts tried per object. All assumed.
constexpr double kSplitGain = 0.15;
constexpr double kSplitNormalDeg = 20.0;
constexpr double kSplitBinM = 0.005;
constexpr double kSplitMinFace = 0.03;
constexpr double kSplitMarginM = 0.02;
constexpr std::size_t kSplitMaxCuts = 3;

Cluster Part(const Cluster& c, const std::vector<int>& idx) {
  Cluster out;
  out.points = c.points.Select(idx);
  for (int k : idx) out.index.push_back(c.index[static_cast<std::size_t>(k)]);
  out.lo = out.points.p.rowwise().minCoeff();
  out.hi = out.points.p.rowwise().maxCoeff();
  out.outlier_distance_m = c.outlier_distance_m;
  return out;
}

// Heights (above the support) of horizontal faces inside a cluster, the most populated first.
std::vector<double> FaceHeights(const Cluster& c, const core::Plane& support) {
  std::vector<double> h, all;
  const double cos_up = std::cos(kSplitNormalDeg * M_PI / 180);
  for (Eigen::Index i = 0; i < c.points.p.cols(); ++i) {
    const double z = support.SignedDistance(c.points.p.col(i));
    all.push_back(z);
    if (c.points.n.col(i).dot(support.normal) > cos_up) h.push_back(z);
  }
  const double top = RobustExtreme(all, true);
  if (h.empty() || top < 2 * kSplitMarginM) return {};
  const auto bins = static_cast<std::size_t>(top / kSplitBinM) + 1;
  std::vector<std::size_t> count(bins, 0);
  for (double z : h)
    if (z >= 0 && z < top) ++count[static_cast<std::size_t>(z / kSplitBinM)];
  const auto min_face = std::max(kFaceMinPoints, static_cast<std::size_t>(kSplitMinFace * static_cast<double>(all.size())));
  std::vector<std::pair<std::size_t, double>> faces;
  for (std::size_t b = 0; b < bins; ++b) {
    const double z = (static_cast<double>(b) + 0.5) * kSplitBinM;
    if (z < kSplitMarginM || z > top - kSplitMarginM || count[b] < min_face) continue;
    if ((b > 0 && count[b - 1] > count[b]) || (b + 1 < bins && count[b + 1] >= count[b])) continue;
    faces.emplace_back(count[b], z);
  }
  std::sort(faces.begin(), faces.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> out;
  for (std::size_t k = 0; k < faces.size() && k < kSplitMaxCuts; ++k) out.push_back(faces[k].second);
  return out;
}

void SplitStacked(std::vector<Fitted>& fitted, const FitContext& ctx, core::Rng& rng) {
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    const Fitted& whole = fitted[i];
    // The support this object stands on (the table, or the face it was cut at).
    const core::Plane& base = whole.support;
    const double inliers = static_cast<double>(whole.fits.Best().inliers);
    std::optional<std::pair<Fitted, Fitted>> best;
    double best_sum = (1 + kSplitGain) * inliers;
    for (double z : FaceHeights(whole.cluster, base)) {
      std::vector<int> lower, upper;
      for (Eigen::Index k = 0; k < whole.cluster.points.p.cols(); ++k)
        (base.SignedDistance(whole.cluster.points.p.col(k)) < z + whole.fits.threshold_m ? lower : upper).push_back(static_cast<int>(k));
      if (lower.size() < kFaceMinPoints || upper.size() < kFaceMinPoints) continue;
      const core::Plane face{base.normal, base.d - z};
      const FitContext lower_ctx = ctx.On(base), upper_ctx = ctx.On(face);
      Cluster lc = Part(whole.cluster, lower), uc = Part(whole.cluster, upper);
      auto fl = FitCandidates(lc.points, lower_ctx, rng);
      auto fu = FitCandidates(uc.points, upper_ctx, rng);
      if (!fl || !fu) continue;
      const double sum = static_cast<double>(fl->Best().inliers + fu->Best().inliers);
      if (sum <= best_sum) continue;
      best_sum = sum;
      best.emplace(Fitted{std::move(*fl), std::move(lc), 0, whole.support}, Fitted{std::move(*fu), std::move(uc), 0, face});
    }
    if (!best) continue;
    fitted[i] = std::move(best->first);
    fitted.push_back(std::move(best->second));
    --i;  // the lower part may hold another cut
  }
}

// Stage "split touching": objects that touch side by side (a box against a box, a can against a box),
// which Euclidean clustering merges. Where two objects touch, the surface folds inwards: the cluster
// is cut into pieces connected across its convex and flat edges only (LCCP's criterion: an edge
// between neighbours is concave when (n_i - n_j).(p_i - p_j) < 0 and their normals differ by more than
// kTouchConcaveDeg, the peer's 10 deg), its kTouchNeighbours nearest within the cluster tolerance
// being a point's edges. The pieces that a model explains (Explains, plausibly) are fitted and the
// ones that one primitive explains joined again (JoinPieces: a box's faces are pieces only where noise
// cut them); pieces no model explains (a mug's handle) go back to the piece nearest to them. The cut is
// kept when the pieces' best models together have kSplitGain more inliers than the whole's (issue 6,
// step 4). Assumed, but the 10 deg.
constexpr double kTouchConcaveDeg = 10.0;
constexpr int kTouchNeighbours = 8;

std::vector<std::vector<int>> ConvexPieces(const OrientedPoints& op, double tolerance, std::size_t min_points) {
  const internal::KNearest nn = internal::FindKNearest(op.p, AllOf(op.size()), kTouchNeighbours, false);
  internal::UnionFind sets(op.size());
  const double cos_concave = std::cos(kTouchConcaveDeg * M_PI / 180), tol2 = tolerance * tolerance;
  const std::size_t n = op.size();
  auto edge = [&](std::size_t q, std::size_t m) { return static_cast<std::size_t>(nn.Of(q)[m]); };
  auto usable = [&](std::size_t q, std::size_t m) { return edge(q, m) != q && nn.SquaredOf(q)[m] <= tol2; };
  // A point with a concave edge lies on a fold: PCA normals blend across it, so that two fold points
  // can look flat to each other and bridge the objects. Fold points join no piece here; they go to
  // the piece of their nearest point afterwards.
  std::vector<bool> fold(n, false);
  for (std::size_t q = 0; q < n; ++q)
    for (std::size_t m = 0; m < nn.k; ++m) {
      if (!usable(q, m)) continue;
      const std::size_t j = edge(q, m);
      const Eigen::Vector3d d = op.p.col(static_cast<Eigen::Index>(q)) - op.p.col(static_cast<Eigen::Index>(j));
      const Eigen::Vector3d ni = op.n.col(static_cast<Eigen::Index>(q)), nj = op.n.col(static_cast<Eigen::Index>(j));
      if ((ni - nj).dot(d) < 0 && ni.dot(nj) < cos_concave) fold[q] = fold[j] = true;
    }
  for (std::size_t q = 0; q < n; ++q)
    for (std::size_t m = 0; m < nn.k; ++m)
      if (usable(q, m) && !fold[q] && !fold[edge(q, m)])
        sets.Join(static_cast<int>(q), static_cast<int>(edge(q, m)));
  std::map<int, std::vector<int>> by_root;
  for (std::size_t k = 0; k < n; ++k)
    if (!fold[k]) by_root[sets.Root(static_cast<int>(k))].push_back(static_cast<int>(k));
  std::vector<std::vector<int>> pieces;
  for (auto& [r, members] : by_root)
    if (members.size() >= min_points) pieces.push_back(std::move(members));
  std::sort(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return pieces;
}

// Unclaimed points go to the owner of their nearest claimed point, searched in cubes of 1, 2, 4 and
// kOwnerReach cells of the tolerance around them, the first that holds one. Assumed.
constexpr int kOwnerReach = 8;

/// Sets owned[k] of each point with owned[k] < 0 to that of its nearest point with owned >= 0 (the
/// points P.col(k)) in the first such cube; those with none keep -1. Of equally near points, the first
/// in the cube's order (its cells by offset, x slowest, then the points' order). The cubes are of
/// cells of the tolerance; a k-d tree finds the nearest point in one: looking through the cells, a
/// dense scan puts thousands of claimed points in each, and a point far from any has thousands of
/// empty cells round it.
void OwnUnclaimed(const Eigen::Matrix3Xd& P, std::vector<int>& owned, double tolerance) {
  std::vector<int> claimed;
  for (std::size_t k = 0; k < owned.size(); ++k)
    if (owned[k] >= 0) claimed.push_back(static_cast<int>(k));
  const internal::PointGrid grid(P, {}, tolerance);  // its cells (Key)
  const internal::PointTree tree(P, claimed);
  std::vector<Eigen::Vector3i> key_of(claimed.size());
  for (std::size_t m = 0; m < claimed.size(); ++m) key_of[m] = grid.Key(P.col(claimed[m]));
  for (std::size_t k = 0; k < owned.size(); ++k) {
    if (owned[k] >= 0) continue;
    const Eigen::Vector3d p = P.col(static_cast<Eigen::Index>(k));
    const Eigen::Vector3i key = grid.Key(p);
    int nearest = -1;  // position into claimed
    for (int reach = 1; nearest < 0 && reach <= kOwnerReach; reach *= 2) {
      auto offset = [&](int m) -> Eigen::Vector3i { return key_of[static_cast<std::size_t>(m)] - key; };
      auto earlier = [&](int a, int b) {
        const Eigen::Vector3i oa = offset(a), ob = offset(b);
        return std::tie(oa.x(), oa.y(), oa.z(), a) < std::tie(ob.x(), ob.y(), ob.z(), b);
      };
      // The cube's cells, a little larger for the rounding of the keys of points on its bounds.
      const double slack = 1e-6 * tolerance + 64 * std::numeric_limits<double>::epsilon() * p.cwiseAbs().maxCoeff();
      const Eigen::AlignedBox3d cube(((key.array() - reach).cast<double>() * tolerance - slack).matrix(),
                                     ((key.array() + reach + 1).cast<double>() * tolerance + slack).matrix());
      double best = std::numeric_limits<double>::infinity();
      tree.Search(p, cube, [&](int m, double d2) {
        if ((offset(m).array().abs() > reach).any()) return best;
        if (d2 < best || (d2 == best && earlier(m, nearest))) best = d2, nearest = m;
        return best;
      });
    }
    owned[k] = nearest < 0 ? -1 : owned[static_cast<std::size_t>(claimed[static_cast<std::size_t>(nearest)])];
  }
}

void SplitTouching(std::vector<Fitted>& fitted, const FitContext& ctx, double tolerance, std::size_t min_points,
                   core::Rng& rng) {
  const std::size_t n = fitted.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Fitted& whole = fitted[i];
    const OrientedPoints& op = whole.cluster.points;
    auto pieces = ConvexPieces(op, tolerance, min_points);
    if (pieces.size() < 2) continue;
    const FitContext pctx = ctx.On(whole.support);
    // The explained pieces; each of the others' points (and the pieces' leftovers, too small to be
    // pieces) to the explained piece of its nearest point.
    std::vector<Fitted> parts;
    for (const auto& piece : pieces) {
      Cluster c = Part(whole.cluster, piece);
      auto f = FitCandidates(c.points, pctx, rng);
      if (!f || !Explains(f->Best(), piece.size()) || f->Best().plausibility < 1.0 - kMaxFreeFraction) continue;
      parts.push_back({std::move(*f), std::move(c), 0, whole.support});
    }
    if (parts.size() < 2) continue;
    JoinPieces(parts, pctx, rng);
    if (parts.size() < 2) continue;
    // Owners after the joins: by each part's points.
    std::vector<int> owned(op.size(), -1);
    std::vector<std::vector<int>> members(parts.size());
    {
      std::map<int, int> of_point;  // whole.cluster.index -> position in op
      for (std::size_t k = 0; k < op.size(); ++k) of_point[whole.cluster.index[k]] = static_cast<int>(k);
      for (std::size_t p = 0; p < parts.size(); ++p)
        for (int v : parts[p].cluster.index) owned[static_cast<std::size_t>(of_point[v])] = static_cast<int>(p);
    }
    OwnUnclaimed(op.p, owned, tolerance);
    for (std::size_t k = 0; k < op.size(); ++k)
      if (owned[k] >= 0) members[static_cast<std::size_t>(owned[k])].push_back(static_cast<int>(k));
    // Refit the parts on all their points, and keep the cut when they explain clearly more.
    std::vector<Fitted> cut;
    double sum = 0;
    for (const auto& m : members) {
      if (m.size() < min_points) continue;
      Cluster c = Part(whole.cluster, m);
      auto f = FitCandidates(c.points, pctx, rng);
      if (!f) continue;
      sum += static_cast<double>(f->Best().inliers);
      cut.push_back({std::move(*f), std::move(c), 0, whole.support});
    }
    if (cut.size() < 2 || sum <= (1 + kSplitGain) * static_cast<double>(whole.fits.Best().inliers)) continue;
    fitted[i] = std::move(cut.front());
    for (std::size_t k = 1; k < cut.size(); ++k) fitted.push_back(std::move(cut[k]));
  }
}

// Wall-clock time of the named stages.
class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  void Stage(const std::string& name) {
    const auto now = std::chrono::steady_clock::now();
    out_.emplace_back(name, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// The region an unorganized scan's free space is labelled in (OccupancyGrid): the points above the
// support and kVerificationMarginM round them, which takes in the support under the objects and the
// models' completed back sides (assumed: the built-in tabletop objects' unseen sides lie within 10 cm
// of their points).
constexpr double kVerificationMarginM = 0.1;
Eigen::AlignedBox3d VerificationRegion(const Eigen::Matrix3Xd& P, const std::vector<int>& above) {
  Eigen::AlignedBox3d box;
  for (int i : above) box.extend(P.col(i));
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(kVerificationMarginM);
  return box.isEmpty() ? box : Eigen::AlignedBox3d(box.min() - margin, box.max() + margin);
}
}  // namespace

ModelingResult ModelScan(core::PointCloud input, const AutonomousOptions& o) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  input.CheckConsistent();
  const auto t0 = std::chrono::steady_clock::now();
  ModelingResult result;
  StageClock clock(result.timings);
  auto done = [&](Status status) {
    result.status = std::move(status);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(result);
  };
  // A valid scan that holds no scene: an empty model that says why (issue 10), not a failure.
  auto no_scene = [&](const std::string& reason) {
    result.world.empty_reason = reason;
    return done(Status::Ok());
  };
  // The scan becomes the segments: its points with the labels written by the stages, which read
  // neither its labels nor its normals.
  result.segments = std::move(input);
  const core::PointCloud& scan = result.segments;
  result.segments.normals.resize(3, 0);
  result.segments.label.assign(scan.size(), core::kLabelNone);
  const ValidPoints valid = Valid(scan, o.jump_edge_max_angle_deg);
  const Eigen::Matrix3Xd& P = valid.P;
  auto assign = [&](const std::vector<int>& idx_in_P, std::uint32_t label) {
    for (int i : idx_in_P) result.segments.label[static_cast<std::size_t>(valid.index[static_cast<std::size_t>(i)])] = label;
  };
  if (valid.index.size() < kMinScenePoints)
    return no_scene("the scan has only " + std::to_string(valid.index.size()) + " point" +
                    (valid.index.size() == 1 ? "" : "s") + " with a return (at least " + std::to_string(kMinScenePoints) +
                    " are needed)");
  core::Rng rng(o.seed, 1);
  const Eigen::Vector3d viewpoint = scan.X_WS.translation();
  clock.Stage("valid points");

  // Which way is up: given, or the dominant plane below the sensor.
  Derived& derived = result.world.derived;
  if (o.up) {
    derived.up = o.up->normalized();
    derived.up_source = "given";
  } else {
    const UpDetection up = DetectUp(P, scan.X_WS, o, rng);
    if (!up.status.ok()) return no_scene(up.status.message());
    derived.up = up.up;
    derived.up_source = "detected";
  }
  derived.up_from_image_up_deg = AngleFromImageUp(derived.up, scan.X_WS);
  clock.Stage("up");

  const NormalSample sample = SampleNormals(P, viewpoint, o);
  clock.Stage("support normals");
  Support support = FindSupport(P, sample, viewpoint, derived, o, rng);
  if (!support.status.ok()) return no_scene(support.status.message());
  derived.noise_sigma_m = support.noise_sigma_m;
  derived.noise_sigma_by_range_m = support.sigma_by_range;
  derived.range_bin_m = kRangeBinM;
  derived.inlier_threshold_m = support.threshold_m;
  clock.Stage("support");
  core::Rng shelf_rng(o.seed, 3);  // its own stream: a scan without shelves is modelled as before
  FindShelves(P, sample, viewpoint, support, o, shelf_rng);
  for (const Board& b : support.boards) {
    result.world.support_planes.push_back(SupportPlane{core::kLabelSupport, b.bounded});
    assign(b.inliers, core::kLabelSupport);
  }
  clock.Stage("shelves");

  std::uint32_t next_label = core::kFirstObjectLabel;
  auto add = [&](ModeledObject obj, const std::vector<int>& points) {
    obj.label = next_label++;
    obj.segment_points = points.size();
    assign(points, obj.label);
    result.world.objects.push_back(std::move(obj));
  };
  std::vector<int> rest = AboveBoards(P, viewpoint, support, o);
  for (Segment& wall : ExtractStructure(P, rest, support.threshold_m, o, rng)) {
    wall.object.stands_on = support.boards.front().plane;  // walls rise from the floor, or from the dominant support
    add(std::move(wall.object), wall.points);
  }
  clock.Stage("structure");

  std::vector<int> board_of;
  rest = OverSupports(P, rest, support, board_of);
  if (rest.empty()) return done(Status::Ok());
  std::vector<Cluster> clusters = ClusterObjects(scan, valid, rest, o);
  clock.Stage("normals and clusters");
  EstimateClusterRsd(clusters);
  clock.Stage("rsd");

  // The fits decide which clusters are one object; then each object's model is chosen with the
  // free-space verification. A cluster stands on the board under most of its points.
  const FreeSpace free_space(scan, VerificationRegion(P, rest));
  const FitContext ctx{support.boards.front().plane, support, viewpoint, o.mesh_segments, o.freeform_stride,
                       free_space.status().ok() ? &free_space : nullptr};
  std::vector<Fitted> fitted;
  for (const Cluster& c : clusters) {
    std::vector<std::size_t> votes(support.boards.size(), 0);
    for (int i : c.index) ++votes[static_cast<std::size_t>(board_of[static_cast<std::size_t>(i)])];
    const core::Plane& on = support.boards[static_cast<std::size_t>(std::max_element(votes.begin(), votes.end()) - votes.begin())].plane;
    if (auto fits = FitCandidates(c.points, ctx.On(on), rng)) fitted.push_back({std::move(*fits), c, 0, on});
  }
  clock.Stage("fits");
  JoinPieces(fitted, ctx, rng);
  clock.Stage("join");
  SplitStacked(fitted, ctx, rng);
  clock.Stage("split");
  SplitTouching(fitted, ctx, o.cluster_tolerance_m, static_cast<std::size_t>(o.min_cluster_points), rng);
  clock.Stage("split touching");
  for (const Fitted& f : fitted) add(Choose(f.fits, f.cluster, scan, valid, ctx.On(f.support), o.seed + next_label), f.cluster.index);
  auto& label = result.segments.label;
  for (const Cluster& c : clusters)
    for (const auto& [outlier, near] : c.outliers)
      label[static_cast<std::size_t>(valid.index[static_cast<std::size_t>(outlier)])] =
          label[static_cast<std::size_t>(valid.index[static_cast<std::size_t>(near)])];
  clock.Stage("choose");
  return done(Status::Ok());
}

}  // namespace s2g::modeling
