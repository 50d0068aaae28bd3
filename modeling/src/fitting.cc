#include "s2g/modeling/fitting.h"

#include "robust_stats.h"
#include "rsd_weights.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace s2g::modeling {
using core::Status;

namespace {
using internal::MadSigma;
using internal::Median;
using internal::RobustExtreme;
constexpr double kDeg = M_PI / 180.0;
// The cylinder refinement's Levenberg-Marquardt, with internal::MinimizeLevenbergMarquardt's
// (least_squares.h) settings: the first damping, damping increases before giving up, the smallest
// damping, the relative cost gain below which it stops.
constexpr double kInitialDamping = 1e-3;
constexpr int kMaxDampingIncreases = 10;
constexpr double kMinDamping = 1e-9;
constexpr double kRelativeCostGain = 1e-14;

// Least-squares plane through the given columns (PCA): the normal is the smallest eigenvector.
core::Plane PcaPlane(const Eigen::Matrix3Xd& pts, const std::vector<int>& idx) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += pts.col(i);
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) cov += (pts.col(i) - mean) * (pts.col(i) - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  return {n, -n.dot(mean)};
}

double Rms(const std::vector<double>& residuals) {
  if (residuals.empty()) return 0.0;
  double s = 0;
  for (double r : residuals) s += r * r;
  return std::sqrt(s / static_cast<double>(residuals.size()));
}

double RadialDistance(const core::Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - c.center;
  return (d - d.dot(c.axis) * c.axis).norm();
}
}  // namespace

Status PlaneFitOptions::Validate() const {
  if (inlier_threshold_m <= 0) return Status::Fail("PlaneFitOptions: inlier_threshold_m must be positive");
  if (max_iterations <= 0) return Status::Fail("PlaneFitOptions: max_iterations must be positive");
  if (!(normal_threshold_deg > 0 && normal_threshold_deg <= 90))
    return Status::Fail("PlaneFitOptions: normal_threshold_deg must be in (0, 90]");
  return Status::Ok();
}
Status CylinderFitOptions::Validate() const {
  if (inlier_threshold_m <= 0) return Status::Fail("CylinderFitOptions: inlier_threshold_m must be positive");
  if (max_iterations <= 0) return Status::Fail("CylinderFitOptions: max_iterations must be positive");
  if (!(confidence > 0 && confidence < 1) || min_iterations < 1)
    return Status::Fail("CylinderFitOptions: need confidence in (0, 1) and min_iterations >= 1");
  if (!(min_radius_m > 0 && max_radius_m > min_radius_m)) return Status::Fail("CylinderFitOptions: need 0 < min_radius < max_radius");
  return Status::Ok();
}
Status BoxFitOptions::Validate() const {
  if (inlier_threshold_m <= 0) return Status::Fail("BoxFitOptions: inlier_threshold_m must be positive");
  if (max_iterations <= 0) return Status::Fail("BoxFitOptions: max_iterations must be positive");
  return Status::Ok();
}

// ------------------------------------------------------------------------------------------ plane
namespace {
// A plane's inlier test of the options: within the threshold, and with its normal (if given) within
// normal_threshold_deg of the plane's (a NaN normal never is).
struct PlaneInlier {
  const Eigen::Matrix3Xd& pts;
  const PlaneFitOptions& o;
  double cos_normal;
  PlaneInlier(const Eigen::Matrix3Xd& points, const PlaneFitOptions& options)
      : pts(points), o(options), cos_normal(std::cos(options.normal_threshold_deg * kDeg)) {
    if (o.normals && o.normals->cols() != pts.cols()) throw core::Error("plane fit: normals must be 3 x the points' count");
  }
  bool operator()(const core::Plane& pl, Eigen::Index i) const {
    return std::abs(pl.SignedDistance(pts.col(i))) < o.inlier_threshold_m &&
           (!o.normals || std::abs(o.normals->col(i).dot(pl.normal)) >= cos_normal);
  }
};
}  // namespace

