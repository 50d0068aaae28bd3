#include "s2g/modeling/rsd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "point_grid.h"

// Differences from PCL 1.13's RSDEstimation (pcl/features/impl/rsd.hpp, computeRSD), which follows
// the same paper:
// - each interval's extreme angle is paired with the distance of the neighbour that has it, not with
//   the interval's centre. The centre lies below the largest angle's distance and above the smallest
//   one's, which biases the two radii down and up; PCL corrects by fixed factors (r_min * 1.1,
//   r_max * 0.9, tuned for 5 intervals), which also move capped radii (planes) off the cap;
// - a neighbour at the far end (d = radius) falls into the last interval;
// - coincident points (d = 0) are skipped: they fit any radius;
// - a cell of the neighbour grid holding more than kMaxCellNeighbours points offers only every s-th of
//   them as a neighbour (s = ceil(points / kMaxCellNeighbours)), so that a point's neighbours stay
//   bounded however dense the scan, and the cost linear in the points.

namespace s2g::modeling {
namespace {
using core::Status;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The interval lookup has distance_bins^2 + 1 entries; PCL's default is 5.
constexpr int kMaxDistanceBins = 1000;
// The most points of one grid cell (radius_m a side) that are all neighbours of the points around:
// three times the most that any cell held in the modeling and evaluation tests' scans (687 of a 3 cm
// cell, simulated and real Kinect views, measured 2026-12-25), so the paper's estimator is unchanged
// at a Kinect's density; denser scans (`s2g bench model-scale`'s 1 and 10 million points) are
// thinned to it (issue 10, "Memory and scale").
constexpr std::size_t kMaxCellNeighbours = 2048;

/// The neighbours of one distance interval with the largest and the smallest normal angle, each with
/// its squared distance. Angles are kept as |cos alpha| (alpha = acos |cos alpha| falls as it rises),
/// so only the extremes need an acos, and distances squared, so only the extremes need a sqrt.
/// Among equal angles the steepest line wins: the nearest neighbour for the largest angle (the
/// minimal radius), the farthest for the smallest; the result does not depend on the order of points.
struct Interval {
  double cos_largest = 2, cos_smallest = -1;  // 2 and -1: no neighbour yet
  double d2_largest = 0, d2_smallest = 0;
  bool empty() const { return cos_smallest < 0; }
  void Add(double c, double d2) {
    if (c < cos_largest || (c == cos_largest && d2 < d2_largest)) cos_largest = c, d2_largest = d2;
    if (c > cos_smallest || (c == cos_smallest && d2 > d2_smallest)) cos_smallest = c, d2_smallest = d2;
  }
};

/// The angle between undirected normals in [0, pi/2] from |cos| (clamped: rounding can pass 1).
double Angle(double abs_cos) { return std::acos(std::min(abs_cos, 1.0)); }

/// The least-squares line d = r alpha through the origin (the paper's regression on eq. 3):
/// r = sum(alpha d) / sum(alpha^2).
struct LineThroughOrigin {
  double aa = 0, ad = 0;
  void Add(double alpha, double d) { aa += alpha * alpha, ad += alpha * d; }
  /// r, capped; parallel normals throughout (every alpha 0: a plane, r infinite) give the cap.
  double Radius(double cap) const { return aa > 0 ? std::min(ad / aa, cap) : cap; }
};

/// The entries of idx whose point is finite and whose normal is finite and non-zero.
std::vector<std::size_t> Usable(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Matrix3Xd& normals) {
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const Eigen::Vector3d n = normals.col(static_cast<Eigen::Index>(i));
    if (P.col(idx[i]).allFinite() && n.allFinite() && n.norm() > 0) usable.push_back(i);
  }
  return usable;
}
std::vector<int> PointsOf(const std::vector<int>& idx, const std::vector<std::size_t>& entries) {
  std::vector<int> out(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) out[k] = idx[entries[k]];
  return out;
}

/// The usable points on a grid, ordered by cell (each cell's members contiguous), with coordinates
/// and unit normals in separate arrays: the pair loop reads them in runs.
struct CellOrdered {
  CellOrdered(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Matrix3Xd& normals, double cell)
      : usable(Usable(P, idx, normals)), grid(P, PointsOf(idx, usable), cell) {
    for (const auto& members : grid.members) {
      begin.push_back(at.size());
      stride.push_back((members.size() + kMaxCellNeighbours - 1) / kMaxCellNeighbours);
      largest_cell = std::max(largest_cell, members.size());
      for (int m : members) {
        const std::size_t i = usable[static_cast<std::size_t>(m)];
        const Eigen::Vector3d p = P.col(idx[i]), n = normals.col(static_cast<Eigen::Index>(i)).normalized();
        x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z());
        nx.push_back(n.x()), ny.push_back(n.y()), nz.push_back(n.z());
        at.push_back(i);
      }
    }
    begin.push_back(at.size());
  }
  std::vector<std::size_t> usable;  // entries of idx
  internal::PointGrid grid;         // of the usable points
  std::vector<double> x, y, z, nx, ny, nz;
  std::vector<std::size_t> at;     // per point its entry of idx
  std::vector<std::size_t> begin;  // per cell its first point, then one past the last
  std::vector<std::size_t> stride;  // per cell: every stride-th member is a neighbour (1: all)
  std::size_t largest_cell = 0;    // members
};

