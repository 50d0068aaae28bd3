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
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) mean += P.col(idx[static_cast<std::size_t>(nb[j])]);
    mean /= static_cast<double>(kk);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) {
      const Eigen::Vector3d d = P.col(idx[static_cast<std::size_t>(nb[j])]) - mean;
      cov += d * d.transpose();
    }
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