PlaneFit FitPlane(const Eigen::Matrix3Xd& pts, const PlaneFitOptions& o, core::Rng& rng) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  PlaneFit fit;
  const auto n = static_cast<std::uint64_t>(pts.cols());
  if (n < 3) {
    fit.status = Status::Fail("plane fit: fewer than 3 points");
    return fit;
  }
  const double cos_max = std::cos(o.max_angle_deg * kDeg);
  const PlaneInlier inlier(pts, o);
  auto count = [&](const core::Plane& pl) {
    int c = 0;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) c += inlier(pl, i);
    return c;
  };
  int best = -1;
  core::Plane best_plane;
  for (int it = 0; it < o.max_iterations; ++it) {
    const auto a = static_cast<Eigen::Index>(rng.UniformInt(n)), b = static_cast<Eigen::Index>(rng.UniformInt(n)),
               c = static_cast<Eigen::Index>(rng.UniformInt(n));
    Eigen::Vector3d nrm = (pts.col(b) - pts.col(a)).cross(pts.col(c) - pts.col(a));
    if (nrm.norm() < 1e-12) continue;
    nrm.normalize();
    if (o.normal_prior && std::abs(nrm.dot(o.normal_prior->normalized())) < cos_max) continue;
    const core::Plane pl{nrm, -nrm.dot(pts.col(a))};
    const int k = count(pl);
    if (k > best) {
      best = k;
      best_plane = pl;
    }
  }
  if (best < 3) {
    fit.status = Status::Fail("plane fit: no plane" + std::string(o.normal_prior ? " with the required orientation" : "") + " found");
    return fit;
  }
  return RefinePlane(pts, best_plane, o);
}

PlaneFit RefinePlane(const Eigen::Matrix3Xd& pts, const core::Plane& start, const PlaneFitOptions& o) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  const PlaneInlier inlier(pts, o);
  PlaneFit fit;
  core::Plane pl = start;
  for (int round = 0; round < 2; ++round) {
    fit.inliers.clear();
    for (Eigen::Index i = 0; i < pts.cols(); ++i)
      if (inlier(pl, i)) fit.inliers.push_back(static_cast<int>(i));
    if (fit.inliers.size() < 3) {
      fit.status = Status::Fail("plane fit: fewer than 3 inliers");
      return fit;
    }
    pl = PcaPlane(pts, fit.inliers);
  }
  if (o.normal_prior && pl.normal.dot(*o.normal_prior) < 0) pl = {-pl.normal, -pl.d};
  fit.plane = pl;
  std::vector<double> res;
  for (int i : fit.inliers) res.push_back(pl.SignedDistance(pts.col(i)));
  fit.rms_m = Rms(res);
  return fit;
}

