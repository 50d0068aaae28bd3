// Bounded cylinders from seed points (../shared/papers/supervised-world-modeling-with-primitives.md,
// section 3.2): the axis from two parallel vectors, the arc sweep in 7.5 degree steps for the centre
// and radius, the segmentation by radius, Levenberg-Marquardt over five parameters and the height
// boundary in 10 degree sectors; and the one-seed variant.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "../plane_geometry.h"
#include "primed.h"
#include "s2g/modeling/fitting.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {
using core::Status;
using internal::Mm;
using internal::Primed;
using internal::kMinSigmaM;

namespace {

constexpr double kDeg = M_PI / 180.0;
/// The parallel vectors join points in the first and last fifth of the seed region along the seeds'
/// axis direction (assumed), at most this many points from each end (evenly subsampled).
constexpr double kEndFraction = 0.2;
constexpr std::size_t kMaxEndPoints = 30;
/// The axis estimate averages the most nearly parallel pairs of vectors (assumed).
constexpr std::size_t kBestPairs = 10;
/// The surface along the axis is one piece: a gap along z' wider than this ends it (ours; the paper's
/// raw min/max would take any stray point on the infinite cylinder). Assumed: 5 cm.
constexpr double kMaxAxialGapM = 0.05;
/// ... and where a slice of it this long covers under kMinArcCoverage of the widest slice's sectors
/// around the axis (ours, assumed: a cylinder lying on a surface meets it along a strip beyond its
/// ends, at the radius but in a narrow arc; on vermiculite_pit, one-seed drums ran 1.1 m on along the
/// pit that way; measured).
constexpr double kArcSliceM = 0.05;
constexpr double kMinArcCoverage = 1.0 / 3.0;
/// Rounds of segmentation by radius and Levenberg-Marquardt, each from the last one's cylinder, until
/// the segmented points no longer change (measured: 3-6 on the corner_pipes scans). A fit still
/// moving after this many fails (ours: on vermiculite_pit, one-seed drums picked near the ground
/// crept on for 20 rounds, taking in the ground where the drum meets it, to a radius 12-25 mm too
/// large; with kSettledRadiusM no right one-seed pick of three draws of about 330 fails this way).
constexpr int kMaxRefineRounds = 10;
/// ... unless its radius moved at most this much in the last round (ours: on the quantised Kinect
/// depths a few points at the band's edges go in and out every round while the fit stays put,
/// measured 0.003-0.024 mm per round on the mOSD cans; the creeping drums moved 0.2 mm).
constexpr double kSettledRadiusM = 1e-4;
constexpr int kLmIterations = 30;
/// A view's own radius counts with at least this many inliers (assumed: a few scan lines of an arc).
constexpr std::size_t kMinViewPoints = 200;

double Wrap(double a) {  // to (-pi, pi]
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

std::optional<Eigen::Vector2d> Circumcentre(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  // The intersection of the perpendicular bisectors of the chords ab and bc.
  const double d = 2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-12) return std::nullopt;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  return Eigen::Vector2d((a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
                         (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
}

std::vector<int> EvenSubsample(const std::vector<int>& v, std::size_t n) {
  if (v.size() <= n) return v;
  std::vector<int> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(v[k * v.size() / n]);
  return out;
}

// The mean direction of the most nearly parallel pairs (one vector from each list), signed along `ref`.
std::optional<Eigen::Vector3d> MostParallel(const std::vector<Eigen::Vector3d>& A, const std::vector<Eigen::Vector3d>& B,
                                            const Eigen::Vector3d& ref) {
  struct Pair {
    double cos;
    std::size_t a, b;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < A.size(); ++i)
    for (std::size_t j = 0; j < B.size(); ++j) pairs.push_back({A[i].normalized().dot(B[j].normalized()), i, j});
  if (pairs.empty()) return std::nullopt;
  const std::size_t n = std::min(kBestPairs, pairs.size());
  std::partial_sort(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(n), pairs.end(),
                    [](const Pair& x, const Pair& y) { return x.cos > y.cos || (x.cos == y.cos && (x.a < y.a || (x.a == y.a && x.b < y.b))); });
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k)
    for (const Eigen::Vector3d& v : {A[pairs[k].a], B[pairs[k].b]}) sum += (v.dot(ref) < 0 ? -v : v).normalized();
  if (sum.norm() < 1e-9) return std::nullopt;
  return sum.normalized();
}

// Four seeds: the region they span on the cylinder's side, split into halves across the axis; in
// each half the vectors from its first to its last fifth along the seeds' axis direction; the axis
// is the direction of the most nearly parallel pair.
std::optional<Eigen::Vector3d> AxisFromFourSeeds(const Eigen::Matrix3Xd& data, const std::vector<Eigen::Vector3d>& u,
                                                 std::vector<int>* region_out) {
  const Eigen::Vector3d d0 = (u[1] - u[0]).normalized();
  Eigen::Vector3d e0 = u[3] - u[2];
  e0 -= e0.dot(d0) * d0;
  if (e0.norm() < 1e-9) return std::nullopt;
  e0.normalize();
  const Eigen::Vector3d n0 = d0.cross(e0);
  const Eigen::Vector3d c = (u[0] + u[1] + u[2] + u[3]) / 4;
  Eigen::AlignedBox3d box;
  for (const auto& s : u) box.extend(Eigen::Vector3d((s - c).dot(d0), (s - c).dot(e0), (s - c).dot(n0)));
  const double half_width = 0.5 * box.sizes().y();
  box.min().z() -= half_width;
  box.max().z() += half_width;
  std::vector<int> halves[2], &region = *region_out;
  const double mid_l = box.center().y(), len = box.sizes().x();
  std::vector<int> lo_end[2], hi_end[2];
  for (Eigen::Index i = 0; i < data.cols(); ++i) {
    const Eigen::Vector3d w = data.col(i) - c, q(w.dot(d0), w.dot(e0), w.dot(n0));
    if (!box.contains(q)) continue;
    region.push_back(static_cast<int>(i));
    const int h = q.y() < mid_l ? 0 : 1;
    if (q.x() <= box.min().x() + kEndFraction * len) lo_end[h].push_back(static_cast<int>(i));
    if (q.x() >= box.max().x() - kEndFraction * len) hi_end[h].push_back(static_cast<int>(i));
  }
  std::vector<Eigen::Vector3d> vectors[2];
  for (int h = 0; h < 2; ++h)
    for (int a : EvenSubsample(lo_end[h], kMaxEndPoints))
      for (int b : EvenSubsample(hi_end[h], kMaxEndPoints)) vectors[h].push_back(data.col(b) - data.col(a));
  return MostParallel(vectors[0], vectors[1], d0);
}

// One seed (section 3.2): a box grown about the seed until it has absorbed a point in every
// direction, then by those distances until it holds `n` points.
std::vector<int> GrowBox(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& s, int seed_col, int n) {
  // A box growing evenly absorbs p, on p's side of the seed, when its extent reaches the Chebyshev
  // distance max_j |p_j - s_j|: the first such point in each of the six directions sets that step.
  Eigen::Matrix<double, 6, 1> step;
  step.setConstant(INFINITY);
  for (Eigen::Index i = 0; i < data.cols(); ++i) {
    if (i == seed_col) continue;
    const Eigen::Vector3d w = data.col(i) - s;
    const double cheb = w.cwiseAbs().maxCoeff();
    for (int j = 0; j < 3; ++j) {
      if (w[j] > 0) step[2 * j + 1] = std::min(step[2 * j + 1], cheb);
      if (w[j] < 0) step[2 * j] = std::min(step[2 * j], cheb);
    }
  }
  for (int k = 0; k < 6; ++k)
    if (!std::isfinite(step[k])) step[k] = step.minCoeff();  // nothing on that side at all
  std::vector<int> inside;
  for (int m = 1; static_cast<int>(inside.size()) < n && m < 100000; m = m < 8 ? m + 1 : m * 5 / 4) {
    inside.clear();
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
      const Eigen::Vector3d w = data.col(i) - s;
      bool in = true;
      for (int j = 0; j < 3 && in; ++j) in = w[j] >= -m * step[2 * j] && w[j] <= m * step[2 * j + 1];
      if (in) inside.push_back(static_cast<int>(i));
    }
    if (inside.size() == static_cast<std::size_t>(data.cols())) break;
  }
  return inside;
}

// One seed: the axis is the direction of the straight line through the seed on the surface (the
// paper: "two parallel vectors extending in opposite directions from the seed"; a line on a cylinder,
// a ruling, runs along its axis). The paper finds it from pairs of points; here it comes from all the
// points within the box's reach of the seed at once (ours): a quadric height field fitted by least
// squares over the tangent plane, whose direction of zero curvature is that line. Measured on the
// Sandia scans, a 100-point patch reaches 4-5 cm, where single pairs cannot tell the line from a
// chord of a 10 cm pipe through 3-4 mm of noise, and the pairs' directions are then those of the
// sampling pattern.
std::optional<Eigen::Vector3d> AxisFromOneSeed(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& s,
                                               const std::vector<int>& box, std::string* why, double* curvature) {
  double reach = 0;
  for (int i : box) reach = std::max(reach, (data.col(i) - s).norm());
  std::vector<int> ball;
  for (Eigen::Index i = 0; i < data.cols(); ++i)
    if ((data.col(i) - s).norm() <= reach) ball.push_back(static_cast<int>(i));
  if (ball.size() < 6) return std::nullopt;
  const Eigen::Matrix3Xd P = internal::Columns(data, ball);
  const Eigen::Vector3d mean = P.rowwise().mean();
  const Eigen::Matrix3Xd C = P.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C * C.transpose());
  const Eigen::Vector3d n = es.eigenvectors().col(0), t1 = es.eigenvectors().col(2), t2 = n.cross(t1);
  // h = a x^2 + b x y + c y^2 + d x + e y + f over the tangent plane at the seed.
  Eigen::MatrixXd A(P.cols(), 6);
  Eigen::VectorXd h(P.cols());
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const Eigen::Vector3d w = P.col(i) - s;
    const double x = w.dot(t1), y = w.dot(t2);
    A.row(i) << x * x, x * y, y * y, x, y, 1.0;
    h[i] = w.dot(n);
  }
  const Eigen::VectorXd k = A.colPivHouseholderQr().solve(h);
  Eigen::Matrix2d H;
  H << 2 * k[0], k[1], k[1], 2 * k[2];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> hs(H);
  // The straight direction has the curvature of smaller magnitude.
  const int straight = std::abs(hs.eigenvalues()[0]) < std::abs(hs.eigenvalues()[1]) ? 0 : 1;
  const double curved = std::abs(hs.eigenvalues()[1 - straight]);
  // Flat about the seed: no axis (a curvature whose sagitta over the reach is under the noise).
  const double noise = std::max(kMinSigmaM, internal::LocalNoiseSigma(data, box));
  if (0.5 * curved * reach * reach < noise) {
    *why = "the surface about the seed is flat within the noise (curvature " + std::to_string(curved) + " per metre): no cylinder";
    return std::nullopt;
  }
  const Eigen::Vector2d d = hs.eigenvectors().col(straight);
  *curvature = curved;
  return (d.x() * t1 + d.y() * t2).normalized();
}

