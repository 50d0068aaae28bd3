#include "s2g/modeling/clusters.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "point_grid.h"
#include "union_find.h"

namespace s2g::modeling {

std::vector<std::vector<int>> EuclideanClusters(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double tolerance,
                                                std::size_t min_size, std::size_t max_size) {
  const internal::PointGrid grid(P, idx, tolerance / std::sqrt(3.0));
  const auto& keys = grid.keys;
  const auto& members = grid.members;
  internal::UnionFind sets(keys.size());
  const double tol2 = tolerance * tolerance;
  for (std::size_t a = 0; a < keys.size(); ++a)
    // Cells two apart can still hold points closer than the tolerance (cells are tolerance / sqrt 3).
    grid.ForCube(keys[a], 2, [&](int b) {
      if (b <= static_cast<int>(a)) return;  // each pair once
      if (sets.Root(static_cast<int>(a)) == sets.Root(b)) return;
      for (int i : members[a])
        for (int j : members[static_cast<std::size_t>(b)])
          if ((P.col(idx[static_cast<std::size_t>(i)]) - P.col(idx[static_cast<std::size_t>(j)])).squaredNorm() < tol2) {
            sets.Join(static_cast<int>(a), b);
            return;
          }
    });
  std::unordered_map<int, std::vector<int>> by_root;
  for (std::size_t c = 0; c < keys.size(); ++c) {
    auto& out = by_root[sets.Root(static_cast<int>(c))];
    for (int k : members[c]) out.push_back(idx[static_cast<std::size_t>(k)]);
  }
  std::vector<std::vector<int>> clusters;
  for (auto& [r, pts] : by_root)
    if (pts.size() >= min_size && pts.size() <= max_size) {
      std::sort(pts.begin(), pts.end());
      clusters.push_back(std::move(pts));
    }
  std::sort(clusters.begin(), clusters.end(), [](const auto& x, const auto& y) {
    return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
  });
  return clusters;
}

}  // namespace s2g::modeling
