#include "s2g/modeling/clusters.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "point_grid.h"

namespace s2g::modeling {

std::vector<std::vector<int>> EuclideanClusters(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double tolerance,
                                                std::size_t min_size, std::size_t max_size) {
  const internal::PointGrid grid(P, idx, tolerance / std::sqrt(3.0));
  const auto& keys = grid.keys;
  const auto& members = grid.members;
  std::vector<int> parent(keys.size());
  for (std::size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<int>(c);
  auto root = [&](int c) {
    while (parent[static_cast<std::size_t>(c)] != c)
      c = parent[static_cast<std::size_t>(c)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(c)])];
    return c;
  };
  const double tol2 = tolerance * tolerance;
  for (std::size_t a = 0; a < keys.size(); ++a)
    for (int dx = -2; dx <= 2; ++dx)  // cells two apart can still hold points closer than the tolerance
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          const int b = grid.Find(keys[a] + Eigen::Vector3i(dx, dy, dz));
          if (b <= static_cast<int>(a)) continue;  // each pair once (or no such cell)
          const int ra = root(static_cast<int>(a)), rb = root(b);
          if (ra == rb) continue;
          bool close = false;
          for (int i : members[a]) {
            for (int j : members[static_cast<std::size_t>(b)])
              if ((P.col(idx[static_cast<std::size_t>(i)]) - P.col(idx[static_cast<std::size_t>(j)])).squaredNorm() < tol2) {
                close = true;
                break;
              }
            if (close) break;
          }
          if (close) parent[static_cast<std::size_t>(rb)] = ra;
        }
  std::unordered_map<int, std::vector<int>> by_root;
  for (std::size_t c = 0; c < keys.size(); ++c) {
    auto& out = by_root[root(static_cast<int>(c))];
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