struct Arc {
  Eigen::Vector2d centre;
  double radius = 0, sigma = 0;
  Eigen::Vector2d middle = Eigen::Vector2d::UnitX();  // unit direction from the centre to the arc's middle
  double half_span = M_PI;                            // the arc spans middle +- half_span
};

// The least-squares circle through 2-D points (the algebraic fit x^2 + y^2 + D x + E y + F = 0).
std::optional<Arc> FitCircle(const std::vector<Eigen::Vector2d>& pts) {
  if (pts.size() < 3) return std::nullopt;
  Eigen::MatrixX3d A(static_cast<Eigen::Index>(pts.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) << pts[i].x(), pts[i].y(), 1.0;
    b[static_cast<Eigen::Index>(i)] = -pts[i].squaredNorm();
  }
  const Eigen::Vector3d x = A.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c(-0.5 * x[0], -0.5 * x[1]);
  const double r2 = c.squaredNorm() - x[2];
  if (!(r2 > 0) || !c.allFinite()) return std::nullopt;
  return Arc{c, std::sqrt(r2), 0.0};
}

// The arc sweep (section 3.2), in primed coordinates (axis along z'): from the circle through the
// chord (the middle seed and the chord's ends u3', u4'), the ends move in steps of arc_step_deg
// towards the arc's ends through neighbourhoods bounded by the radius +- k sigma_r; after each move
// the centre, the radius and sigma_r are estimated again, from the points the neighbourhoods found
// (a least-squares circle: the paper's perpendicular bisectors of chords, for more than three points).
std::optional<Arc> SweepArc(const std::vector<Eigen::Vector3d>& q, const Eigen::Vector2d& mid, Eigen::Vector2d end3,
                            Eigen::Vector2d end4, const std::vector<Eigen::Vector2d>& region, double z_lo, double z_hi,
                            const SupervisedOptions& o) {
  auto centre = Circumcentre(end3, mid, end4);
  if (!centre) return std::nullopt;
  Arc arc{*centre, (mid - *centre).norm(), 0};
  // A circle through three noisy points is a rough start: the region's own circle when it has one.
  std::vector<Eigen::Vector2d> found = region;
  if (const auto fit = FitCircle(found); fit && fit->radius < 10 * arc.radius) arc = *fit;
  std::vector<double> res;
  for (const auto& p : found) res.push_back((p - arc.centre).norm() - arc.radius);
  // The first neighbourhoods' bound: the paper sets sigma_r = 1 (in its data's unstated units); here
  // the spread of the seed region's points about the first circle.
  arc.sigma = std::max(kMinSigmaM, internal::RobustSigma(res));
  const double step = o.arc_step_deg * kDeg;
  auto angle = [&](const Eigen::Vector2d& p) { return std::atan2(p.y() - arc.centre.y(), p.x() - arc.centre.x()); };
  // The points of the sector from angle a0 by `span` (signed) within the radial band.
  auto sector = [&](double a0, double span) {
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : q) {
      if (p.z() < z_lo || p.z() > z_hi) continue;
      const Eigen::Vector2d xy = p.head<2>();
      if (std::abs((xy - arc.centre).norm() - arc.radius) > o.radius_sigmas * arc.sigma) continue;
      const double da = Wrap(angle(xy) - a0) * (span < 0 ? -1 : 1);
      if (da >= 0 && da <= std::abs(span)) pts.push_back(xy);
    }
    return pts;
  };
  auto mean = [](const std::vector<Eigen::Vector2d>& pts) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& p : pts) m += p;
    return Eigen::Vector2d(m / static_cast<double>(pts.size()));
  };
  const double am = angle(mid);
  double span3 = Wrap(angle(end3) - am), span4 = Wrap(angle(end4) - am);
  bool done3 = false, done4 = false;
  const int max_steps = static_cast<int>(std::ceil(2 * M_PI / step));
  for (int it = 0; it < max_steps && !(done3 && done4); ++it) {
    // Each end moves away from the middle seed, to the middle of the points its neighbourhood holds.
    for (auto [end, done, span] : {std::tuple<Eigen::Vector2d*, bool*, double*>{&end3, &done3, &span3}, {&end4, &done4, &span4}}) {
      if (*done) continue;
      const double dir = *span < 0 ? -1.0 : 1.0;
      const auto pts = sector(angle(*end), dir * step);
      if (pts.empty()) {
        *done = true;
        continue;
      }
      *end = mean(pts);
      found.insert(found.end(), pts.begin(), pts.end());
    }
    const auto fit = FitCircle(found);
    if (!fit) return std::nullopt;
    arc.centre = fit->centre;
    arc.radius = fit->radius;
    res.clear();
    for (const auto& p : found) res.push_back((p - arc.centre).norm() - arc.radius);
    arc.sigma = std::max(kMinSigmaM, internal::RobustSigma(res));
    span3 = Wrap(angle(end3) - angle(mid));
    span4 = Wrap(angle(end4) - angle(mid));
    // The arc has closed on itself: stop.
    if (std::abs(span3) + std::abs(span4) >= 2 * M_PI - 2 * step) break;
  }
  // The arc swept: from end3 through the middle seed to end4.
  const double am_end = angle(mid);
  const double s3 = Wrap(angle(end3) - am_end), s4 = Wrap(angle(end4) - am_end);
  const double a_mid = am_end + 0.5 * (s3 + s4);
  arc.middle = Eigen::Vector2d(std::cos(a_mid), std::sin(a_mid));
  arc.half_span = std::min(M_PI, 0.5 * std::abs(s4 - s3) + step);
  return arc;
}