/// Every point's intervals (distance_bins each, point after point), filled from the pairs of points
/// within radius_m: each pair once, for both its points (the distance and angle are symmetric); with
/// a thinned cell, each point with the neighbours that cell offers.
class PairWalk {
 public:
  PairWalk(const CellOrdered& s, const RsdOptions& o)
      : s_(s), bins_(static_cast<std::size_t>(o.distance_bins)), r2_(o.radius_m * o.radius_m),
        bin_scale_(o.distance_bins * o.distance_bins / r2_), bin_of_(bins_ * bins_ + 1),
        intervals_(s.at.size() * bins_), near_(s.largest_cell), near_d2_(s.largest_cell) {
    // The interval of d is floor(d bins / r) = floor(sqrt(t)) for t = d^2 (bins / r)^2, which equals
    // floor(sqrt(floor(t))): a table on floor(t) saves a sqrt per pair. d = r falls into the last.
    for (std::size_t t = 0; t < bin_of_.size(); ++t)
      bin_of_[t] = std::min(bins_ - 1, static_cast<std::size_t>(std::sqrt(static_cast<double>(t))));
  }

  /// The pairs with one point in cell a and one in cell b (within a cell, each pair once).
  void AddCells(std::size_t a, std::size_t b) {
    if (s_.stride[a] == 1 && s_.stride[b] == 1) {
      for (std::size_t p = s_.begin[a]; p < s_.begin[a + 1]; ++p)
        AddPairs<true>(p, Near(p, a == b ? p + 1 : s_.begin[b], s_.begin[b + 1], 1));
      return;
    }
    // Thinned: each point of a with b's offered points, and (b another cell) each of b with a's.
    for (std::size_t p = s_.begin[a]; p < s_.begin[a + 1]; ++p) AddPairs<false>(p, Near(p, s_.begin[b], s_.begin[b + 1], s_.stride[b]));
    if (a != b)
      for (std::size_t q = s_.begin[b]; q < s_.begin[b + 1]; ++q) AddPairs<false>(q, Near(q, s_.begin[a], s_.begin[a + 1], s_.stride[a]));
  }

  /// {r_min, r_max} of point p (NaN when it has no neighbour).
  std::pair<double, double> Radii(std::size_t p, double cap) const {
    // The minimal radius from the largest angle of each interval, the maximal from the smallest.
    LineThroughOrigin largest, smallest;
    bool any = false;
    for (std::size_t k = 0; k < bins_; ++k) {
      const Interval& v = intervals_[p * bins_ + k];
      if (v.empty()) continue;
      largest.Add(Angle(v.cos_largest), std::sqrt(v.d2_largest));
      smallest.Add(Angle(v.cos_smallest), std::sqrt(v.d2_smallest));
      any = true;
    }
    if (!any) return {kNaN, kNaN};
    const double a = largest.Radius(cap), b = smallest.Radius(cap);
    // On a sphere both lines have the same slope, and the sampling can order them either way.
    return {std::min(a, b), std::max(a, b)};
  }

