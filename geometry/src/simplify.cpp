#include "tvmmp/geometry/simplify.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "closest_on_triangle.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/point_grid.h"

namespace tvmmp::geometry {
namespace {

// The error quadric of a set of planes n.x + d = 0: sum w (n.x + d)^2 = x'Ax + 2b'x + c.
struct Quadric {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // of the cell's vertices, for the mean
  int count = 0;

  void AddPlane(const Eigen::Vector3d& n, double d, double w) {
    A.noalias() += w * n * n.transpose();
    b += w * d * n;
  }
  // The minimiser of the quadric nearest the mean: directions whose eigenvalue is below 1e-3
  // of the largest are left at the mean (a flat cell has one constrained direction, an edge two,
  // a corner three).
  Eigen::Vector3d Representative() const {
    const Eigen::Vector3d mean = sum / count;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
    const Eigen::Vector3d& lambda = es.eigenvalues();
    const double top = lambda.maxCoeff();
    if (!(top > 0)) return mean;
    const Eigen::Vector3d r = -b - A * mean;  // the gradient's negative at the mean, halved
    Eigen::Vector3d x = mean;
    for (int k = 0; k < 3; ++k) {
      if (lambda[k] > 1e-3 * top) x += es.eigenvectors().col(k) * (es.eigenvectors().col(k).dot(r) / lambda[k]);
    }
    return x;
  }
};

struct TriangleHash {
  std::size_t operator()(const std::array<int, 3>& t) const {
    return static_cast<std::size_t>(t[0]) * 1000003u ^ static_cast<std::size_t>(t[1]) * 10007u ^
           static_cast<std::size_t>(t[2]);
  }
};

}  // namespace

ClusteredMesh ClusterVertices(const TriangleMesh& mesh, double cell) {
  if (!(cell > 0) || !std::isfinite(cell))
    throw Error("ClusterVertices: cell " + std::to_string(cell) + " m must be a positive length");
  ClusteredMesh result;
  result.cell = cell;
  const Eigen::Index nv = mesh.vertices.cols();
  if (nv == 0) {
    result.mesh = mesh;
    return result;
  }
  const Eigen::Vector3d lo = mesh.vertices.rowwise().minCoeff();
  const auto cell_of = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d g = ((p - lo) / cell).array().floor();
    return std::array<long long, 3>{static_cast<long long>(g[0]), static_cast<long long>(g[1]),
                                    static_cast<long long>(g[2])};
  };
  std::unordered_map<std::array<long long, 3>, int, CellKeyHash> index;
  std::vector<int> cluster(static_cast<std::size_t>(nv));
  std::vector<Quadric> quadrics;
  std::vector<std::array<long long, 3>> keys;
  for (Eigen::Index i = 0; i < nv; ++i) {
    const std::array<long long, 3> key = cell_of(mesh.vertices.col(i));
    const auto [it, fresh] = index.emplace(key, static_cast<int>(quadrics.size()));
    if (fresh) {
      quadrics.emplace_back();
      keys.push_back(key);
    }
    cluster[static_cast<std::size_t>(i)] = it->second;
    quadrics[static_cast<std::size_t>(it->second)].sum += mesh.vertices.col(i);
    ++quadrics[static_cast<std::size_t>(it->second)].count;
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d p0 = mesh.vertices.col(t[0]);
    const Eigen::Vector3d c = (mesh.vertices.col(t[1]) - p0).cross(mesh.vertices.col(t[2]) - p0);
    const double area2 = c.norm();
    if (!(area2 > 0)) continue;
    const Eigen::Vector3d n = c / area2;
    for (int k = 0; k < 3; ++k)
      quadrics[static_cast<std::size_t>(cluster[static_cast<std::size_t>(t[k])])].AddPlane(n, -n.dot(p0), 0.5 * area2);
  }
  Eigen::Matrix3Xd rep(3, static_cast<Eigen::Index>(quadrics.size()));
  for (std::size_t q = 0; q < quadrics.size(); ++q) {
    Eigen::Vector3d x = quadrics[q].Representative();
    const Eigen::Vector3d cell_lo =
        lo + cell * Eigen::Vector3d(static_cast<double>(keys[q][0]), static_cast<double>(keys[q][1]),
                                    static_cast<double>(keys[q][2]));
    if ((x - cell_lo).minCoeff() < -0.5 * cell || (x - cell_lo).maxCoeff() > 1.5 * cell)
      x = quadrics[q].sum / quadrics[q].count;
    rep.col(static_cast<Eigen::Index>(q)) = x;
  }
  // The copy's triangles, each once, and the triangles at each representative.
  std::unordered_set<std::array<int, 3>, TriangleHash> seen;
  std::vector<std::array<int, 3>> kept_triangles;
  std::vector<std::vector<int>> at(quadrics.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3i c(cluster[static_cast<std::size_t>(t[0])], cluster[static_cast<std::size_t>(t[1])],
                            cluster[static_cast<std::size_t>(t[2])]);
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    // One rotation per triangle, so that (a, b, c), (b, c, a) and (c, a, b) are one key.
    const int m = c[0] < c[1] ? (c[0] < c[2] ? 0 : 2) : (c[1] < c[2] ? 1 : 2);
    const std::array<int, 3> key = {c[m], c[(m + 1) % 3], c[(m + 2) % 3]};
    if (!seen.insert(key).second) continue;
    for (const int v : key) at[static_cast<std::size_t>(v)].push_back(static_cast<int>(kept_triangles.size()));
    kept_triangles.push_back(key);
  }
  // Each dense vertex against the copy's triangles at its cell's representative and the 26
  // around it (where the copy's surface over it is); a vertex stops as soon as it is no farther
  // than the worst so far, which it cannot raise.
  const auto distance_at = [&](int q, const Eigen::Vector3d& p, double best) {
    for (const int t : at[static_cast<std::size_t>(q)]) {
      const Eigen::Vector3d a = rep.col(kept_triangles[t][0]), b = rep.col(kept_triangles[t][1]),
                            c = rep.col(kept_triangles[t][2]);
      const Eigen::Vector3d w = ClosestOnTriangle(p, a, b, c);
      best = std::min(best, (w[0] * a + w[1] * b + w[2] * c - p).norm());
    }
    return best;
  };
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = mesh.vertices.col(i);
    const int own = cluster[static_cast<std::size_t>(i)];
    double d = distance_at(own, p, std::numeric_limits<double>::infinity());
    const std::array<long long, 3> key = keys[static_cast<std::size_t>(own)];
    for (long long dx = -1; dx <= 1 && d > result.vertex_to_copy; ++dx) {
      for (long long dy = -1; dy <= 1 && d > result.vertex_to_copy; ++dy) {
        for (long long dz = -1; dz <= 1 && d > result.vertex_to_copy; ++dz) {
          const auto it = index.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it != index.end() && it->second != own) d = distance_at(it->second, p, d);
        }
      }
    }
    result.vertex_to_copy = std::max(result.vertex_to_copy, d);
  }
  // Only referenced vertices.
  std::vector<int> used(quadrics.size(), -1);
  int kept = 0;
  for (const std::array<int, 3>& t : kept_triangles) {
    Eigen::Vector3i u;
    for (int k = 0; k < 3; ++k) {
      int& n = used[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      if (n < 0) n = kept++;
      u[k] = n;
    }
    result.mesh.triangles.push_back(u);
  }
  result.mesh.vertices.resize(3, kept);
  for (std::size_t q = 0; q < used.size(); ++q) {
    if (used[q] >= 0) result.mesh.vertices.col(used[q]) = rep.col(static_cast<Eigen::Index>(q));
  }
  return result;
}