// The points within `band` of the cylinder's surface whose positions along the axis form one piece
// (no gap wider than kMaxAxialGapM, no slice covering under kMinArcCoverage) with [t_lo, t_hi].
std::vector<int> SegmentByRadius(const Eigen::Matrix3Xd& data, const core::Cylinder& c, double band, double t_lo, double t_hi,
                                 const Eigen::Vector3d& middle, double half_span, double sector_deg) {
  const double min_cos = std::cos(half_span);
  std::vector<std::pair<double, int>> near;
  for (Eigen::Index i = 0; i < data.cols(); ++i) {
    const Eigen::Vector3d w = data.col(i) - c.center;
    const double t = w.dot(c.axis);
    const Eigen::Vector3d radial = w - t * c.axis;
    const double rho = radial.norm();
    // Within the band and within the arc the sweep found (the infinite cylinder also meets the
    // surfaces the object rests on or against, outside its visible arc).
    if (std::abs(rho - c.radius) <= band && (half_span >= M_PI || radial.dot(middle) >= min_cos * rho))
      near.emplace_back(t, static_cast<int>(i));
  }
  std::sort(near.begin(), near.end());
  std::vector<int> out;
  if (near.empty()) return out;
  // The run of positions without a gap that reaches into [t_lo, t_hi].
  std::size_t a = 0, b = 0;
  bool found = false;
  for (std::size_t k = 0; k < near.size() && !found; ++k) {
    if (k > 0 && near[k].first - near[k - 1].first > kMaxAxialGapM) a = k;
    if ((k + 1 == near.size() || near[k + 1].first - near[k].first > kMaxAxialGapM) && near[k].first >= t_lo &&
        near[a].first <= t_hi)
      b = k, found = true;
  }
  if (!found) return out;
  // Its slices along the axis, each with the sectors around the axis it covers; from the slice of the
  // middle of [t_lo, t_hi] outwards, the first slice covering too few ends it.
  const Eigen::Vector3d ux = core::AnyOrthogonal(c.axis), uy = c.axis.cross(ux);
  const int sectors = std::max(1, static_cast<int>(std::lround(360.0 / sector_deg)));
  const double t0 = near[a].first;
  const int slices = static_cast<int>((near[b].first - t0) / kArcSliceM) + 1;
  std::vector<std::vector<char>> covered(static_cast<std::size_t>(slices), std::vector<char>(static_cast<std::size_t>(sectors), 0));
  auto slice = [&](double t) { return std::clamp(static_cast<int>((t - t0) / kArcSliceM), 0, slices - 1); };
  for (std::size_t m = a; m <= b; ++m) {
    const Eigen::Vector3d w = data.col(near[m].second) - c.center;
    const double phi = std::atan2(w.dot(uy), w.dot(ux)) + M_PI;
    covered[static_cast<std::size_t>(slice(near[m].first))][static_cast<std::size_t>(std::min(sectors - 1, static_cast<int>(phi / (2 * M_PI) * sectors)))] = 1;
  }
  std::vector<int> cover(static_cast<std::size_t>(slices));
  for (int k = 0; k < slices; ++k) cover[static_cast<std::size_t>(k)] = std::count(covered[static_cast<std::size_t>(k)].begin(), covered[static_cast<std::size_t>(k)].end(), 1);
  const double limit = kMinArcCoverage * *std::max_element(cover.begin(), cover.end());
  const int from = slice(std::clamp(0.5 * (t_lo + t_hi), near[a].first, near[b].first));
  int lo = from, hi = from;
  while (lo > 0 && cover[static_cast<std::size_t>(lo - 1)] >= limit) --lo;
  while (hi + 1 < slices && cover[static_cast<std::size_t>(hi + 1)] >= limit) ++hi;
  for (std::size_t m = a; m <= b; ++m)
    if (const int k = slice(near[m].first); k >= lo && k <= hi) out.push_back(near[m].second);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

SeedCylinder SegmentCylinder(const Eigen::Matrix3Xd& data, const std::vector<Eigen::Vector3d>& seeds_in,
                             const SupervisedOptions& o, const std::vector<std::uint32_t>& views) {
  SeedCylinder out;
  out.sector_deg = o.sector_deg;
  if ((seeds_in.size() != 1 && seeds_in.size() != 4) || data.cols() < o.cylinder_neighbours) {
    out.status = Status::Fail("cylinder: needs one seed or four, and at least " + std::to_string(o.cylinder_neighbours) + " scan points");
    return out;
  }
  std::vector<Eigen::Vector3d> u;
  std::vector<int> seed_cols;
  for (const auto& s : seeds_in) {
    seed_cols.push_back(internal::NearestColumn(data, s));
    u.push_back(data.col(seed_cols.back()));
  }
  const bool one_seed = u.size() == 1;

  // The axis estimate and the points the sweep may use.
  std::vector<int> region;
  std::optional<Eigen::Vector3d> axis;
  std::string why;
  double seed_curvature = 0;  // one seed: across the axis, per metre
  if (one_seed) {
    region = GrowBox(data, u[0], seed_cols[0], o.cylinder_neighbours);
    axis = AxisFromOneSeed(data, u[0], region, &why, &seed_curvature);
  } else {
    axis = AxisFromFourSeeds(data, u, &region);
  }
  if (!axis || region.size() < 3) {
    out.status = Status::Fail(!why.empty() ? "cylinder: " + why
                                            : std::string("cylinder: no two parallel vectors found ") +
                                                  (one_seed ? "about the seed" : "in the region of the seeds"));
    return out;
  }

  // The data rotated so that the axis is z'.
  const Eigen::Vector3d c0 = internal::Columns(data, region).rowwise().mean();
  const Primed f = Primed::Along(*axis, c0, Eigen::Vector3d::UnitX());
  std::vector<Eigen::Vector3d> q(static_cast<std::size_t>(data.cols()));
  for (Eigen::Index i = 0; i < data.cols(); ++i) q[static_cast<std::size_t>(i)] = f.To(data.col(i));
  double z_lo = INFINITY, z_hi = -INFINITY;
  for (int i : region) z_lo = std::min(z_lo, q[static_cast<std::size_t>(i)].z()), z_hi = std::max(z_hi, q[static_cast<std::size_t>(i)].z());
  if (one_seed) {
    // The box is short along a densely sampled axis: the sweep uses its reach about the seed instead.
    double reach = 0;
    for (int i : region) reach = std::max(reach, (data.col(i) - u[0]).norm());
    const double zs = f.To(u[0]).z();
    z_lo = std::min(z_lo, zs - reach), z_hi = std::max(z_hi, zs + reach);
  }

  // The chord: the middle seed (u1, u2 project near each other) and the two ends, u3', u4'; with one
  // seed, the two of its box's points farthest from it on opposite sides across the axis.
  Eigen::Vector2d mid = Eigen::Vector2d::Zero(), e3 = mid, e4 = mid;
  if (one_seed) {
    mid = f.To(u[0]).head<2>();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i : region) mean += q[static_cast<std::size_t>(i)].head<2>();
    mean /= static_cast<double>(region.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int i : region) {
      const Eigen::Vector2d w = q[static_cast<std::size_t>(i)].head<2>() - mean;
      cov += w * w.transpose();
    }
    const Eigen::Vector2d lateral = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
    double lo = INFINITY, hi = -INFINITY;
    for (int i : region) {
      const Eigen::Vector2d xy = q[static_cast<std::size_t>(i)].head<2>();
      const double l = (xy - mid).dot(lateral);
      if (l < lo) lo = l, e3 = xy;
      if (l > hi) hi = l, e4 = xy;
    }
  } else {
    mid = 0.5 * (f.To(u[0]) + f.To(u[1])).head<2>();
    e3 = f.To(u[2]).head<2>();
    e4 = f.To(u[3]).head<2>();
  }
  std::vector<Eigen::Vector2d> region_xy;
  for (int i : region)
    if (const auto& p = q[static_cast<std::size_t>(i)]; p.z() >= z_lo && p.z() <= z_hi) region_xy.push_back(p.head<2>());
  const auto arc = SweepArc(q, mid, e3, e4, region_xy, z_lo, z_hi, o);
  if (!arc || !(arc->radius > 0)) {
    out.status = Status::Fail("cylinder: the seeds' projections along the axis estimate are collinear: no arc");
    return out;
  }

  // Segmentation by radius, then Levenberg-Marquardt over the five free parameters (eqs. 1-2: the
  // centre's and the axis' x', y' with their z' fixed, and r; RefineCylinder moves the same five in
  // the frame of the current axis, on the geometric residual |D - (c + t a)| - r with t from eq. 2),
  // repeated from each result.
  core::Cylinder cyl;
  cyl.axis = f.Axis(2);
  cyl.center = f.From(Eigen::Vector3d(arc->centre.x(), arc->centre.y(), 0.5 * (z_lo + z_hi)));
  cyl.radius = arc->radius;
  double sigma = arc->sigma;
  const Eigen::Vector3d arc_middle = f.R.transpose() * Eigen::Vector3d(arc->middle.x(), arc->middle.y(), 0.0);
  if (!one_seed) {
    // The noise at the seeds: the spread of each one's 100 nearest points about the arc's cylinder,
    // less their mean offset from it (on quantised depths, the spread across the depth steps).
    double noise = kMinSigmaM;
    for (const auto& s : u) {
      std::vector<double> res;
      for (int i : internal::NearestColumns(data, s, o.cylinder_neighbours)) res.push_back(internal::RadialResidual(cyl, data.col(i)));
      noise = std::max(noise, internal::RmsAboutMean(res));
    }
    if (arc->sigma > o.max_arc_noise_ratio * noise) {
      std::ostringstream m;
      m << "cylinder: the arc through the seeds spreads " << Mm(arc->sigma) << " about its circle, "
        << arc->sigma / noise << " times the noise at the seeds (" << Mm(noise) << "; at most " << o.max_arc_noise_ratio
        << "): the seeds' region is not one cylinder";
      out.status = Status::Fail(m.str());
      return out;
    }
  }

  std::vector<int> T;
  bool settled = false;
  double last_radius = cyl.radius;
  for (int round = 0; round < kMaxRefineRounds; ++round) {
    double t_lo = INFINITY, t_hi = -INFINITY;
    for (int i : region) {
      const double t = (data.col(i) - cyl.center).dot(cyl.axis);
      t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
    }
    const Eigen::Vector3d middle = (arc_middle - arc_middle.dot(cyl.axis) * cyl.axis).normalized();
    std::vector<int> next = SegmentByRadius(data, cyl, o.radius_sigmas * sigma, t_lo, t_hi, middle, arc->half_span, o.sector_deg);
    if (next == T) {
      settled = true;
      break;
    }
    T = std::move(next);
    if (T.size() < 5) {
      out.status = Status::Fail("cylinder: fewer than 5 points within " + Mm(o.radius_sigmas * sigma) + " of the radius estimate " + Mm(cyl.radius));
      return out;
    }
    last_radius = cyl.radius;
    cyl = RefineCylinder(internal::Columns(data, T), cyl, kLmIterations);
    std::vector<double> res;
    for (int i : T) res.push_back(internal::RadialResidual(cyl, data.col(i)));
    sigma = std::max(kMinSigmaM, internal::RobustSigma(res));
  }
  if (!(cyl.radius > 0) || !cyl.axis.allFinite()) {
    out.status = Status::Fail("cylinder: the least-squares fit diverged");
    return out;
  }
  if (!settled && std::abs(cyl.radius - last_radius) > kSettledRadiusM) {
    out.status = Status::Fail("cylinder: the segmentation by radius and the least-squares fit have not settled after " +
                              std::to_string(kMaxRefineRounds) + " rounds (the radius still moved " +
                              Mm(std::abs(cyl.radius - last_radius)) + " in the last): the surface about the seeds is not one cylinder");
    return out;
  }

  if (views.size() == static_cast<std::size_t>(data.cols())) {
    // Each view's own radius, weighted by its inliers.
    std::map<std::uint32_t, std::vector<int>> by_view;
    for (int i : T) by_view[views[static_cast<std::size_t>(i)]].push_back(i);
    if (by_view.size() > 1) {
      double sum = 0, n = 0;
      for (const auto& [v, pts] : by_view) {
        if (pts.size() < kMinViewPoints) continue;
        sum += RefineCylinder(internal::Columns(data, pts), cyl, kLmIterations).radius * static_cast<double>(pts.size());
        n += static_cast<double>(pts.size());
      }
      if (n > 0) cyl.radius = sum / n;
    }
  }
  if (cyl.axis.z() < 0) cyl.axis = -cyl.axis;  // up where it can be, for a stable sector frame
  // The height boundary: min and max along the axis in each sector.
  const Eigen::Vector3d ux = core::AnyOrthogonal(cyl.axis), uy = cyl.axis.cross(ux);
  const int sectors = static_cast<int>(std::lround(360.0 / o.sector_deg));
  out.heights.assign(static_cast<std::size_t>(sectors), Eigen::Vector2d(NAN, NAN));
  double lo = INFINITY, hi = -INFINITY, ss = 0;
  for (int i : T) {
    const Eigen::Vector3d w = data.col(i) - cyl.center;
    const double t = w.dot(cyl.axis);
    const double a = std::atan2(w.dot(uy), w.dot(ux)) + M_PI;
    const int s = std::min(sectors - 1, static_cast<int>(a / (2 * M_PI) * sectors));
    Eigen::Vector2d& h = out.heights[static_cast<std::size_t>(s)];
    h = std::isnan(h[0]) ? Eigen::Vector2d(t, t) : Eigen::Vector2d(std::min(h[0], t), std::max(h[1], t));
    lo = std::min(lo, t), hi = std::max(hi, t);
    ss += std::pow((w - t * cyl.axis).norm() - cyl.radius, 2);
  }
  cyl.center += 0.5 * (lo + hi) * cyl.axis;
  cyl.height = hi - lo;
  for (auto& h : out.heights) h.array() -= 0.5 * (lo + hi);
  out.cylinder = cyl;
  out.inliers = T;
  out.sigma_r_m = sigma;
  out.rms_m = std::sqrt(ss / static_cast<double>(T.size()));

  if (one_seed) {
    // The paper's caveat: the one-seed method needs the seed's 100 nearest points on the cylinder.
    // They are when they lie about as close to it as to their own best cylinder.
    const std::vector<int> near = internal::NearestColumns(data, u[0], o.cylinder_neighbours);
    const Eigen::Matrix3Xd N = internal::Columns(data, near);
    const core::Cylinder own = RefineCylinder(N, cyl, kLmIterations);
    std::vector<double> found, theirs;
    for (Eigen::Index i = 0; i < N.cols(); ++i)
      found.push_back(internal::RadialResidual(cyl, N.col(i))), theirs.push_back(internal::RadialResidual(own, N.col(i)));
    out.status = internal::NeighboursOnSurface("cylinder", found, theirs, sigma, internal::CountIn(near, T), o);  // T is sorted
    if (out.status.ok() && seed_curvature * cyl.radius > o.max_curvature_radius_ratio) {
      std::ostringstream m;
      m << "cylinder: the radius found, " << Mm(cyl.radius) << ", is " << seed_curvature * cyl.radius
        << " times the radius the surface about the seed bends with (" << Mm(1 / seed_curvature) << "; at most "
        << o.max_curvature_radius_ratio << "): not the seed's cylinder (choose a seed away from edges)";
      out.status = Status::Fail(m.str());
    }
  }
  return out;
}

