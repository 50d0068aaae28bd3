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
// Taken off the reach of a searched cube beyond its R cells, in cells: more than the rounding of a
// point's position in cells, 1e-13 for metres over millimetres (which grows with the coordinates and is
// taken off as well), so that no point on the cube's boundary is taken for inside it.
constexpr double kReachMargin = 1e-9;
// A point's k-th neighbour distance over its cell neighbour's, at most (mostly): the radius tried
// first. Any value gives the same result; this one keeps the candidates few and the retries rare
// (fit-cylinder bench's half-views, CPU time of the normals: 1.1 and 1.2 the fastest of 1.05-1.3, and
// 20% faster than no first try).
constexpr double kGuessMargin = 1.2;

// The members of some cells with their coordinates side by side (structure of arrays), so that one
// query's squared distances to all of them are one vectorizable loop.
struct Block {
  std::vector<int> member;
  std::vector<double> x, y, z, d2;
  void Clear() { member.clear(), x.clear(), y.clear(), z.clear(); }
  void Add(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, const std::vector<int>& members) {
    for (int m : members) {
      const auto p = P.col(idx[static_cast<std::size_t>(m)]);
      member.push_back(m), x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z());
    }
  }
  // d2[j] = |member j - q|^2 for every member.
  void Distances(const Eigen::Vector3d& q) {
    const std::size_t n = member.size();
    d2.resize(n);
    const double qx = q.x(), qy = q.y(), qz = q.z();
    const double *px = x.data(), *py = y.data(), *pz = z.data();
    double* out = d2.data();
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = px[j] - qx, dy = py[j] - qy, dz = pz[j] - qz;
      out[j] = dx * dx + dy * dy + dz * dz;
    }
  }
  // Appends to `near` the members within squared distance r2 (of the last Distances); their count.
  // Writes to `at` (room for every member) the members within squared distance r2 (of the last
  // Distances); returns their count. Without branches: the members' distances are in no order.
  std::size_t Within(double r2, std::pair<double, int>* at) const {
    std::size_t count = 0;
    for (std::size_t j = 0; j < d2.size(); ++j) {
      at[count] = {d2[j], member[j]};
      count += d2[j] <= r2;
    }
    return count;
  }
};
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
    // Only the members within the distance a searched cube is known to hold are candidates: if k of
    // them are, they hold the k nearest. near[0, m) holds the candidates.
    std::vector<std::pair<double, int>> near;
    std::size_t m = 0;
    Block block, cube;  // the 27 cells around one cell; a larger cube around one point
    auto within = [&](const Block& b, double r2) {
      if (near.size() < b.member.size()) near.resize(b.member.size());
      return m = b.Within(r2, near.data());
    };
    // Moves the kk nearest candidates to near[0, kk), the farthest of them last.
    auto select = [&] { std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(kk - 1), near.begin() + static_cast<std::ptrdiff_t>(m)); };
    auto keep = [&](std::size_t q) {
      if (sorted) std::sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(kk));
      for (std::size_t j = 0; j < kk; ++j) {
        out.squared_distance[q * kk + j] = near[j].first;
        out.index[q * kk + j] = near[j].second;
      }
    };
    // Every point within this distance of pq lies in the cube of radius R cells around pq's cell.
    // R cells at least, plus the point's least distance to a face of its cell.
    auto reach = [&](const Eigen::Vector3d& pq, int R) {
      const Eigen::Vector3d in_cells = pq / grid.cell, in_cell = in_cells - in_cells.array().floor().matrix();
      const double rounding = kReachMargin + 8 * std::numeric_limits<double>::epsilon() * in_cells.cwiseAbs().maxCoeff();
      return (R + std::max(0.0, in_cell.cwiseMin(Eigen::Vector3d::Ones() - in_cell).minCoeff() - rounding)) * grid.cell;
    };
    // The k nearest of q among the members of cubes of growing radius R cells around its cell.
    auto search = [&](const Eigen::Vector3d& pq, int R0) {
      const Eigen::Vector3i key = grid.Key(pq);
      for (int R = R0; R <= kMaxCubeRadius; ++R) {
        cube.Clear();
        grid.ForCube(key, R, [&](int c) { cube.Add(P, idx, grid.members[static_cast<std::size_t>(c)]); });
        if (cube.member.size() < kk) continue;
        cube.Distances(pq);
        const double r = reach(pq, R);
        if (within(cube, r * r) >= kk) return select();
      }
      near.resize(std::max(near.size(), n));  // an isolated point: all of them
      for (m = 0; m < n; ++m) near[m] = {(P.col(idx[m]) - pq).squaredNorm(), static_cast<int>(m)};
      select();
    };
    for (std::size_t c = first_cell; c < last_cell; ++c) {
      block.Clear();
      grid.ForCube(grid.keys[c], 1, [&](int b) { block.Add(P, idx, grid.members[static_cast<std::size_t>(b)]); });
      // The k-th distance of the cell's last point, squared: the next point's is about as large, so
      // the candidates within a little more than that are tried first, fewer than within the reach.
      double last_kth2 = 0.0;
      for (int qm : grid.members[c]) {
        const auto q = static_cast<std::size_t>(qm);
        const Eigen::Vector3d pq = P.col(idx[q]);
        bool found = false;
        if (block.member.size() >= kk) {
          block.Distances(pq);
          const double r = reach(pq, 1), r2 = r * r, guess2 = kGuessMargin * kGuessMargin * last_kth2;
          found = (guess2 > 0 && guess2 < r2 && within(block, guess2) >= kk) || within(block, r2) >= kk;
        }
        if (found) select();
        else search(pq, 2);
        last_kth2 = found ? near[kk - 1].first : 0.0;
        keep(q);
      }
    }
  };
  SplitInTwo(grid.keys.size(), n >= kMinPointsForThreads, run);
  return out;
}

PointTree::PointTree(const Eigen::Matrix3Xd& P, const std::vector<int>& idx) : P_(P), idx_(idx), order_(idx.size()) {
  for (std::size_t m = 0; m < idx.size(); ++m) order_[m] = static_cast<int>(m);
  if (!idx.empty()) Build(0, idx.size());
}

// The node of order_[first, last): split at the median of its box's longest extent.
int PointTree::Build(std::size_t first, std::size_t last) {
  const int at = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Eigen::AlignedBox3d box;
  for (std::size_t k = first; k < last; ++k) box.extend(P_.col(idx_[static_cast<std::size_t>(order_[k])]));
  int lower = -1, upper = -1;
  if (last - first > kLeafPoints) {
    Eigen::Index axis = 0;
    box.sizes().maxCoeff(&axis);
    const std::size_t middle = first + (last - first) / 2;
    const auto begin = order_.begin();
    std::nth_element(begin + static_cast<std::ptrdiff_t>(first), begin + static_cast<std::ptrdiff_t>(middle),
                     begin + static_cast<std::ptrdiff_t>(last), [&](int i, int j) {
                       return P_(axis, idx_[static_cast<std::size_t>(i)]) < P_(axis, idx_[static_cast<std::size_t>(j)]);
                     });
    lower = Build(first, middle);
    upper = Build(middle, last);
  }
  nodes_[static_cast<std::size_t>(at)] = {box, first, last, lower, upper};
  return at;
}

}  // namespace s2g::modeling::internal
