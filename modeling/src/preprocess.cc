#include "s2g/modeling/preprocess.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "nearest.h"

namespace s2g::modeling {

std::vector<bool> JumpEdgePoints(const core::PointCloud& scan, double max_angle_deg, double min_jump_share) {
  if (!scan.organized()) return {};
  const int w = scan.width, h = scan.height;
  std::vector<bool> veil(scan.size(), false);
  const double cos_max = std::cos(max_angle_deg * M_PI / 180);
  const Eigen::Vector3d eye = scan.X_WS.translation();
  double min_jump = 0;  // at the current pixel's range
  // Lines through a pixel: each neighbour's (row, column) offset, its opposite is the negation.
  constexpr std::array<std::array<int, 2>, 4> kLines{{{0, 1}, {1, 0}, {1, 1}, {1, -1}}};
  // -1: no return, 1: along the ray, 0: beside the point on a surface, or off the image (a line
  // through a border pixel is not judged).
  auto along = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& ray, int r, int c) {
    if (r < 0 || r >= h || c < 0 || c >= w) return 0;
    const auto i = static_cast<std::size_t>(r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c);
    if (!scan.valid(i)) return -1;
    const Eigen::Vector3d s = scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>() - p;
    const double len = s.norm();
    return len > min_jump && std::abs(s.dot(ray)) > cos_max * len ? 1 : 0;
  };
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const auto i = static_cast<std::size_t>(r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c);
      if (!scan.valid(i)) continue;
      const Eigen::Vector3d p = scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
      const Eigen::Vector3d ray = (p - eye).normalized();
      min_jump = min_jump_share * (p - eye).norm();
      for (const auto& [dr, dc] : kLines) {
        const int a = along(p, ray, r + dr, c + dc), b = along(p, ray, r - dr, c - dc);
        if (a != 0 && b != 0 && (a == 1 || b == 1)) {
          veil[i] = true;
          break;
        }
      }
    }
  return veil;
}

core::Status CleanOptions::Validate() const {
  if (outlier_neighbours < 2 || !(outlier_std_mul > 0))
    return core::Status::Fail("CleanOptions: need outlier_neighbours >= 2 and outlier_std_mul > 0");
  if (mls_neighbours < 3 || mls_order < 0 || mls_order > 3 || mls_normal_order < 0 || mls_normal_order > 3 || mls_window_px < 1 || mls_window_stride < 1)
    return core::Status::Fail("CleanOptions: need mls_neighbours >= 3, mls_order and mls_normal_order in 0..3, mls_window_px >= 1 and "
                              "mls_window_stride >= 1");
  return core::Status::Ok();
}

