#pragma once
// The k nearest neighbours of every point of a set, found on a uniform grid (internal to modeling):
// one search shared by the normals, the outlier removal and the MLS smoothing.
#include <Eigen/Core>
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

}  // namespace s2g::modeling::internal
