#include "nearest.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "point_grid.h"

namespace s2g::modeling::internal {
namespace {
// Beyond cubes of this radius (in cells) a point's neighbours are searched among all points.
constexpr int kMaxCubeRadius = 4;
// Cell size over the k-th neighbour's distance on an evenly sampled surface: the margin that lets
// most points find their k nearest in the 27 cells around them (measured fastest of 1.2-1.7 on the
// fit-cylinder bench's half-views and the mOSD clusters).
constexpr double kCellFactor = 1.7;
}  // namespace

KNearest FindKNearest(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k, bool sorted) {
  KNearest out;
  const auto n = idx.size();
  if (n < 2 || k < 1) return out;
  const auto kk = std::min<std::size_t>(static_cast<std::size_t>(k), n);
  out.k = kk;
  out.index.resize(n * kk);
  out.squared_distance.resize(n * kk);
  // Cells as large as the k-th neighbour's distance on a surface of the points' mean spacing (from
  // their bounding box's two largest extents), with a margin: then most points find their k nearest
  // in the 27 cells around their own. Any size gives the same result; this one keeps searches small.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i : idx) lo = lo.cwiseMin(P.col(i)), hi = hi.cwiseMax(P.col(i));
  Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-6);
  std::sort(ext.data(), ext.data() + 3);
  const double spacing = std::sqrt(ext[1] * ext[2] / static_cast<double>(n));
  const PointGrid grid(P, idx, std::max(1e-6, kCellFactor * spacing * std::sqrt(static_cast<double>(kk) / M_PI)));
  // The cells are shared out between two threads; each point's neighbours depend on it alone.
  auto run = [&](std::size_t first_cell, std::size_t last_cell) {
  std::vector<std::pair<double, int>> near, cand;
  std::vector<int> block;  // the members of the 27 cells around one cell
  auto keep = [&](std::size_t q, std::vector<std::pair<double, int>>& nb) {
    if (sorted) std::sort(nb.begin(), nb.begin() + static_cast<std::ptrdiff_t>(kk));
    for (std::size_t j = 0; j < kk; ++j) {
      out.squared_distance[q * kk + j] = nb[j].first;
      out.index[q * kk + j] = nb[j].second;
    }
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
  for (std::size_t c = first_cell; c < last_cell; ++c) {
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
          keep(q, near);
          continue;
        }
      }
      search(q, 2);
      keep(q, cand);
    }
  }
  };
  SplitInTwo(grid.keys.size(), n >= kMinPointsForThreads, run);
  return out;
}

}  // namespace s2g::modeling::internal