 private:
  /// Collects the points q in [q0, q1) (every stride-th) within radius_m of p and their squared
  /// distances; returns how many. Without a branch per point: about a third of the candidates are in, unpredictably. (A
  /// single comparison: with a second one, GCC spilled the flag to the stack at -O2 or -O3, which
  /// halved the speed.)
  std::size_t Near(std::size_t p, std::size_t q0, std::size_t q1, std::size_t stride) {
    const double *x = s_.x.data(), *y = s_.y.data(), *z = s_.z.data();
    const double px = x[p], py = y[p], pz = z[p], r2 = r2_;
    std::size_t* near = near_.data();
    double* near_d2 = near_d2_.data();
    std::size_t n = 0;
    for (std::size_t q = q0; q < q1; q += stride) {
      const double dx = x[q] - px, dy = y[q] - py, dz = z[q] - pz;
      const double d2 = dx * dx + dy * dy + dz * dz;
      near[n] = q, near_d2[n] = d2;
      n += d2 <= r2;
    }
    return n;
  }
  /// Adds the pairs of p and its n near points to p's intervals, and to theirs when `both`.
  template <bool both>
  void AddPairs(std::size_t p, std::size_t n) {
    const double *nx = s_.nx.data(), *ny = s_.ny.data(), *nz = s_.nz.data();
    const double npx = nx[p], npy = ny[p], npz = nz[p], scale = bin_scale_;
    const std::size_t *bin_of = bin_of_.data(), *near = near_.data(), bins = bins_;
    const double* near_d2 = near_d2_.data();
    Interval* intervals = intervals_.data();
    Interval* at_p = intervals + p * bins;
    for (std::size_t t = 0; t < n; ++t) {
      const std::size_t q = near[t];
      const double d2 = near_d2[t];
      if (d2 == 0) continue;  // coincident: d = 0 fits any radius
      const double c = std::abs(npx * nx[q] + npy * ny[q] + npz * nz[q]);
      const std::size_t k = bin_of[static_cast<std::size_t>(d2 * scale)];
      at_p[k].Add(c, d2);
      if (both) intervals[q * bins + k].Add(c, d2);
    }
  }

  const CellOrdered& s_;
  std::size_t bins_;
  double r2_, bin_scale_;
  std::vector<std::size_t> bin_of_;  // floor(d^2 (bins / r)^2) -> interval
  std::vector<Interval> intervals_;
  std::vector<std::size_t> near_;  // scratch: p's near points and their squared distances
  std::vector<double> near_d2_;
};

void CheckInputs(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Matrix3Xd& normals) {
  if (static_cast<std::size_t>(normals.cols()) != idx.size())
    throw core::Error("EstimateRsd: normals has " + std::to_string(normals.cols()) + " columns for " +
                      std::to_string(idx.size()) + " points");
  for (int i : idx)
    if (i < 0 || i >= P.cols())
      throw core::Error("EstimateRsd: point index " + std::to_string(i) + " outside [0, " + std::to_string(P.cols()) + ")");
}
}  // namespace

Status RsdOptions::Validate() const {
  if (!(radius_m > 0) || !std::isfinite(radius_m))
    return Status::Fail("RsdOptions: radius_m must be positive and finite (is " + std::to_string(radius_m) + ")");
  if (distance_bins < 1 || distance_bins > kMaxDistanceBins)
    return Status::Fail("RsdOptions: distance_bins must be in [1, " + std::to_string(kMaxDistanceBins) + "] (is " +
                        std::to_string(distance_bins) + ")");
  if (!(plane_radius_m > 0) || !std::isfinite(plane_radius_m))
    return Status::Fail("RsdOptions: plane_radius_m must be positive and finite (is " + std::to_string(plane_radius_m) + ")");
  return Status::Ok();
}

Rsd EstimateRsd(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Matrix3Xd& normals,
                const RsdOptions& o) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  CheckInputs(P, idx, normals);
  Rsd rsd;
  rsd.r_min = rsd.r_max = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(idx.size()), kNaN);
  if (idx.empty()) {
    rsd.status = Status::Fail("EstimateRsd: no points");
    return rsd;
  }
  // Cells of the neighbourhood radius: a point's neighbours lie in the 27 cells around its own.
  const CellOrdered cells(P, idx, normals, o.radius_m);
  PairWalk walk(cells, o);
  for (std::size_t a = 0; a < cells.grid.keys.size(); ++a)
    cells.grid.ForCube(cells.grid.keys[a], 1, [&](int b) {
      if (b >= static_cast<int>(a)) walk.AddCells(a, static_cast<std::size_t>(b));  // each pair of cells once
    });
  for (std::size_t p = 0; p < cells.at.size(); ++p) {
    const auto [r_min, r_max] = walk.Radii(p, o.plane_radius_m);
    const auto i = static_cast<Eigen::Index>(cells.at[p]);
    rsd.r_min[i] = r_min, rsd.r_max[i] = r_max;
  }
  return rsd;
}

}  // namespace s2g::modeling
