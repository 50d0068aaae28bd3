// Bounded planes from seed points (../shared/papers/supervised-world-modeling-with-primitives.md,
// section 3.1): the seeds' least-squares plane, the 1-D segmentation within k sigma_z, the 2-D
// segmentation by ten bins and the 15% rule, wing-point removal and the convex hull.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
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

/// The one-seed plane grows in rounds of doubling reach from this many times the neighbours' radius
/// (ours, see OneSeedStart).
constexpr double kFirstReachFactor = 4.0;
constexpr int kMaxRounds = 24;
/// The gap that still joins is at least this (assumed: on a Kinect scan the 50 nearest reach 5-7 mm,
/// and shadows cut a table into patches too small to fix its plane; measured on the mOSD scans, a
/// seed's patch came out 5 degrees off).
constexpr double kMinLinkM = 0.02;
/// The band widens when the points it took spread this many times more than the sigma_z it was drawn
/// with (ours: the 50 nearest points of a Kinect scan lie within 0.5 mm of their own plane, but a
/// whole table several times that, over the depth quantisation's layers and the sensor's warp).
/// Gaussian noise cut at 3 sigma keeps its spread, a band filled evenly shows 2.2 times it; 1.5
/// (assumed) lets a rough ground beside a board fill part of it without widening.
constexpr double kWidenRatio = 1.5;
constexpr int kMaxWidenings = 6;

std::vector<double> Coordinate(const std::vector<Eigen::Vector3d>& q, const std::vector<int>& idx, int axis) {
  std::vector<double> c;
  c.reserve(idx.size());
  for (int i : idx) c.push_back(q[static_cast<std::size_t>(i)][axis]);
  return c;
}

// One pass of the 2-D segmentation along `axis`: the extent split into `bins` equal bins; from the
// fullest bin outwards, the first bin with fewer than `fraction` of its points is discarded with
// everything beyond it. With a one-seed `seed` (its primed coordinates), outwards from the seed's bin
// instead (ours: from the fullest, a seed on the sparse far part of a floor loses its own region;
// measured on box_on_floor and crate_corner). Returns whether points were discarded.
bool TrimSparseBins(const std::vector<Eigen::Vector3d>& q, std::vector<int>& idx, int axis, int bins, double fraction,
                    const std::optional<Eigen::Vector3d>& seed) {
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
  const int from = seed ? bin((*seed)[axis]) : fullest;
  int keep_lo = 0, keep_hi = bins - 1;
  for (int b = from - 1; b >= 0; --b)
    if (count[static_cast<std::size_t>(b)] < limit) {
      keep_lo = b + 1;
      break;
    }
  for (int b = from + 1; b < bins; ++b)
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

// The points of `idx` joined to `column` (one of them) through points of `idx` at most `link` apart,
// sorted. They lie near `plane`: a region grown from the column over a grid of cells link / 2 wide in
// it, each point checked against those of the 5 x 5 cells about its own (they hold every point within
// link of it).
std::vector<int> JoinedTo(const Eigen::Matrix3Xd& data, const std::vector<int>& idx, int column, double link,
                          const core::Plane& plane) {
  const internal::PlaneFrame pf(plane);
  const double cell = 0.5 * link;
  std::vector<Eigen::Vector2i> key(idx.size());
  Eigen::Vector2i lo = Eigen::Vector2i::Constant(std::numeric_limits<int>::max()), hi = -lo;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    key[k] = (pf.To2d(data.col(idx[k])) / cell).array().floor().cast<int>();
    lo = lo.cwiseMin(key[k]), hi = hi.cwiseMax(key[k]);
  }
  const auto start = std::find(idx.begin(), idx.end(), column);
  if (start == idx.end()) return {};
  // The points sorted by cell (counting sort over the dense grid of the cells' bounding box).
  const Eigen::Vector2i size = hi - lo + Eigen::Vector2i::Ones();
  auto flat = [&](const Eigen::Vector2i& c) { return static_cast<std::size_t>(c.y() - lo.y()) * static_cast<std::size_t>(size.x()) + static_cast<std::size_t>(c.x() - lo.x()); };
  std::vector<std::size_t> first(static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) + 1, 0);
  for (const auto& c : key) ++first[flat(c) + 1];
  for (std::size_t c = 1; c < first.size(); ++c) first[c] += first[c - 1];
  std::vector<std::size_t> order(idx.size()), fill(first.begin(), first.end() - 1);
  for (std::size_t k = 0; k < idx.size(); ++k) order[fill[flat(key[k])]++] = k;
  std::vector<char> seen(idx.size(), 0);
  std::vector<std::size_t> queue{static_cast<std::size_t>(start - idx.begin())};
  seen[queue.front()] = 1;
  const double link2 = link * link;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t k = queue[head];
    const Eigen::Vector3d p = data.col(idx[k]);
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const Eigen::Vector2i c = key[k] + Eigen::Vector2i(dx, dy);
        if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
        for (std::size_t m = first[flat(c)]; m < first[flat(c) + 1]; ++m)
          if (const std::size_t j = order[m]; !seen[j] && (data.col(idx[j]) - p).squaredNorm() <= link2) seen[j] = 1, queue.push_back(j);
      }
  }
  std::vector<int> out;
  for (std::size_t k : queue) out.push_back(idx[k]);
  std::sort(out.begin(), out.end());
  return out;
}