namespace {
// The kept positions (in idx) of the points whose mean distance to their other neighbours is within
// std_mul deviations of the set's mean; returns the limit.
double RemoveOutliers(const internal::KNearest& nearest, std::size_t k, double std_mul, std::vector<int>& kept) {
  const std::size_t n = nearest.index.size() / nearest.k;
  k = std::min(k, nearest.k);
  std::vector<double> mean_distance(n, 0.0);
  double sum = 0, sum2 = 0;
  for (std::size_t q = 0; q < n; ++q) {
    const double* d2 = nearest.SquaredOf(q);
    for (std::size_t j = 1; j < k; ++j) mean_distance[q] += std::sqrt(d2[j]);  // j = 0: the point itself
    mean_distance[q] /= static_cast<double>(k - 1);
    sum += mean_distance[q];
    sum2 += mean_distance[q] * mean_distance[q];
  }
  const double mean = sum / static_cast<double>(n);
  const double sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
  const double limit = mean + std_mul * sd;
  for (std::size_t q = 0; q < n; ++q)
    if (mean_distance[q] <= limit) kept.push_back(static_cast<int>(q));
  return limit;
}

// The local polynomial's monomials at (s, t) in the paper's order: 1, u, v, uv, u^2, v^2, u^2 v,
// u v^2, u^3, v^3 (the first 1, 3, 6 or 10 for orders 0-3).
constexpr std::array<int, 4> kCoefficients{1, 3, 6, 10};
Eigen::Matrix<double, 10, 1> Monomials(double s, double t) {
  Eigen::Matrix<double, 10, 1> m;
  m << 1, s, t, s * t, s * s, t * t, s * s * t, s * t * t, s * s * s, t * t * t;
  return m;
}

// MLS at one point (Sec. IV-A): the weighted tangent plane of its neighbours, the height function f
// over it fitted by weighted least squares, the point projected to f(0, 0) and the normal of
// equation (1), n = (U + c1 N) x (V + c2 N) = N - c1 U - c2 V, from the fit of order normal_order.
// `w` is scratch for the weights (kept by the caller, so that no point allocates).
void SmoothPoint(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& nb, const std::vector<double>& d2,
                 int order, int normal_order, const Eigen::Vector3d& viewpoint, std::vector<double>& w,
                 Eigen::Ref<Eigen::Vector3d> out_p, Eigen::Ref<Eigen::Vector3d> out_n) {
  double h2 = 0;
  for (double d : d2) h2 = std::max(h2, d);
  if (!(h2 > 0)) h2 = 1;
  w.resize(nb.size());
  double wsum = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < nb.size(); ++j) {
    w[j] = std::exp(-d2[j] / h2);
    wsum += w[j];
    mean += w[j] * nb[j];
  }
  mean /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < nb.size(); ++j) cov += w[j] * (nb[j] - mean) * (nb[j] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  Eigen::Vector3d N = es.eigenvectors().col(0).normalized();
  if (N.dot(viewpoint - p) < 0) N = -N;
  const Eigen::Vector3d origin = p - (p - mean).dot(N) * N;  // the point on the tangent plane
  out_p = order == 0 ? p : origin;
  out_n = N;
  const int top = std::max(order, normal_order);
  const int nc = kCoefficients[static_cast<std::size_t>(top)];
  if (top < 2 || static_cast<int>(nb.size()) < nc) return;
  const Eigen::Vector3d U = core::AnyOrthogonal(N), V = N.cross(U);
  const double h = std::sqrt(h2);  // u, v in units of h, for the conditioning
  // The normal equations of the highest order; a lower order's are their leading block (the
  // monomials go by degree).
  Eigen::Matrix<double, 10, 10> A = Eigen::Matrix<double, 10, 10>::Zero();
  Eigen::Matrix<double, 10, 1> b = Eigen::Matrix<double, 10, 1>::Zero();
  for (std::size_t j = 0; j < nb.size(); ++j) {
    const Eigen::Vector3d q = nb[j] - origin;
    Eigen::Matrix<double, 10, 1> m = Monomials(q.dot(U) / h, q.dot(V) / h);
    m.tail(10 - nc).setZero();
    A.noalias() += w[j] * m * m.transpose();
    b += w[j] * q.dot(N) * m;
  }
  // The coefficients of the fit of order `o` (empty when it is singular).
  auto solve = [&](int o) -> std::optional<Eigen::Matrix<double, 10, 1>> {
    const int k = kCoefficients[static_cast<std::size_t>(o)];
    Eigen::Matrix<double, 10, 10> Ao = A;
    Ao.bottomRows(10 - k).setZero();
    Ao.rightCols(10 - k).setZero();
    for (int j = k; j < 10; ++j) Ao(j, j) = 1;  // unused coefficients: 0
    Eigen::Matrix<double, 10, 1> bo = b;
    bo.tail(10 - k).setZero();
    const Eigen::LDLT<Eigen::Matrix<double, 10, 10>> ldlt(Ao);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nullopt;
    Eigen::Matrix<double, 10, 1> c = ldlt.solve(bo);
    if (!c.allFinite()) return std::nullopt;
    return c;
  };
  if (order >= 2)
    if (const auto c = solve(order)) out_p = origin + (*c)[0] * N;
  if (normal_order >= 2)
    if (const auto c = solve(normal_order)) {
      Eigen::Vector3d n = (N - ((*c)[1] / h) * U - ((*c)[2] / h) * V).normalized();
      out_n = n.dot(viewpoint - out_p) < 0 ? Eigen::Vector3d(-n) : n;
    }
}
}  // namespace

