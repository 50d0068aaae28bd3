#pragma once
// Points binned into cubic cells of a uniform grid (internal to modeling): the neighbour searches of
// the Euclidean clusters and of the normals.
#include <Eigen/Core>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace s2g::modeling::internal {

struct PointGrid {
  struct Hash {
    std::size_t operator()(const Eigen::Vector3i& k) const {
      return static_cast<std::size_t>(k.x()) * 73856093u ^ static_cast<std::size_t>(k.y()) * 19349663u ^
             static_cast<std::size_t>(k.z()) * 83492791u;
    }
  };
  double cell = 0.0;
  std::unordered_map<Eigen::Vector3i, int, Hash> cell_of;  // cell -> its index
  std::vector<Eigen::Vector3i> keys;                       // per cell
  std::vector<std::vector<int>> members;                   // per cell: positions in the indexed list

  /// Bins the points P.col(idx[k]) (member k) into cells of size `cell_size`.
  PointGrid(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double cell_size) : cell(cell_size) {
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector3i key = Key(P.col(idx[k]));
      const auto [it, fresh] = cell_of.emplace(key, static_cast<int>(keys.size()));
      if (fresh) keys.push_back(key), members.emplace_back();
      members[static_cast<std::size_t>(it->second)].push_back(static_cast<int>(k));
    }
  }
  Eigen::Vector3i Key(const Eigen::Vector3d& p) const { return (p / cell).array().floor().cast<int>(); }
  /// The cell index of key, or -1.
  int Find(const Eigen::Vector3i& key) const {
    const auto it = cell_of.find(key);
    return it == cell_of.end() ? -1 : it->second;
  }
  /// Calls f(cell index) for every occupied cell within R cells of key (a cube of 2R + 1 cells a
  /// side): together they hold every point within R * cell of any point in key's cell.
  template <class F>
  void ForCube(const Eigen::Vector3i& key, int R, F&& f) const {
    for (int dx = -R; dx <= R; ++dx)
      for (int dy = -R; dy <= R; ++dy)
        for (int dz = -R; dz <= R; ++dz)
          if (const int c = Find(key + Eigen::Vector3i(dx, dy, dz)); c >= 0) f(c);
  }
};

}  // namespace s2g::modeling::internal
