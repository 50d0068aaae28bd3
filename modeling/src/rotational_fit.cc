#include "s2g/modeling/rotational_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include "least_squares.h"
#include "robust_stats.h"

namespace s2g::modeling {
using core::Status;

namespace {
using internal::RobustExtreme;
constexpr double kDeg = M_PI / 180.0;
// A normal line within asin(kMinLineSine) (17 deg) of the axis direction is nearly parallel to it:
// its distance to the axis is the point's radius, not a measure of the axis (assumed).
constexpr double kMinLineSine = 0.3;
// A point faces outward (lies on the outer wall) when its normal's radial component exceeds this, and
// inward (a cavity's wall) when it is below minus this: within 72.5 deg of the radial direction
// (assumed; a bowl's wall at 45 deg has 0.71).
constexpr double kRadialCos = 0.3;

// Minimal radii below this are "very small" for the rotational fit (PreferredLines). Assumed, from
// what the RSD (3 cm neighbourhood, PCA normals) reads on simulated Kinect views of tabletop/teapot
// (seeds 1-3): it reads no radius below about 11 mm (a 90 deg turn across the neighbourhood); the
// handles' and the spout's points (off the body's contour) have a median of 12-15 mm, 46-95% of
// them below 15 mm, the bodies' contour inliers (r 41-68 mm) a median of 23-25 mm, 2-14% below.
constexpr double kMinSampleRadiusM = 0.015;

// Unit vectors e1, e2 orthogonal to u (and to each other).
std::pair<Eigen::Vector3d, Eigen::Vector3d> Basis(const Eigen::Vector3d& u) {
  const Eigen::Vector3d e1 = core::AnyOrthogonal(u);
  return {e1, u.cross(e1).normalized()};
}

// The lines whose direction is far enough from u to measure the axis.
std::vector<Eigen::Index> UsableLines(const OrientedPoints& lines, const Eigen::Vector3d& u) {
  std::vector<Eigen::Index> use;
  for (Eigen::Index i = 0; i < lines.n.cols(); ++i)
    if (u.cross(lines.n.col(i)).norm() >= kMinLineSine) use.push_back(i);
  return use;
}

// Height, radius and radial normal component of every point about an axis.
struct HalfPlane {
  std::vector<double> h, r, radial_cos;
};
HalfPlane Project(const OrientedPoints& op, const Axis& axis) {
  HalfPlane hp;
  const auto n = op.size();
  hp.h.resize(n), hp.r.resize(n), hp.radial_cos.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const Eigen::Vector3d d = op.p.col(i) - axis.point;
    const double h = d.dot(axis.direction);
    const Eigen::Vector3d radial = d - h * axis.direction;
    const double r = radial.norm();
    hp.h[k] = h;
    hp.r[k] = r;
    hp.radial_cos[k] = r > 1e-12 ? op.n.col(i).dot(radial) / r : 0.0;
  }
  return hp;
}

// Least-squares contour through the points `idx` of the half-plane.
std::optional<Contour> FitContourTo(const HalfPlane& hp, const std::vector<int>& idx, int degree) {
  if (idx.size() < 10) return std::nullopt;
  std::vector<double> hs;
  for (int i : idx) hs.push_back(hp.h[static_cast<std::size_t>(i)]);
  Contour c;
  c.h_lo = RobustExtreme(hs, false);
  c.h_hi = RobustExtreme(hs, true);
  c.h_mid = 0.5 * (c.h_lo + c.h_hi);
  c.h_half = std::max(0.5 * (c.h_hi - c.h_lo), 1e-3);
  // At least ten points per coefficient, and a constant over a span shorter than 5 mm.
  int deg = std::min<int>(degree, static_cast<int>(idx.size() / 10) - 1);
  if (c.h_hi - c.h_lo < 0.005) deg = 0;
  deg = std::max(deg, 0);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(idx.size()), deg + 1);
  Eigen::VectorXd b(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const auto i = static_cast<std::size_t>(idx[k]);
    const double t = std::clamp((hp.h[i] - c.h_mid) / c.h_half, -1.0, 1.0);
    double tp = 1.0;
    for (int j = 0; j <= deg; ++j, tp *= t) A(static_cast<Eigen::Index>(k), j) = tp;
    b[static_cast<Eigen::Index>(k)] = hp.r[i];
  }
  c.c = A.colPivHouseholderQr().solve(b);
  return c;
}

