#include "s2g/modeling/normals.h"

#include <Eigen/Eigenvalues>
#include <limits>

#include "nearest.h"

namespace s2g::modeling {

Eigen::Matrix3Xd EstimateNormals(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k,
                                 const Eigen::Vector3d& viewpoint) {
  const auto n = idx.size();
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Constant(3, static_cast<Eigen::Index>(n), std::numeric_limits<double>::quiet_NaN());
  if (n < 3 || k < 3) return normals;
  const internal::KNearest nearest = internal::FindKNearest(P, idx, k, /*sorted=*/false);
  const std::size_t kk = nearest.k;
  internal::SplitInTwo(n, n >= internal::kMinPointsForThreads, [&](std::size_t begin, std::size_t end) {
  for (std::size_t q = begin; q < end; ++q) {
    const int* nb = nearest.Of(q);
    // The covariance in one pass over the neighbours, from their offsets to the point itself (small
    // beside the coordinates, so the sums lose no precision): sum d d^T - (sum d)(sum d)^T / k.
    const Eigen::Vector3d pq = P.col(idx[q]);
    double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    for (std::size_t j = 0; j < kk; ++j) {
      const Eigen::Vector3d d = P.col(idx[static_cast<std::size_t>(nb[j])]) - pq;
      sx += d.x(), sy += d.y(), sz += d.z();
      xx += d.x() * d.x(), xy += d.x() * d.y(), xz += d.x() * d.z();
      yy += d.y() * d.y(), yz += d.y() * d.z(), zz += d.z() * d.z();
    }
    const double inv = 1.0 / static_cast<double>(kk);
    Eigen::Matrix3d cov;
    cov(0, 0) = xx - sx * sx * inv, cov(1, 1) = yy - sy * sy * inv, cov(2, 2) = zz - sz * sz * inv;
    cov(0, 1) = cov(1, 0) = xy - sx * sy * inv;
    cov(0, 2) = cov(2, 0) = xz - sx * sz * inv;
    cov(1, 2) = cov(2, 1) = yz - sy * sz * inv;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
    if (nrm.dot(viewpoint - P.col(idx[q])) < 0) nrm = -nrm;
    normals.col(static_cast<Eigen::Index>(q)) = nrm;
  }
  });
  return normals;
}

}  // namespace s2g::modeling