// --------------------------------------------------------------------------------------- cylinder
core::Cylinder RefineCylinder(const Eigen::Matrix3Xd& pts, const core::Cylinder& init, int iterations) {
  // Levenberg-Marquardt on r_i = dist(p_i, axis) - radius with the Jacobian in closed form, in
  // parameters around the current estimate: axis tilt (2), axis shift (2), radius (1). With w_i the
  // radial vector of p_i - center, w^_i its direction and h_i its height along the axis, a tilt t
  // (orthogonal to the axis) changes r_i by -h_i (w^_i . t), a shift s by -(w^_i . s), the radius by -1.
  using Vec = Eigen::Matrix<double, 5, 1>;
  using Mat = Eigen::Matrix<double, 5, 5>;
  struct Linear {
    double cost = 0.0;  // sum of r_i^2
    Mat JtJ = Mat::Zero();
    Vec Jtr = Vec::Zero();
  };
  auto linearize = [&](const core::Cylinder& c, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    Linear l;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      const Eigen::Vector3d d = pts.col(i) - c.center;
      const double h = d.dot(c.axis);
      const Eigen::Vector3d w = d - h * c.axis;
      const double rho = w.norm(), r = rho - c.radius;
      // On the axis the direction is undefined: the point then constrains the radius alone.
      const double wu = rho > 0 ? w.dot(u) / rho : 0.0, wv = rho > 0 ? w.dot(v) / rho : 0.0;
      Vec J;
      J << -h * wu, -h * wv, -wu, -wv, -1.0;
      l.cost += r * r;
      l.JtJ.noalias() += J * J.transpose();
      l.Jtr += r * J;
    }
    return l;
  };
  auto frame = [](const core::Cylinder& c) {
    const Eigen::Vector3d u = core::AnyOrthogonal(c.axis);
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>(u, c.axis.cross(u));
  };
  core::Cylinder c = init;
  c.axis.normalize();
  auto [u, v] = frame(c);
  Linear at = linearize(c, u, v);
  double lambda = kInitialDamping;
  for (int it = 0; it < iterations; ++it) {
    bool improved = false;
    for (int tries = 0; tries < kMaxDampingIncreases && !improved; ++tries) {
      Mat A = at.JtJ;
      A.diagonal() *= 1.0 + lambda;
      const Vec x = A.ldlt().solve(-at.Jtr);
      core::Cylinder cand = c;
      cand.axis = (c.axis + x[0] * u + x[1] * v).normalized();
      cand.center = c.center + x[2] * u + x[3] * v;
      cand.radius = c.radius + x[4];
      const auto [cu, cv] = frame(cand);
      Linear next = linearize(cand, cu, cv);
      if (next.cost < at.cost) {
        const double old = at.cost;
        c = cand, u = cu, v = cv, at = next;
        lambda = std::max(kMinDamping, lambda / 10);
        improved = true;
        if (old - at.cost < kRelativeCostGain * std::max(1.0, old)) return c;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return c;
}

CylinderFit FitCylinder(const OrientedPoints& pts, const CylinderFitOptions& o, core::Rng& rng) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  CylinderFit fit;
  const auto n = static_cast<std::uint64_t>(pts.size());
  if (n < 10) {
    fit.status = Status::Fail("cylinder fit: fewer than 10 points");
    return fit;
  }
  const double cos_n = std::cos(o.normal_threshold_deg * kDeg);
  // The inliers of c (into *out if given); or, with `to_beat`, their count if it exceeds to_beat,
  // else any count not above it (the count stops once the points left cannot make it exceed).
  auto inliers_of = [&](const core::Cylinder& c, std::vector<int>* out, int to_beat = -1) {
    int k = 0;
    Eigen::Index misses_allowed = to_beat < 0 ? pts.p.cols() : pts.p.cols() - to_beat;
    for (Eigen::Index i = 0; i < pts.p.cols(); ++i) {
      if (misses_allowed <= 0) break;
      --misses_allowed;  // taken back for an inlier
      const Eigen::Vector3d d = pts.p.col(i) - c.center;
      const Eigen::Vector3d radial = d - d.dot(c.axis) * c.axis;
      const double rd = radial.norm();
      if (std::abs(rd - c.radius) >= o.inlier_threshold_m || rd < 1e-12) continue;
      if (std::abs(pts.n.col(i).dot(radial / rd)) < cos_n) continue;
      ++k, ++misses_allowed;
      if (out) out->push_back(static_cast<int>(i));
    }
    return k;
  };
  int best = -1;
  double needed = o.max_iterations;
  core::Cylinder best_c;
  for (int it = 0; it < o.max_iterations; ++it) {
    const auto i = static_cast<Eigen::Index>(rng.UniformInt(n)), j = static_cast<Eigen::Index>(rng.UniformInt(n));
    if (i == j) continue;
    const Eigen::Vector3d pi = pts.p.col(i), pj = pts.p.col(j), ni = pts.n.col(i), nj = pts.n.col(j);
    core::Cylinder c;
    if (o.axis_prior) {
      c.axis = o.axis_prior->normalized();
      // Intersect the normal lines in the plane orthogonal to the axis.
      auto flat = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(x - x.dot(c.axis) * c.axis); };
      const Eigen::Vector3d fi = flat(ni), fj = flat(nj);
      if (fi.norm() < 0.5 || fj.norm() < 0.5) continue;  // normal far from orthogonal to the axis
      const Eigen::Vector3d di = fi.normalized(), dj = fj.normalized();
      // Solve flat(pi) + s di = flat(pj) + t dj in least squares.
      Eigen::Matrix<double, 3, 2> A;
      A << di, -dj;
      const Eigen::Vector2d st = A.colPivHouseholderQr().solve(flat(pj) - flat(pi));
      if (std::abs(di.dot(dj)) > 0.995) continue;  // nearly parallel normals: ill-conditioned
      c.center = pi + st[0] * di;
      c.radius = 0.5 * (RadialDistance(c, pi) + RadialDistance(c, pj));
    } else {
      const Eigen::Vector3d a = ni.cross(nj);
      if (a.norm() < 0.05) continue;
      c.axis = a.normalized();
      // Closest points of the two normal lines pi + s ni and pj + t nj lie on the axis.
      const Eigen::Vector3d w = pi - pj;
      const double b = ni.dot(nj), d = ni.dot(w), e = nj.dot(w), den = 1 - b * b;
      const double s = (b * e - d) / den, t = (e - b * d) / den;
      c.center = 0.5 * ((pi + s * ni) + (pj + t * nj));
      c.radius = 0.5 * (RadialDistance(c, pi) + RadialDistance(c, pj));
    }
    if (c.radius < o.min_radius_m || c.radius > o.max_radius_m) continue;
    const int k = inliers_of(c, nullptr, best);
    if (k > best) {
      best = k;
      best_c = c;
      const double w = static_cast<double>(best) / static_cast<double>(n);
      needed = w >= 1.0 ? 0.0 : std::log(1.0 - o.confidence) / std::log(1.0 - w * w);
    }
    if (it + 1 >= o.min_iterations && it + 1 >= needed) break;
  }
  if (best < 10) {
    fit.status = Status::Fail("cylinder fit: no cylinder with at least 10 inliers");
    return fit;
  }
  core::Cylinder c = best_c;
  for (int round = 0; round < 2; ++round) {
    fit.inliers.clear();
    inliers_of(c, &fit.inliers);
    if (fit.inliers.size() < 10) break;
    Eigen::Matrix3Xd sel(3, static_cast<Eigen::Index>(fit.inliers.size()));
    for (std::size_t k = 0; k < fit.inliers.size(); ++k) sel.col(static_cast<Eigen::Index>(k)) = pts.p.col(fit.inliers[k]);
    c = RefineCylinder(sel, c, o.refine_iterations);
  }
  fit.inliers.clear();
  inliers_of(c, &fit.inliers);
  if (o.axis_prior && c.axis.dot(*o.axis_prior) < 0) c.axis = -c.axis;
  // Height and centre from the inliers' extent along the axis.
  std::vector<double> t, res;
  for (int i : fit.inliers) {
    t.push_back((pts.p.col(i) - c.center).dot(c.axis));
    res.push_back(RadialDistance(c, pts.p.col(i)) - c.radius);
  }
  const double lo = RobustExtreme(t, false), hi = RobustExtreme(t, true);
  c.center += 0.5 * (lo + hi) * c.axis;
  c.height = hi - lo;
  fit.cylinder = c;
  fit.rms_m = Rms(res);
  if (c.radius < o.min_radius_m || c.radius > o.max_radius_m)
    fit.status = Status::Fail("cylinder fit: refined radius " + std::to_string(c.radius) + " m out of range");
  return fit;
}

