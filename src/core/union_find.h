#pragma once
// Disjoint sets over 0..n-1 with path halving: the single-linkage clustering of the obstacle
// detector (001 section 2.2.2) on points and on cells.
#include <vector>

namespace rovernav {

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) parent_[static_cast<std::size_t>(i)] = i;
  }
  // The root of i's set.
  int Find(int i) {
    while (parent_[static_cast<std::size_t>(i)] != i) {
      i = parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
    }
    return i;
  }
  // Joins the sets of a and b; b's root becomes the root of both.
  void Union(int a, int b) {
    const int root_a = Find(a);
    parent_[static_cast<std::size_t>(root_a)] = Find(b);
  }

 private:
  std::vector<int> parent_;
};

}  // namespace rovernav