// Whether the residuals of `idx` about `plane` spread more than kWidenRatio x sigma; if so, sigma
// becomes their robust sigma.
bool Widen(const Eigen::Matrix3Xd& data, const core::Plane& plane, const std::vector<int>& idx, double& sigma) {
  std::vector<double> r;
  for (int i : idx) r.push_back(plane.SignedDistance(data.col(i)));
  const double spread = internal::RobustSigma(r);
  if (!(spread > kWidenRatio * sigma)) return false;
  sigma = spread;
  return true;
}

struct Initial {
  core::Plane plane;
  Eigen::Matrix3Xd points;              // the seeds the plane is fitted to (one seed: the points joined)
  std::vector<int> neighbours;          // one seed: its nearest points (to check at the end)
  double sigma_z = 0;
  double reach_m = 0;                   // one seed: the neighbours' radius
  double link_m = 0;                    // one seed: the gap that still joins
  int seed_column = -1;                 // one seed: its scan point
};

Eigen::Matrix3Xd Matrix(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

// The one-seed start (section 3.1): the plane of the seed's nearest points, grown over the surface.
// The paper then refits on "the points farthest from the seed that are closest to the mean elevation
// angle in each direction". Ours, in rounds of doubling reach: the plane refitted on every point within
// band_sigmas x sigma_z of it (the same elevation angle) that is joined to the seed through such points
// at most the neighbours' radius apart. Measured on the industrial scenes: the farthest points lie
// where a slightly tilted first plane leaves the surface, so they confirm the tilt, and across a gap
// they lie on another surface at the seed's height (vermiculite_pit's boards, 1-3 cm above a rough
// pit); one-seed planes were right on 298 of 328 picks that way.
std::optional<Initial> OneSeedStart(const Eigen::Matrix3Xd& data, int seed_column, const Eigen::Vector3d& view,
                                    const SupervisedOptions& o) {
  const Eigen::Vector3d seed = data.col(seed_column);
  Initial init;
  init.seed_column = seed_column;
  init.neighbours = internal::NearestColumns(data, seed, o.plane_neighbours);
  init.points = internal::Columns(data, init.neighbours);
  auto plane = internal::LeastSquaresPlane(init.points, view - seed);
  if (!plane) return std::nullopt;
  init.plane = *plane;
  init.sigma_z = SigmaZ(data, init.plane, {seed}, o.plane_neighbours);
  for (int i : init.neighbours) init.reach_m = std::max(init.reach_m, (data.col(i) - seed).norm());
  init.link_m = std::max(init.reach_m, kMinLinkM);
  int rounds = 0;
  for (double reach = kFirstReachFactor * init.link_m;; reach *= 2) {
    std::vector<int> near{seed_column};
    for (Eigen::Index i = 0; i < data.cols(); ++i)
      if (const Eigen::Vector3d d = data.col(i) - seed;
          i != seed_column && std::abs(init.plane.SignedDistance(data.col(i))) <= o.band_sigmas * init.sigma_z &&
          (d - d.dot(init.plane.normal) * init.plane.normal).norm() <= reach)
        near.push_back(static_cast<int>(i));
    const std::vector<int> joined = JoinedTo(data, near, seed_column, init.link_m, init.plane);
    init.points = internal::Columns(data, joined);
    plane = internal::LeastSquaresPlane(init.points, init.plane.normal);
    if (!plane) return std::nullopt;
    init.plane = *plane;
    const bool widened = Widen(data, init.plane, joined, init.sigma_z);
    // Done once the joined points end inside the reach (a farther one would join no more) and the band
    // no longer widens.
    double farthest = 0;
    for (int i : joined) {
      const Eigen::Vector3d d = data.col(i) - seed;
      farthest = std::max(farthest, (d - d.dot(init.plane.normal) * init.plane.normal).norm());
    }
    if ((farthest < reach - init.link_m && !widened) || ++rounds == kMaxRounds) break;
    if (widened) reach /= 2;  // the same reach again with the wider band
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
    auto start = OneSeedStart(data, internal::NearestColumn(data, seeds_in[0]), view_point, o);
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
    init.points = Matrix(seeds);
    init.sigma_z = SigmaZ(data, init.plane, seeds, o.plane_neighbours);
  }

  // The data rotated so that the plane is z' = 0 (x' horizontal where the plane is not), then the
  // 1-D segmentation.
  const Eigen::Vector3d on_plane = centre - init.plane.SignedDistance(centre) * init.plane.normal;
  // A level plane has no horizontal direction: x' then follows the longest spread of the seeds (of the
  // points the start reached, for one seed), so that the bins run along the sides of the rectangle they
  // were spread over.
  const Eigen::Matrix3Xd spread_c = init.points.colwise() - init.points.rowwise().mean();
  const Eigen::Vector3d x_hint =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread_c * spread_c.transpose()).eigenvectors().col(2);
  const Primed f = Primed::Along(init.plane.normal, on_plane, x_hint);
  const std::vector<Eigen::Vector3d> q = ToPrimed(f, data);
  const std::optional<Eigen::Vector3d> seed_q = one_seed ? std::optional(q[static_cast<std::size_t>(init.seed_column)]) : std::nullopt;
  std::vector<int> T;
  std::optional<core::Plane> refit;
  for (int widening = 0;; ++widening) {
    T = Band(q, o.band_sigmas * init.sigma_z);
    // 2-D segmentation: the seeds' bounding box grown about its centre, then the sparse bins. One seed
    // has no box; ours: only the points joined to the seed as in the start (see OneSeedStart; without
    // it the bins keep any surface at the seed's height, such as vermiculite_pit's other board).
    if (one_seed) {
      T.push_back(init.seed_column);
      std::sort(T.begin(), T.end());
      T.erase(std::unique(T.begin(), T.end()), T.end());
      T = JoinedTo(data, T, init.seed_column, init.link_m, init.plane);
    } else {
      Eigen::AlignedBox2d box;
      for (const auto& s : seeds) box.extend(f.To(s).head<2>());
      const Eigen::Vector2d c = box.center(), h = 0.5 * o.seed_box_growth * box.sizes();
      std::vector<int> kept;
      for (int i : T)
        if (((q[static_cast<std::size_t>(i)].head<2>() - c).array().abs() <= h.array()).all()) kept.push_back(i);
      T.swap(kept);
    }
    for (bool changed = true; changed;) {
      changed = TrimSparseBins(q, T, 0, o.bins, o.sparse_bin_fraction, seed_q);
      changed |= TrimSparseBins(q, T, 1, o.bins, o.sparse_bin_fraction, seed_q);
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
    // points fix its orientation far better than a few seeds); the band again, wider, while the
    // segment spreads more than the band's sigma_z (see kWidenRatio).
    refit = internal::LeastSquaresPlane(internal::Columns(data, T), init.plane.normal);
    if (!refit) {
      out.status = Status::Fail("plane: the segmented points are collinear");
      return out;
    }
    if (widening == kMaxWidenings || !Widen(data, *refit, T, init.sigma_z)) break;
  }
  // The band taken again about the refitted plane within the segmented extent, and the convex hull.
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
    out.status = internal::NeighboursOnSurface("plane", found, own, sigma, internal::CountIn(init.neighbours, out.inliers), o);
    // ... and when their own plane departs from it at their farthest by at most
    // max_neighbour_departure_m (their plane's tilt off it times their reach).
    const double tilt = own_plane ? std::acos(std::min(1.0, std::abs(own_plane->normal.dot(out.plane.plane.normal)))) : M_PI / 2;
    const double departure = std::tan(std::min(tilt, 1.5)) * init.reach_m;
    if (out.status.ok() && departure > o.max_neighbour_departure_m) {
      std::ostringstream m;
      m.precision(3);
      m << "plane: the plane of the seed's " << init.neighbours.size() << " nearest points is " << tilt * 180.0 / M_PI
        << " degrees off the plane found, " << Mm(departure) << " at their farthest (at most " << Mm(o.max_neighbour_departure_m)
        << "): they are not all on one plane, which the one-seed method needs (choose a seed away from edges)";
      out.status = Status::Fail(m.str());
    }
  }
  return out;
}

}  // namespace s2g::modeling