std::optional<ClusteredMesh> CollisionCopy(const TriangleMesh& mesh, const Surface& surface, int target,
                                           double max_deviation) {
  if (static_cast<int>(mesh.triangles.size()) <= kCollisionCopyAbove) return std::nullopt;
  // A cell of side h meets a surface of area A in about A / h^2 cells, each a vertex of the
  // copy with about two triangles; cells cut by the surface obliquely add more: h = sqrt(2.5 A
  // / target) gives about `target` on a sphere.
  double cell = std::sqrt(2.5 * surface.area() / target);
  for (; cell > 0; cell /= std::sqrt(2.0)) {  // each step about doubles the triangles
    ClusteredMesh c = ClusterVertices(mesh, cell);
    if (c.mesh.triangles.size() > static_cast<std::size_t>(kCollisionCopyAbove)) break;
    if (c.mesh.triangles.empty() || !(c.vertex_to_copy <= max_deviation)) continue;
    c.deviation = c.vertex_to_copy;
    for (Eigen::Index i = 0; i < c.mesh.vertices.cols() && c.deviation <= max_deviation; ++i) {
      const Eigen::Vector3d p = c.mesh.vertices.col(i);
      c.deviation = std::max(c.deviation, (surface.Closest(p).position - p).norm());
    }
    if (c.deviation <= max_deviation) return c;
  }
  return std::nullopt;
}

}  // namespace tvmmp::geometry
