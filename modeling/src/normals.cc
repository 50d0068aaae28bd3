#include "s2g/modeling/normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

#include "point_grid.h"

namespace s2g::modeling {
namespace {
// Beyond cubes of this radius (in cells) a point's neighbours are searched among all points.
constexpr int kMaxCubeRadius = 4;
}  // namespace

Eigen::Matrix3Xd EstimateNormals(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k,
                                 const Eigen::Vector3d& viewpoint) {
  const auto n = idx.size();
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Constant(3, static_cast<Eigen::Index>(n), std::numeric_limits<double>::quiet_NaN());
  if (n < 3 || k < 3) return normals;
  const auto kk = static_cast<std::size_t>(std::min<std::size_t>(static_cast<std::size_t>(k), n));
  // Cells as large as the k-th neighbour's distance on a surface of the points' mean spacing (from
  // their bounding box's two largest extents), with a margin: then most points find their k nearest
  // in the 27 cells around their own. Any size gives the same result; this one keeps searches small.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i : idx) lo = lo.cwiseMin(P.col(i)), hi = hi.cwiseMax(P.col(i));
  Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-6);
  std::sort(ext.data(), ext.data() + 3);
  const double spacing = std::sqrt(ext[1] * ext[2] / static_cast<double>(n));
  const internal::PointGrid grid(P, idx, std::max(1e-6, 1.7 * spacing * std::sqrt(static_cast<double>(kk) / M_PI)));
  std::vector<std::pair<double, int>> near, cand;
  std::vector<int> block;  // the members of the 27 cells around one cell
  auto normal_of = [&](std::size_t q, const std::vector<std::pair<double, int>>& nb) {
    const Eigen::Vector3d pq = P.col(idx[q]);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) mean += P.col(idx[static_cast<std::size_t>(nb[j].second)]);
    mean /= static_cast<double>(kk);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < kk; ++j) {
      const Eigen::Vector3d d = P.col(idx[static_cast<std::size_t>(nb[j].second)]) - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
    if (nrm.dot(viewpoint - pq) < 0) nrm = -nrm;
    normals.col(static_cast<Eigen::Index>(q)) = nrm;
  };
  // The k nearest of q among the members of cubes of growing radius R cells around its cell: a cube
  // holds every point within R cells' size, so the search stops once the k-th lies within that.
  auto search = [&](std::size_t q, int R0) {
    const Eigen::Vector3d pq = P.col(idx[q]);
    const Eigen::Vector3i key = grid.Key(pq);
    for (int R = R0;; ++R) {
      cand.clear();
      if (R > kMaxCubeRadius) {  // an isolated point: all of them
        for (std::size_t m = 0; m < n; ++m) cand.emplace_back((P.col(idx[m]) - pq).squaredNorm(), static_cast<int>(m));
      } else {
        grid.ForCube(key, R, [&](int c) {
          for (int m : grid.members[static_cast<std::size_t>(c)])
            cand.emplace_back((P.col(idx[static_cast<std::size_t>(m)]) - pq).squaredNorm(), m);
        });
      }
      if (cand.size() < kk) continue;
      std::nth_element(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(kk - 1), cand.end());
      const double reach = R * grid.cell;
      if (R > kMaxCubeRadius || cand[kk - 1].first <= reach * reach) return;
    }
  };
  for (std::size_t c = 0; c < grid.keys.size(); ++c) {
    block.clear();
    grid.ForCube(grid.keys[c], 1, [&](int b) {
      const auto& m = grid.members[static_cast<std::size_t>(b)];
      block.insert(block.end(), m.begin(), m.end());
    });
    for (int qm : grid.members[c]) {
      const auto q = static_cast<std::size_t>(qm);
      const Eigen::Vector3d pq = P.col(idx[q]);
      near.clear();
      for (int m : block) near.emplace_back((P.col(idx[static_cast<std::size_t>(m)]) - pq).squaredNorm(), m);
      if (near.size() >= kk) {
        std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(kk - 1), near.end());
        if (near[kk - 1].first <= grid.cell * grid.cell) {
          normal_of(q, near);
          continue;
        }
      }
      search(q, 2);
      normal_of(q, cand);
    }
  }
  return normals;
}

}  // namespace s2g::modeling
