#include "s2g/modeling/clusters.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "point_grid.h"
#include "union_find.h"

namespace s2g::modeling {

namespace {

// A squared distance from its three coordinate differences, in one fixed order: the same arithmetic
// for the point pairs and for the bounds of the boxes round them, so that a bound is never crossed
// by rounding.
double Squared(double dx, double dy, double dz) { return dx * dx + dy * dy + dz * dz; }

// Pairs of cells with at most this many point pairs are searched pair by pair; larger ones by boxes
// (CloseTest). Chosen: about the work of bounding and halving a box.
constexpr std::size_t kPairByPairLimit = 256;

// Whether a point of one set (positions into idx) lies closer than the tolerance to a point of the
// other. Where the sets' bounding boxes are too far apart for any close pair the answer is no, where
// they are so close that every pair is close, yes; otherwise the larger set is halved across its
// box's longest extent and the halves tried, the nearer first, until both are small enough to try
// pair by pair. Exact: the answer of trying every pair. On a dense scan, where a cell of the
// clustering holds thousands of points, it costs about the points' count times its logarithm where
// trying every pair costs the product of the two counts.
class CloseTest {
 public:
  CloseTest(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double tolerance)
      : P_(P), idx_(idx), tol2_(tolerance * tolerance) {}

  bool operator()(const std::vector<int>& a, const std::vector<int>& b) {
    if (a.size() * b.size() <= kPairByPairLimit) return PairByPair(a.data(), a.data() + a.size(), b.data(), b.data() + b.size());
    a_.assign(a.begin(), a.end());
    b_.assign(b.begin(), b.end());
    return Any({a_.data(), a_.data() + a_.size()}, {b_.data(), b_.data() + b_.size()});
  }

 private:
  struct Set {
    int *first, *last;
    std::size_t size() const { return static_cast<std::size_t>(last - first); }
  };
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  Eigen::Vector3d At(int m) const { return P_.col(idx_[static_cast<std::size_t>(m)]); }
  bool Close(int i, int j) const {
    const Eigen::Vector3d p = At(i), q = At(j);
    return Squared(p.x() - q.x(), p.y() - q.y(), p.z() - q.z()) < tol2_;
  }
  bool PairByPair(const int* a0, const int* a1, const int* b0, const int* b1) const {
    for (const int* i = a0; i != a1; ++i)
      for (const int* j = b0; j != b1; ++j)
        if (Close(*i, *j)) return true;
    return false;
  }
  Box Bound(Set s) const {
    Box box{At(*s.first), At(*s.first)};
    for (const int* m = s.first; m != s.last; ++m) box.lo = box.lo.cwiseMin(At(*m)), box.hi = box.hi.cwiseMax(At(*m));
    return box;
  }
  // The least and the greatest squared distance between a point of box a and one of box b.
  double Nearest(const Box& a, const Box& b) const {
    const Eigen::Vector3d gap = (b.lo - a.hi).cwiseMax(a.lo - b.hi).cwiseMax(0.0);
    return Squared(gap.x(), gap.y(), gap.z());
  }
  double Farthest(const Box& a, const Box& b) const {
    const Eigen::Vector3d span = (a.hi - b.lo).cwiseMax(b.hi - a.lo);
    return Squared(span.x(), span.y(), span.z());
  }
  bool Any(Set a, Set b) { return Any(a, Bound(a), b, Bound(b)); }
  bool Any(Set a, const Box& ba, Set b, const Box& bb) {
    if (Nearest(ba, bb) >= tol2_) return false;
    if (Farthest(ba, bb) < tol2_) return true;
    if (a.size() * b.size() <= kPairByPairLimit) return PairByPair(a.first, a.last, b.first, b.last);
    const bool split_a = a.size() >= b.size();
    Set& s = split_a ? a : b;
    const Box& box = split_a ? ba : bb;
    Eigen::Index axis = 0;
    (box.hi - box.lo).maxCoeff(&axis);
    const double middle = 0.5 * (box.lo[axis] + box.hi[axis]);
    int* cut = std::partition(s.first, s.last, [&](int m) { return At(m)[axis] < middle; });
    if (cut == s.first || cut == s.last) {  // all at one coordinate: halve by count
      cut = s.first + s.size() / 2;
      std::nth_element(s.first, cut, s.last, [&](int i, int j) { return At(i)[axis] < At(j)[axis]; });
    }
    const Set lower{s.first, cut}, upper{cut, s.last};
    const Box lower_box = Bound(lower), upper_box = Bound(upper);
    const Box& other = split_a ? bb : ba;
    const bool lower_first = Nearest(lower_box, other) <= Nearest(upper_box, other);
    for (int half = 0; half < 2; ++half) {
      const bool lower_now = (half == 0) == lower_first;
      const Set h = lower_now ? lower : upper;
      const Box& hb = lower_now ? lower_box : upper_box;
      if (split_a ? Any(h, hb, b, bb) : Any(a, ba, h, hb)) return true;
    }
    return false;
  }

  const Eigen::Matrix3Xd& P_;
  const std::vector<int>& idx_;
  const double tol2_;
  std::vector<int> a_, b_;  // the two cells' members, reordered by the halving
};

}  // namespace

std::vector<std::vector<int>> EuclideanClusters(const Eigen::Matrix3Xd& P, const std::vector<int>& idx, double tolerance,
                                                std::size_t min_size, std::size_t max_size) {
  const internal::PointGrid grid(P, idx, tolerance / std::sqrt(3.0));
  const auto& keys = grid.keys;
  const auto& members = grid.members;
  internal::UnionFind sets(keys.size());
  CloseTest close(P, idx, tolerance);
  for (std::size_t a = 0; a < keys.size(); ++a)
    // Cells two apart can still hold points closer than the tolerance (cells are tolerance / sqrt 3).
    grid.ForCube(keys[a], 2, [&](int b) {
      if (b <= static_cast<int>(a)) return;  // each pair once
      if (sets.Root(static_cast<int>(a)) == sets.Root(b)) return;
      if (close(members[a], members[static_cast<std::size_t>(b)])) sets.Join(static_cast<int>(a), b);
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
