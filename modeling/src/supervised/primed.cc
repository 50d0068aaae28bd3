#include "primed.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "../robust_stats.h"

namespace s2g::modeling::internal {

namespace {
/// Within 30 degrees of the world z, "horizontal x'" is ill-defined and x' follows the hint instead
/// (assumed; the same bound as the z = f(x, y) form's below).
const double kVerticalCos = std::cos(M_PI / 6);
/// The z = f(x, y) form is used for planes within this angle of horizontal: its residual is along z,
/// which for steeper planes grows as 1 / cos(tilt) and is undefined for vertical ones (assumed: 30°).
const double kMinNormalZ = std::cos(M_PI / 6);
}  // namespace

Primed Primed::Along(const Eigen::Vector3d& z_in, const Eigen::Vector3d& origin, const Eigen::Vector3d& fallback_x) {
  const Eigen::Vector3d z = z_in.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
  if (std::abs(z.z()) > kVerticalCos || x.norm() < 1e-9) {
    x = fallback_x - fallback_x.dot(z) * z;
    if (x.norm() < 1e-9) x = core::AnyOrthogonal(z);
  }
  x.normalize();
  Primed f;
  f.R.row(0) = x.transpose();
  f.R.row(1) = z.cross(x).transpose();
  f.R.row(2) = z.transpose();
  f.origin = origin;
  return f;
}

int NearestColumn(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& p) {
  Eigen::Index best = 0;
  (data.colwise() - p).colwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

std::vector<int> NearestColumns(const Eigen::Matrix3Xd& data, const Eigen::Vector3d& p, int k) {
  const Eigen::VectorXd d2 = (data.colwise() - p).colwise().squaredNorm().transpose();
  std::vector<int> idx(static_cast<std::size_t>(data.cols()));
  std::iota(idx.begin(), idx.end(), 0);
  const auto kk = static_cast<std::size_t>(std::clamp<Eigen::Index>(k, 0, data.cols()));
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(kk), idx.end(),
                    [&](int a, int b) { return d2[a] < d2[b] || (d2[a] == d2[b] && a < b); });
  idx.resize(kk);
  return idx;
}

std::optional<core::Plane> LeastSquaresPlane(const Eigen::Matrix3Xd& pts, const Eigen::Vector3d& toward) {
  if (pts.cols() < 3) return std::nullopt;
  const Eigen::Vector3d mean = pts.rowwise().mean();
  const Eigen::Matrix3Xd c = pts.colwise() - mean;
  const Eigen::Matrix3d cov = c * c.transpose() / static_cast<double>(pts.cols());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (!(es.eigenvalues()[1] > 1e-12 * std::max(1.0, es.eigenvalues()[2]))) return std::nullopt;
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (std::abs(n.z()) >= kMinNormalZ) {
    // X = (F^T F)^-1 F^T G with F = [x y 1], G = z, X = [-a -b d]: the plane a x + b y + z = d.
    Eigen::MatrixX3d F(pts.cols(), 3);
    F.col(0) = pts.row(0).transpose();
    F.col(1) = pts.row(1).transpose();
    F.col(2).setOnes();
    const Eigen::Vector3d X = (F.transpose() * F).lu().solve(F.transpose() * pts.row(2).transpose());
    n = Eigen::Vector3d(-X[0], -X[1], 1.0);
  }
  n.normalize();
  if (n.dot(toward) < 0) n = -n;
  return core::Plane{n, -n.dot(mean)};
}

double LocalNoiseSigma(const Eigen::Matrix3Xd& data, const std::vector<int>& pts, int k) {
  const Eigen::Matrix3Xd P = [&] {
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = data.col(pts[i]);
    return m;
  }();
  if (P.cols() < k || k < 4) return 0.0;
  std::vector<double> sigmas;
  for (Eigen::Index i = 0; i < P.cols(); ++i) {
    const std::vector<int> nn = NearestColumns(P, P.col(i), k);
    Eigen::Matrix3Xd Q(3, k);
    for (int j = 0; j < k; ++j) Q.col(j) = P.col(nn[static_cast<std::size_t>(j)]);
    const Eigen::Matrix3Xd c = Q.colwise() - Q.rowwise().mean();
    const double l0 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c * c.transpose() / k).eigenvalues()[0];
    sigmas.push_back(std::sqrt(std::max(0.0, l0) * k / (k - 3)));
  }
  return Median(std::move(sigmas));
}

double Rms(const std::vector<double>& v) {
  double ss = 0;
  for (double x : v) ss += x * x;
  return v.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(v.size()));
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

double RmsAboutMean(const std::vector<double>& v) {
  const double mean = Mean(v);
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return v.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(v.size()));
}

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(3);
  s << m * 1e3 << " mm";
  return s.str();
}

std::string Deg(double deg) {
  std::ostringstream s;
  s.precision(3);
  s << deg << " degrees";
  return s.str();
}

double RadialResidual(const core::Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - c.center;
  return (w - w.dot(c.axis) * c.axis).norm() - c.radius;
}

core::Status NeighboursOnSurface(const std::string& what, const std::vector<double>& found, const std::vector<double>& own,
                                 double sigma, std::size_t inside, const SupervisedOptions& o) {
  const double mean = Mean(found), rms_found = RmsAboutMean(found), rms_own = std::max(kMinSigmaM, Rms(own));
  const double fraction = found.empty() ? 0.0 : static_cast<double>(inside) / static_cast<double>(found.size());
  if (fraction >= o.min_neighbour_inlier_fraction && std::abs(mean) <= o.max_neighbour_offset_sigmas * sigma &&
      rms_found <= o.max_neighbour_residual_ratio * rms_own)
    return core::Status::Ok();
  std::ostringstream m;
  m << what << ": of the seed's " << found.size() << " nearest points " << inside << " are on the " << what << " found; they lie "
    << Mm(std::abs(mean)) << " off it on average (its points' sigma " << Mm(sigma) << "), and " << Mm(rms_found)
    << " RMS about that against " << Mm(rms_own) << " from their own fit: they are not all on one " << what
    << ", which the one-seed method needs (choose a seed away from edges)";
  return core::Status::Fail(m.str());
}

std::size_t CountIn(const std::vector<int>& columns, const std::vector<int>& sorted_inliers) {
  std::size_t n = 0;
  for (int c : columns) n += std::binary_search(sorted_inliers.begin(), sorted_inliers.end(), c);
  return n;
}

double RobustSigma(std::vector<double> r) {
  for (double& v : r) v = std::abs(v);
  return MadSigma(std::move(r));
}

}  // namespace s2g::modeling::internal
