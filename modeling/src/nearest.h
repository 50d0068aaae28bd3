#pragma once
// The k nearest neighbours of every point of a set, found on a uniform grid (internal to modeling):
// one search shared by the normals, the outlier removal and the MLS smoothing; and a k-d tree for
// nearest-point searches within a box.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <thread>
#include <vector>

namespace s2g::modeling::internal {

struct KNearest {
  std::size_t k = 0;                 // neighbours per point: min(k asked, points)
  std::vector<int> index;            // k per point: positions in the indexed list (the point itself among them)
  std::vector<double> squared_distance;  // beside index
  const int* Of(std::size_t q) const { return index.data() + q * k; }
  const double* SquaredOf(std::size_t q) const { return squared_distance.data() + q * k; }
};

/// Work on this many points or more is split over two threads (the 2 cores of the issues' budgets);
/// below, starting a thread costs more than it saves (assumed).
constexpr std::size_t kMinPointsForThreads = 2000;

/// Calls f(begin, end) on the two halves of [0, n) in two threads when `parallel`, else on all of it
/// in this one; f must write disjoint results.
template <class F>
void SplitInTwo(std::size_t n, bool parallel, F&& f) {
  if (!parallel) return f(std::size_t{0}, n);
  std::thread other([&] { f(n / 2, n); });
  f(std::size_t{0}, n / 2);
  other.join();
}

/// The k nearest of each point P.col(idx[q]) among the points P.col(idx[m]) (itself included), nearest
/// first when `sorted` (otherwise in no order); empty (k = 0) when fewer than 2 points are given.
KNearest FindKNearest(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, int k, bool sorted = true);

/// A k-d tree over the points P.col(idx[m]), for searches that a grid of one cell size serves badly:
/// where the points are dense, a grid cell as large as the searched distance holds thousands.
class PointTree {
 public:
  /// Leaves hold at most this many points (assumed: about the cost of one more level's boxes).
  static constexpr std::size_t kLeafPoints = 8;
  PointTree(const Eigen::Matrix3Xd& P, const std::vector<int>& idx);
  /// Calls bound = visit(m, |P.col(idx[m]) - q|^2) for the points m of the tree that may lie within
  /// `box` and within the squared distance `bound` of q (a superset: a point outside is the visitor's
  /// to skip), nearer parts of the tree first, and prunes with the bound each call returns (start: inf).
  /// With visit keeping the nearest it accepts, it finds the nearest in the box in about log n steps.
  template <class Visit>
  void Search(const Eigen::Vector3d& q, const Eigen::AlignedBox3d& box, Visit&& visit) const {
    double bound = std::numeric_limits<double>::infinity();
    if (!nodes_.empty()) Search(0, q, box, bound, visit);
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;  // of its points
    std::size_t first = 0, last = 0;  // its points: order_[first, last)
    int lower = -1, upper = -1;  // children, -1 in a leaf
  };
  int Build(std::size_t first, std::size_t last);
  // The least squared distance from q to the box, a little less for rounding (so as never to prune a
  // point at the bound).
  static double Least(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& q) {
    return b.squaredExteriorDistance(q) * (1 - 1e-12);
  }
  template <class Visit>
  void Search(int at, const Eigen::Vector3d& q, const Eigen::AlignedBox3d& box, double& bound, Visit& visit) const {
    const Node& n = nodes_[static_cast<std::size_t>(at)];
    if (!n.box.intersects(box) || Least(n.box, q) > bound) return;
    if (n.lower < 0) {
      for (std::size_t k = n.first; k < n.last; ++k)
        bound = visit(order_[k], (P_.col(idx_[static_cast<std::size_t>(order_[k])]) - q).squaredNorm());
      return;
    }
    const Node &lo = nodes_[static_cast<std::size_t>(n.lower)], &hi = nodes_[static_cast<std::size_t>(n.upper)];
    const bool lower_first = Least(lo.box, q) <= Least(hi.box, q);
    Search(lower_first ? n.lower : n.upper, q, box, bound, visit);
    Search(lower_first ? n.upper : n.lower, q, box, bound, visit);
  }

  const Eigen::Matrix3Xd& P_;
  const std::vector<int>& idx_;
  std::vector<int> order_;  // positions into idx, grouped by node
  std::vector<Node> nodes_;
};

}  // namespace s2g::modeling::internal
