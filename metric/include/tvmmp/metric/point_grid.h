// Points within a radius of each other, found in constant time: a hash of cubic cells of side
// 2 radius. A point within `radius` of y lies in y's cell or, along each axis, in the neighbour
// on the side of y nearer to the cell wall, so 2^k cells are searched (k = dimension).
// Used to weld mesh vertices and to match polytope vertices within the tolerance.
#pragma once

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tvmmp/metric/types.h"

namespace tvmmp {

class PointGrid {
 public:
  explicit PointGrid(double radius) : radius_(radius), cell_(2.0 * radius) {}

  /// The index given to a stored point within `radius` of y (the first stored), or -1.
  int Find(const VectorXd& y) const {
    const int n = static_cast<int>(y.size());
    std::vector<std::int64_t> key(n);
    for (int mask = 0; mask < (1 << n); ++mask) {
      for (int i = 0; i < n; ++i) {
        const double u = y[i] / cell_;
        const double f = u - std::floor(u);
        key[i] = static_cast<std::int64_t>(std::floor(u)) + ((mask >> i & 1) ? (f < 0.5 ? -1 : 1) : 0);
      }
      const auto it = cells_.find(key);
      if (it == cells_.end()) continue;
      for (const auto& [index, p] : it->second) {
        if ((p - y).norm() <= radius_) return index;
      }
    }
    return -1;
  }

  void Insert(const VectorXd& y, int index) {
    std::vector<std::int64_t> key(y.size());
    for (int i = 0; i < y.size(); ++i) key[i] = static_cast<std::int64_t>(std::floor(y[i] / cell_));
    cells_[key].emplace_back(index, y);
  }

 private:
  struct KeyHash {
    size_t operator()(const std::vector<std::int64_t>& key) const {
      std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the cell coordinates
      for (std::int64_t v : key) {
        h ^= static_cast<std::uint64_t>(v);
        h *= 1099511628211ULL;
      }
      return static_cast<size_t>(h);
    }
  };
  double radius_, cell_;
  std::unordered_map<std::vector<std::int64_t>, std::vector<std::pair<int, VectorXd>>, KeyHash> cells_;
};

}  // namespace tvmmp