core::TriangleMesh SeedCylinderMesh(const SeedCylinder& s, int segments) {
  // The side between each sector's boundary heights (sectors without points take the extremes of
  // the others), closed by a fan at each end.
  const core::Cylinder& c = s.cylinder;
  const int sectors = static_cast<int>(s.heights.size());
  const Eigen::Vector3d ux = core::AnyOrthogonal(c.axis), uy = c.axis.cross(ux);
  auto height_at = [&](double a, int end) {
    if (sectors == 0) return (end ? 0.5 : -0.5) * c.height;
    const int k = std::clamp(static_cast<int>((a + M_PI) / (2 * M_PI) * sectors), 0, sectors - 1);
    const double h = s.heights[static_cast<std::size_t>(k)][end];
    return std::isnan(h) ? (end ? 0.5 : -0.5) * c.height : h;
  };
  core::TriangleMesh m;
  const int n = std::max(3, segments);
  m.vertices.resize(3, 2 * n + 2);
  double mean_lo = 0, mean_hi = 0;
  for (int k = 0; k < n; ++k) {
    const double a = (k + 0.5) * 2 * M_PI / n - M_PI;
    const Eigen::Vector3d r = c.radius * (std::cos(a) * ux + std::sin(a) * uy);
    const double lo = height_at(a, 0), hi = height_at(a, 1);
    m.vertices.col(k) = c.center + r + lo * c.axis;
    m.vertices.col(n + k) = c.center + r + hi * c.axis;
    mean_lo += lo / n, mean_hi += hi / n;
  }
  m.vertices.col(2 * n) = c.center + mean_lo * c.axis;
  m.vertices.col(2 * n + 1) = c.center + mean_hi * c.axis;
  m.faces.resize(3, 4 * n);
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    m.faces.col(4 * k) << k, k1, n + k1;
    m.faces.col(4 * k + 1) << k, n + k1, n + k;
    m.faces.col(4 * k + 2) << 2 * n, k1, k;
    m.faces.col(4 * k + 3) << 2 * n + 1, n + k, n + k1;
  }
  return m;
}

}  // namespace s2g::modeling