// Distance of a half-plane point from the contour (the radial gap, scaled to the normal direction).
double ContourDistance(const Contour& c, double h, double r) {
  const double s = c.Slope(h);
  return std::abs(r - c.Radius(h)) / std::sqrt(1.0 + s * s);
}

// The paper's contour loop on the points facing one way (side +1: outward, the outer wall; -1:
// inward, a cavity's wall): a first fit to all of them, then refits on the inliers until their number
// stops growing. Returns the fit with the most inliers.
struct ContourFit {
  Contour contour;
  std::vector<int> inliers;
};
std::optional<ContourFit> FitContourLoop(const HalfPlane& hp, int side, const RotationalFitOptions& o) {
  std::vector<int> facing;
  for (std::size_t i = 0; i < hp.h.size(); ++i)
    if (side * hp.radial_cos[i] > kRadialCos) facing.push_back(static_cast<int>(i));
  auto contour = FitContourTo(hp, facing, o.profile_degree);
  if (!contour) return std::nullopt;
  std::optional<ContourFit> best;
  for (int round = 0; round < o.max_refits; ++round) {
    ContourFit f{*contour, {}};
    for (int i : facing) {
      const auto k = static_cast<std::size_t>(i);
      if (ContourDistance(f.contour, hp.h[k], hp.r[k]) < o.inlier_threshold_m) f.inliers.push_back(i);
    }
    if (best && f.inliers.size() <= best->inliers.size()) break;
    best = std::move(f);
    contour = FitContourTo(hp, best->inliers, o.profile_degree);
    if (!contour) break;
  }
  return best;
}
// Both walls about one axis; the inner one only when it lies inside the outer one.
struct Walls {
  std::optional<ContourFit> outer, inner;
  std::size_t inliers() const { return (outer ? outer->inliers.size() : 0) + (inner ? inner->inliers.size() : 0); }
};
Walls FitWalls(const HalfPlane& hp, const RotationalFitOptions& o) {
  Walls w{FitContourLoop(hp, +1, o), FitContourLoop(hp, -1, o)};
  if (w.outer && w.inner) {
    const Contour &out = w.outer->contour, &in = w.inner->contour;
    const double h = std::clamp(in.h_mid, out.h_lo, out.h_hi);
    if (in.Radius(h) >= out.Radius(h)) w.inner.reset();
  }
  return w;
}

// The lines of the points the paper prefers for rotational models (Sec. III-B: for them, points with
// very high estimated minimal radius "are avoided along with points having a very small radius"):
// with the RSD, those whose minimal radius is neither capped (planes: the support's edge, a flat
// top) nor below kMinSampleRadiusM (noise, handles, stems: the paper's footnote 1). All lines without
// the RSD, or when fewer than `min_lines` would remain.
std::vector<Eigen::Index> PreferredLines(const OrientedPoints& lines, std::size_t min_lines) {
  std::vector<Eigen::Index> all(lines.size()), preferred;
  std::iota(all.begin(), all.end(), Eigen::Index{0});
  if (!lines.has_rsd()) return all;
  for (Eigen::Index i : all) {
    const double r = lines.r_min[i];
    if (r >= kMinSampleRadiusM && r < lines.r_cap_m) preferred.push_back(i);
  }
  return preferred.size() >= min_lines ? preferred : all;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) / kDeg;
}
}  // namespace