OrientedPoints OrientedPoints::Append(const OrientedPoints& other) const {
  OrientedPoints out;
  out.p.resize(3, p.cols() + other.p.cols());
  out.n.resize(3, n.cols() + other.n.cols());
  out.p << p, other.p;
  out.n << n, other.n;
  if (has_rsd() && other.has_rsd() && r_cap_m == other.r_cap_m) {
    out.r_min.resize(r_min.size() + other.r_min.size());
    out.r_min << r_min, other.r_min;
    out.r_cap_m = r_cap_m;
  }
  return out;
}

// -------------------------------------------------------------------------------------------- box
std::optional<double> PlanarFacePosition(std::vector<double> coords, std::size_t min_points, double max_spread_m) {
  if (coords.size() < std::max<std::size_t>(min_points, 1)) return std::nullopt;
  const double med = Median(coords);
  std::vector<double> dev;
  dev.reserve(coords.size());
  for (double c : coords) dev.push_back(std::abs(c - med));
  if (MadSigma(std::move(dev)) > max_spread_m) return std::nullopt;
  return med;
}

double DistanceToBox(const core::Box& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = b.rotation.transpose() * (p - b.center);
  const Eigen::Vector3d d = q.cwiseAbs() - 0.5 * b.size;
  const double outside = d.cwiseMax(0.0).norm(), inside = std::min(d.maxCoeff(), 0.0);
  return std::abs(outside + inside);
}

double DistanceToCylinder(const core::Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d v = p - c.center;
  const double h = v.dot(c.axis), r = (v - h * c.axis).norm();
  const Eigen::Vector2d d(r - c.radius, std::abs(h) - 0.5 * c.height);
  return std::abs(std::min(d.maxCoeff(), 0.0) + d.cwiseMax(0.0).norm());
}

