// Points within a radius of each other, found in constant time: a hash of cubic cells of side
// 4 radius. A point within `radius` of y lies in y's cell or, along an axis where y is within
// `radius` of a cell wall, in the neighbour beyond that wall: on average 2^(k/2) of the 2^k
// neighbouring cells are searched (k = dimension).
// Used to weld mesh vertices (PointGrid3) and to match polytope vertices within the tolerance.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tvmmp/metric/types.h"

namespace tvmmp {

/// FNV-1a over the integer coordinates of a grid cell (any container of integers): the cell
/// hash of PointGrid, PointGrid3 and the mesh simplifier's grid.
struct CellKeyHash {
  template <class Key>
  size_t operator()(const Key& key) const {
    std::uint64_t h = 1469598103934665603ULL;
    for (const auto v : key) {
      h ^= static_cast<std::uint64_t>(v);
      h *= 1099511628211ULL;
    }
    return static_cast<size_t>(h);
  }
};

class PointGrid {
 public:
  explicit PointGrid(double radius) : radius_(radius), cell_(4.0 * radius) {}

  /// The index given to a stored point within `radius` of y (the first stored), or -1.
  int Find(const VectorXd& y) const {
    int found = -1;
    Visit(y, [&](int index) {
      found = index;
      return true;
    });
    return found;
  }

  /// The indices of every stored point within `radius` of y, appended to `out`.
  void FindAll(const VectorXd& y, std::vector<int>* out) const {
    Visit(y, [&](int index) {
      out->push_back(index);
      return false;
    });
  }

  void Insert(const VectorXd& y, int index) {
    std::vector<std::int64_t> key(y.size());
    for (int i = 0; i < y.size(); ++i) key[i] = static_cast<std::int64_t>(std::floor(y[i] / cell_));
    cells_[key].emplace_back(index, y);
  }

 private:
  // Calls visit(index) for the stored points within `radius` of y until it returns true.
  template <class Visitor>
  void Visit(const VectorXd& y, Visitor&& visit) const {
    const int n = static_cast<int>(y.size());
    key_.resize(n);
    base_.resize(n);
    step_.resize(n);
    axes_.clear();
    for (int i = 0; i < n; ++i) {
      const double u = y[i] / cell_;
      const double lo = std::floor(u);
      const double f = (u - lo) * cell_;  // distance to the lower wall
      base_[i] = static_cast<std::int64_t>(lo);
      step_[i] = 0;
      if (f <= radius_) {
        step_[i] = -1;
      } else if (cell_ - f <= radius_) {
        step_[i] = 1;
      }
      if (step_[i] != 0) axes_.push_back(i);
    }
    const int m = static_cast<int>(axes_.size());
    for (int mask = 0; mask < (1 << m); ++mask) {
      key_ = base_;
      for (int b = 0; b < m; ++b) {
        if (mask >> b & 1) key_[axes_[b]] += step_[axes_[b]];
      }
      const auto it = cells_.find(key_);
      if (it == cells_.end()) continue;
      for (const auto& [index, p] : it->second) {
        if ((p - y).norm() <= radius_ && visit(index)) return;
      }
    }
  }
  double radius_, cell_;
  // Find()'s scratch (a PointGrid is not shared between threads).
  mutable std::vector<std::int64_t> key_, base_, step_;
  mutable std::vector<int> axes_;
  std::unordered_map<std::vector<std::int64_t>, std::vector<std::pair<int, VectorXd>>, CellKeyHash> cells_;
};

/// PointGrid's rule (the first stored point within `radius`, cells of 4 radius, the neighbour
/// beyond a wall searched only within `radius` of it, in the same order) in three dimensions,
/// without a heap-allocated key and point per call: a million-triangle scan welds 4 million
/// corners.
class PointGrid3 {
 public:
  explicit PointGrid3(double radius) : radius_(radius), cell_(4.0 * radius) {}

  /// The index given to a stored point within `radius` of y (the first stored), or -1.
  int Find(const Eigen::Vector3d& y) const {
    std::array<std::int64_t, 3> base{}, step{};
    for (int i = 0; i < 3; ++i) {
      const double u = y[i] / cell_, lo = std::floor(u), f = (u - lo) * cell_;
      base[i] = static_cast<std::int64_t>(lo);
      step[i] = f <= radius_ ? -1 : (cell_ - f <= radius_ ? 1 : 0);
    }
    for (int mask = 0; mask < 8; ++mask) {
      std::array<std::int64_t, 3> key = base;
      bool skip = false;
      for (int i = 0; i < 3; ++i) {
        if (mask >> i & 1) {
          skip = skip || step[i] == 0;
          key[i] += step[i];
        }
      }
      if (skip) continue;
      const auto it = cells_.find(key);
      if (it == cells_.end()) continue;
      for (const auto& [index, p] : it->second) {
        if ((p - y).norm() <= radius_) return index;
      }
    }
    return -1;
  }

  void Insert(const Eigen::Vector3d& y, int index) {
    const Eigen::Vector3d g = (y / cell_).array().floor();
    cells_[{static_cast<std::int64_t>(g[0]), static_cast<std::int64_t>(g[1]), static_cast<std::int64_t>(g[2])}]
        .emplace_back(index, y);
  }

 private:
  double radius_, cell_;
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::pair<int, Eigen::Vector3d>>, CellKeyHash> cells_;
};

}  // namespace tvmmp