Status RotationalFitOptions::Validate() const {
  if (inlier_threshold_m <= 0) return Status::Fail("RotationalFitOptions: inlier_threshold_m must be positive");
  if (samples < 1 || sample_lines < 8 || axis_iterations < 1 || max_refits < 1 || score_points < 100)
    return Status::Fail("RotationalFitOptions: need samples >= 1, sample_lines >= 8, axis_iterations >= 1, max_refits >= 1, "
                        "score_points >= 100");
  if (profile_degree < 0 || profile_degree > 8 || profile_samples < 2)
    return Status::Fail("RotationalFitOptions: need profile_degree in [0, 8] and profile_samples >= 2");
  if (!(min_radius_m > 0 && max_radius_m > min_radius_m))
    return Status::Fail("RotationalFitOptions: need 0 < min_radius_m < max_radius_m");
  if (axis_prior && !(axis_prior->norm() > 0.5)) return Status::Fail("RotationalFitOptions: axis_prior must be non-zero");
  return Status::Ok();
}

double Contour::Radius(double h) const {
  auto poly = [&](double hh) {
    const double t = (hh - h_mid) / h_half;
    double r = 0.0;
    for (Eigen::Index k = c.size() - 1; k >= 0; --k) r = r * t + c[k];
    return r;
  };
  if (h < h_lo) {  // along the chord over the lowest quarter: an end tangent of the polynomial is noisy
    const double dh = 0.25 * (h_hi - h_lo);
    return poly(h_lo) + (dh > 0 ? (poly(h_lo + dh) - poly(h_lo)) / dh : 0.0) * (h - h_lo);
  }
  return poly(std::min(h, h_hi));
}
double Contour::Slope(double h) const {
  if (h > h_hi) return 0.0;
  const double t = (std::max(h, h_lo) - h_mid) / h_half;
  double d = 0.0;
  for (Eigen::Index k = c.size() - 1; k >= 1; --k) d = d * t + static_cast<double>(k) * c[k];
  return d / h_half;
}

// r'' by central differences of the slope over kCurvatureStepM (assumed: a tenth of the lowest
// lathes' height, the scenes' 5 cm bowls; the contour is a polynomial of degree <= 5, smooth at that step).
constexpr double kCurvatureStepM = 0.005;
double Contour::SmallerPrincipalRadius(double h) const {
  const double s = Slope(h), q = 1 + s * s;
  const double lo = h_lo + kCurvatureStepM, hi = std::max(lo, h_hi - kCurvatureStepM);
  const double hc = std::clamp(h, lo, hi);
  const double s2 = (Slope(hc + kCurvatureStepM) - Slope(hc - kCurvatureStepM)) / (2 * kCurvatureStepM);
  const double parallel = std::abs(Radius(h)) * std::sqrt(q);
  const double meridian = s2 != 0 ? std::pow(q, 1.5) / std::abs(s2) : std::numeric_limits<double>::infinity();
  return std::min(parallel, meridian);
}

Eigen::Vector3d NearestAxisPoint(const OrientedPoints& lines, const Eigen::Vector3d& direction,
                                 const Eigen::Vector3d& near) {
  const Eigen::Vector3d u = direction.normalized();
  const auto [e1, e2] = Basis(u);
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (Eigen::Index i : UsableLines(lines, u)) {
    const Eigen::Vector3d w = u.cross(lines.n.col(i)).normalized();
    // (p - near - s e1 - t e2) . w = 0 in least squares.
    const Eigen::Vector2d g(e1.dot(w), e2.dot(w));
    A += g * g.transpose();
    b += g * (lines.p.col(i) - near).dot(w);
  }
  if (std::abs(A.determinant()) < 1e-12) return near;
  const Eigen::Vector2d st = A.ldlt().solve(b);
  return near + st[0] * e1 + st[1] * e2;
}