BoxFit FitBoxOnPlane(const OrientedPoints& pts, const core::Plane& support, const BoxFitOptions& o, core::Rng& rng) {
  if (Status s = o.Validate(); !s) throw core::Error(s.message());
  BoxFit fit;
  const Eigen::Vector3d up = support.normal.normalized();
  const Eigen::Vector3d ref = core::AnyOrthogonal(up), ref2 = up.cross(ref);
  const double sin_side = std::sin(o.normal_threshold_deg * kDeg), cos_par = std::cos(o.normal_threshold_deg * kDeg);
  // Side points: normals orthogonal to the support normal. Their yaw angle in [0, 2pi), and their
  // weight: with the RSD, the share of the plane cap their minimal radius reaches (the paper, Sec.
  // IV-C: "using the preferential sampling described before" -- points of high minimal radius -- and
  // inliers "weighted by the size of their minimal radius to lower the effect of false positives");
  // without it, 1.
  const bool rsd = pts.has_rsd();
  std::vector<int> side;
  std::vector<double> yaw, weight;
  for (Eigen::Index i = 0; i < pts.p.cols(); ++i) {
    const Eigen::Vector3d nn = pts.n.col(i);
    if (std::abs(nn.dot(up)) > sin_side) continue;
    side.push_back(static_cast<int>(i));
    yaw.push_back(std::atan2(nn.dot(ref2), nn.dot(ref)));
    weight.push_back(rsd ? internal::CapShare(pts.r_min[i], pts.r_cap_m) : 1.0);
  }
  if (side.size() < static_cast<std::size_t>(o.min_face_points)) {
    fit.status = Status::Fail("box fit: only " + std::to_string(side.size()) + " points on vertical faces");
    return fit;
  }
  // Sample consensus on the yaw modulo 90 degrees: a side normal is parallel or perpendicular to a box axis.
  const double tol = o.normal_threshold_deg * kDeg;
  auto mod90 = [](double a) {
    double m = std::fmod(a, M_PI / 2);
    if (m < 0) m += M_PI / 2;
    return m;
  };
  auto ang_diff = [&](double a, double b) {
    const double d = std::abs(mod90(a) - mod90(b));
    return std::min(d, M_PI / 2 - d);
  };
  const internal::WeightedPick pick(weight);
  double best = -1;
  double best_yaw = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    const double y = yaw[rsd ? pick.Pick(rng) : rng.UniformInt(yaw.size())];
    double k = 0;
    for (std::size_t j = 0; j < yaw.size(); ++j)
      if (ang_diff(yaw[j], y) < tol) k += weight[j];
    if (k > best) {
      best = k;
      best_yaw = y;
    }
  }
  // Refine: circular mean of 4 * yaw over the inliers, with their weights.
  double cs = 0, sn = 0;
  for (std::size_t j = 0; j < yaw.size(); ++j)
    if (ang_diff(yaw[j], best_yaw) < tol) {
      cs += weight[j] * std::cos(4 * yaw[j]);
      sn += weight[j] * std::sin(4 * yaw[j]);
    }
  const double theta = std::atan2(sn, cs) / 4;
  Eigen::Matrix3d R;
  R.col(0) = std::cos(theta) * ref + std::sin(theta) * ref2;
  R.col(2) = up;
  R.col(1) = up.cross(R.col(0));
  // Coordinates in the box frame: origin on the support plane below the cluster's centroid.
  Eigen::Vector3d centroid = pts.p.rowwise().mean();
  const Eigen::Vector3d origin = centroid - support.SignedDistance(centroid) * up;
  std::vector<double> all[3], pos_face[3], neg_face[3];
  for (Eigen::Index i = 0; i < pts.p.cols(); ++i) {
    const Eigen::Vector3d q = R.transpose() * (pts.p.col(i) - origin);
    const Eigen::Vector3d m = R.transpose() * pts.n.col(i);
    for (int k = 0; k < 3; ++k) {
      all[k].push_back(q[k]);
      if (m[k] > cos_par) pos_face[k].push_back(q[k]);
      if (m[k] < -cos_par) neg_face[k].push_back(q[k]);
    }
  }
  const auto min_face = static_cast<std::size_t>(o.min_face_points);
  Eigen::Vector3d lo, hi;
  // An unseen face lies at the extreme of the other faces' points (e.g. the back edge of the top face).
  for (int k = 0; k < 3; ++k) {
    hi[k] = PlanarFacePosition(pos_face[k], min_face, o.inlier_threshold_m).value_or(RobustExtreme(all[k], true));
    lo[k] = PlanarFacePosition(neg_face[k], min_face, o.inlier_threshold_m).value_or(RobustExtreme(all[k], false));
  }
  lo[2] = 0.0;  // standing on the support
  if ((hi - lo).minCoeff() <= 0) {
    fit.status = Status::Fail("box fit: degenerate extent");
    return fit;
  }
  fit.box.rotation = R;
  fit.box.size = hi - lo;
  fit.box.center = origin + R * (0.5 * (lo + hi));
  std::vector<double> res;
  for (Eigen::Index i = 0; i < pts.p.cols(); ++i) {
    const double d = DistanceToBox(fit.box, pts.p.col(i));
    if (d < o.inlier_threshold_m) {
      fit.inliers.push_back(static_cast<int>(i));
      res.push_back(d);
    }
  }
  fit.rms_m = Rms(res);
  return fit;
}

}  // namespace s2g::modeling
