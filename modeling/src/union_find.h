#pragma once
// Disjoint sets with path halving (internal to modeling): the Euclidean clusters' cells and the
// touching objects' pieces.
#include <vector>

namespace s2g::modeling::internal {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    for (std::size_t k = 0; k < n; ++k) parent_[k] = static_cast<int>(k);
  }
  int Root(int c) {
    while (parent_[static_cast<std::size_t>(c)] != c)
      c = parent_[static_cast<std::size_t>(c)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(c)])];
    return c;
  }
  /// Joins the sets of a and b; false when they were one already.
  bool Join(int a, int b) {
    const int ra = Root(a), rb = Root(b);
    if (ra == rb) return false;
    parent_[static_cast<std::size_t>(rb)] = ra;
    return true;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace s2g::modeling::internal