Axis FitRevolutionAxis(const OrientedPoints& lines, const Axis& start, int iterations) {
  const Eigen::Vector3d u0 = start.direction.normalized();
  // Plain variables, not a structured binding: lambdas may not capture bindings before C++20 (clang).
  Eigen::Vector3d e1, e2;
  std::tie(e1, e2) = Basis(u0);
  const std::vector<Eigen::Index> use = UsableLines(lines, u0);
  if (use.size() < 4) return start;
  auto apply = [&](const Eigen::Vector4d& x) {
    return Axis{start.point + x[2] * e1 + x[3] * e2, (u0 + x[0] * e1 + x[1] * e2).normalized()};
  };
  // Equation (4): the distance between the axis and the line through p_i along n_i.
  auto residuals = [&](const Eigen::Vector4d& x, Eigen::VectorXd& r) {
    const Axis a = apply(x);
    r.resize(static_cast<Eigen::Index>(use.size()));
    for (std::size_t k = 0; k < use.size(); ++k) {
      const Eigen::Vector3d c = a.direction.cross(lines.n.col(use[k]));
      const double s = c.norm();
      r[static_cast<Eigen::Index>(k)] = s > 1e-9 ? (lines.p.col(use[k]) - a.point).dot(c) / s : 0.0;
    }
  };
  return apply(internal::MinimizeLevenbergMarquardt<4>(residuals, Eigen::Vector4d::Zero(), iterations));
}