Cleaned CleanPoints(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const Eigen::Vector3d& viewpoint,
                    const CleanOptions& o, const ImagePixels* image) {
  if (core::Status s = o.Validate(); !s) throw core::Error(s.message());
  if (image && image->pixel.size() != idx.size()) throw core::Error("CleanPoints: one pixel per point is needed");
  Cleaned out;
  // The kept points as measured, without normals.
  auto as_measured = [&] {
    out.points.p.resize(3, static_cast<Eigen::Index>(out.kept.size()));
    for (std::size_t i = 0; i < out.kept.size(); ++i)
      out.points.p.col(static_cast<Eigen::Index>(i)) = P.col(idx[static_cast<std::size_t>(out.kept[i])]);
    out.points.n = Eigen::Matrix3Xd::Constant(3, out.points.p.cols(), std::numeric_limits<double>::quiet_NaN());
  };
  if (idx.size() < 3) {
    for (std::size_t i = 0; i < idx.size(); ++i) out.kept.push_back(static_cast<int>(i));
    as_measured();
    return out;
  }
  // The outliers' neighbours besides the point itself; on an unorganized cloud the MLS's too.
  const int k_search = image ? o.outlier_neighbours + 1 : std::max(o.outlier_neighbours + 1, o.mls_neighbours);
  const internal::KNearest nearest = internal::FindKNearest(P, idx, k_search);
  out.outlier_distance_m = RemoveOutliers(nearest, static_cast<std::size_t>(o.outlier_neighbours) + 1, o.outlier_std_mul, out.kept);
  std::vector<bool> is_kept(idx.size(), false);
  for (int q : out.kept) is_kept[static_cast<std::size_t>(q)] = true;
  for (std::size_t q = 0; q < idx.size(); ++q) {
    if (is_kept[q]) continue;
    out.removed.push_back(static_cast<int>(q));
    out.removed_near.push_back(-1);
    for (std::size_t j = 0; j < nearest.k && out.removed_near.back() < 0; ++j)
      if (is_kept[static_cast<std::size_t>(nearest.Of(q)[j])]) out.removed_near.back() = nearest.Of(q)[j];
  }
  if (!o.mls) {  // their normals are the caller's
    as_measured();
    return out;
  }
  std::vector<int> at_pixel;  // the kept point at each pixel, or -1
  if (image) {
    at_pixel.assign(static_cast<std::size_t>(image->width) * static_cast<std::size_t>(image->height), -1);
    for (int q : out.kept) at_pixel[static_cast<std::size_t>(image->pixel[static_cast<std::size_t>(q)])] = q;
  }
  const auto n = static_cast<Eigen::Index>(out.kept.size());
  out.points.p.resize(3, n);
  out.points.n.resize(3, n);
  const std::size_t k = std::min(nearest.k, static_cast<std::size_t>(o.mls_neighbours));
  std::vector<Eigen::Vector3d> nb;
  std::vector<double> d2, w;
  auto add = [&](std::size_t q, std::size_t m) {
    nb.push_back(P.col(idx[m]));
    d2.push_back((P.col(idx[m]) - P.col(idx[q])).squaredNorm());
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto q = static_cast<std::size_t>(out.kept[static_cast<std::size_t>(i)]);
    nb.clear();
    d2.clear();
    if (image) {
      const int r0 = image->pixel[q] / image->width, c0 = image->pixel[q] % image->width;
      for (int r = r0 - o.mls_window_px; r <= r0 + o.mls_window_px; r += o.mls_window_stride)
        for (int c = c0 - o.mls_window_px; c <= c0 + o.mls_window_px; c += o.mls_window_stride) {
          if (r < 0 || r >= image->height || c < 0 || c >= image->width) continue;
          if (const int m = at_pixel[static_cast<std::size_t>(r * image->width + c)]; m >= 0) add(q, static_cast<std::size_t>(m));
        }
    } else {
      for (std::size_t j = 0; j < k; ++j)
        if (const auto m = static_cast<std::size_t>(nearest.Of(q)[j]); is_kept[m]) add(q, m);
    }
    SmoothPoint(P.col(idx[q]), nb, d2, o.mls_order, o.mls_normal_order, viewpoint, w, out.points.p.col(i),
                out.points.n.col(i));
  }
  return out;
}

}  // namespace s2g::modeling