RotationalFit FitRotational(const OrientedPoints& op, const RotationalFitOptions& o, core::Rng& rng) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  RotationalFit fit;
  const std::optional<Eigen::Vector3d> prior =
      o.axis_prior ? std::optional<Eigen::Vector3d>(o.axis_prior->normalized()) : std::nullopt;
  // The normal lines that can measure the axis: not on caps (when the axis is roughly known).
  std::vector<Eigen::Index> side;
  for (Eigen::Index i = 0; i < op.n.cols(); ++i)
    if (!prior || std::abs(op.n.col(i).dot(*prior)) < std::cos(o.cap_normal_deg * kDeg)) side.push_back(i);
  if (side.size() < static_cast<std::size_t>(o.sample_lines)) {
    fit.status = Status::Fail("rotational fit: only " + std::to_string(side.size()) + " points off the caps (" +
                              std::to_string(o.sample_lines) + " needed)");
    return fit;
  }
  const OrientedPoints lines = op.Select(side);
  // The first start's direction: the prior, or the direction the normals vary least along (a
  // cylinder's normals are orthogonal to its axis).
  Eigen::Vector3d u0;
  if (prior) {
    u0 = *prior;
  } else {
    const Eigen::Matrix3d scatter = lines.n * lines.n.transpose();
    u0 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  }
  const Eigen::Vector3d centroid = op.p.rowwise().mean();
  // The starts are scored on an even subsample; the final contour on every point.
  std::vector<Eigen::Index> even;
  const Eigen::Index stride = std::max<Eigen::Index>(1, op.p.cols() / o.score_points);
  for (Eigen::Index i = 0; i < op.p.cols(); i += stride) even.push_back(i);
  const OrientedPoints scored = op.Select(even);
  std::optional<Walls> best;
  Axis best_axis;
  // Each start: the axis through the sample's lines, upright (its position in closed form) or free.
  auto solve = [&](const OrientedPoints& sample, const Axis& start) {
    const Axis a{NearestAxisPoint(sample, start.direction, start.point), start.direction};
    return o.upright && prior ? a : FitRevolutionAxis(sample, a, o.axis_iterations);
  };
  auto consider = [&](const Axis& axis) {
    if (prior && AngleDeg(axis.direction, *prior) > o.max_axis_tilt_deg) return;
    Walls w = FitWalls(Project(scored, axis), o);
    if (w.outer && (!best || w.inliers() > best->inliers())) best = std::move(w), best_axis = axis;
  };
  // Several starts (the paper: the optimisation gets stuck in local optima on noisy data): all lines
  // from the first direction, then random samples of lines.
  consider(solve(lines, {centroid, u0}));
  // With the RSD, one more start: all the lines of the points the paper prefers for rotational models
  // (PreferredLines). The random samples stay uniform: drawn from the preferred lines instead, the
  // fit measured better on average but not everywhere (README, "The RSD in the fits").
  const std::vector<Eigen::Index> preferred = PreferredLines(lines, static_cast<std::size_t>(o.sample_lines));
  if (preferred.size() < lines.size()) consider(solve(lines.Select(preferred), {centroid, u0}));
  for (int s = 0; s < o.samples; ++s) {
    std::vector<Eigen::Index> pick(static_cast<std::size_t>(o.sample_lines));
    for (auto& k : pick) k = static_cast<Eigen::Index>(rng.UniformInt(static_cast<std::uint64_t>(lines.size())));
    const OrientedPoints sample = lines.Select(pick);
    consider(solve(sample, {centroid, u0}));
  }
  if (!best) {
    fit.status = Status::Fail("rotational fit: no axis within " + std::to_string(o.max_axis_tilt_deg) +
                              " deg of the prior with a contour");
    return fit;
  }
  // Refine the axis on the normal lines of the best contour's inliers; kept if the contour then has
  // more inliers.
  {
    std::vector<Eigen::Index> in(best->outer->inliers.begin(), best->outer->inliers.end());
    if (best->inner) in.insert(in.end(), best->inner->inliers.begin(), best->inner->inliers.end());
    consider(solve(scored.Select(in), best_axis));
  }
  Axis axis = best_axis;
  if (prior && axis.direction.dot(*prior) < 0) axis.direction = -axis.direction;
  const HalfPlane hp = Project(op, axis);
  const Walls walls = FitWalls(hp, o);
  if (!walls.outer) {
    fit.status = Status::Fail("rotational fit: no contour");
    return fit;
  }
  fit.base = axis.point;
  fit.axis = axis.direction;
  fit.contour = walls.outer->contour;
  fit.inliers = walls.outer->inliers;
  if (walls.inner) {
    fit.inner_contour = walls.inner->contour;
    fit.inner = walls.inner->inliers;
  }
  double ss = 0;
  auto add = [&](const Contour& c, const std::vector<int>& idx) {
    for (int i : idx) {
      const auto k = static_cast<std::size_t>(i);
      const double d = ContourDistance(c, hp.h[k], hp.r[k]);
      ss += d * d;
    }
  };
  add(fit.contour, fit.inliers);
  if (fit.inner_contour) add(*fit.inner_contour, fit.inner);
  fit.rms_m = std::sqrt(ss / static_cast<double>(std::max<std::size_t>(1, fit.inliers.size() + fit.inner.size())));
  const double r_lo = fit.contour.Radius(fit.contour.h_lo), r_hi = fit.contour.Radius(fit.contour.h_hi),
               r_mid = fit.contour.Radius(fit.contour.h_mid);
  const double r_max = std::max({r_lo, r_hi, r_mid});
  // A closed top may narrow to the axis (a dome, a lid's knob): only the widest radius must reach the minimum.
  if (r_max < o.min_radius_m || r_max > o.max_radius_m)
    fit.status = Status::Fail("rotational fit: the contour's widest radius is out of [" + std::to_string(o.min_radius_m) + ", " +
                              std::to_string(o.max_radius_m) + "] m");
  return fit;
}

double DistanceToRotational(const core::Rotational& shape, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - shape.base;
  const double h = d.dot(shape.axis);
  const Eigen::Vector2d q((d - h * shape.axis).norm(), h);
  std::vector<Eigen::Vector2d> loop;
  const auto& pr = shape.profile;
  if (pr.empty()) return std::numeric_limits<double>::infinity();
  if (pr.front().x() > 0) loop.emplace_back(0.0, pr.front().y());
  loop.insert(loop.end(), pr.begin(), pr.end());
  if (pr.back().x() > 0) loop.emplace_back(0.0, pr.back().y());
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < loop.size(); ++i) {
    const Eigen::Vector2d a = loop[i], e = loop[i + 1] - a;
    const double t = e.squaredNorm() > 0 ? std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (q - a - t * e).norm());
  }
  return best;
}

}  // namespace s2g::modeling
