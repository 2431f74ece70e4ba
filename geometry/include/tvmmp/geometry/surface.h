// Surface queries on an object mesh: seeded area-weighted sampling of points with outward
// normals, the closest surface point to a query, and smooth normals (angle-weighted vertex
// normals interpolated across each face) next to the face normals.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "tvmmp/geometry/mesh.h"

namespace tvmmp::geometry {

struct SurfacePoint {
  Eigen::Vector3d position;     ///< [m]
  Eigen::Vector3d face_normal;  ///< unit, outward, of the triangle
  Eigen::Vector3d normal;       ///< unit, outward, smooth (interpolated)
  int triangle = -1;
  Eigen::Vector3d barycentric;  ///< weights of the triangle's vertices
};

class Surface {
 public:
  /// `mesh` must be closed and consistently oriented (Analyze()); an inward-oriented mesh is
  /// turned outward. Throws tvmmp::Error otherwise.
  explicit Surface(const TriangleMesh& mesh);

  /// `n` points, area-weighted, reproducible for a given generator state.
  std::vector<SurfacePoint> Sample(int n, std::mt19937_64& rng) const;
  /// The closest point of the surface to q (exact: a branch-and-bound search of a bounding-box
  /// tree over the triangles, the nearer box first).
  SurfacePoint Closest(const Eigen::Vector3d& q) const;
  /// The same by testing every triangle (the reference for tests).
  SurfacePoint ClosestBruteForce(const Eigen::Vector3d& q) const;
  /// The point of triangle t with barycentric weights w, with both normals.
  SurfacePoint At(int t, const Eigen::Vector3d& w) const;

  const TriangleMesh& mesh() const { return mesh_; }
  double area() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

 private:
  TriangleMesh mesh_;
  Eigen::Matrix3Xd face_normals_, vertex_normals_;
  std::vector<double> cumulative_;  // cumulative triangle areas
  // Bounding-box tree over the triangles: a leaf holds order_[first, first + count); an inner
  // node (count = 0) has children `first` and `second`.
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int first = 0, second = 0, count = 0;
  };
  std::vector<Node> nodes_;
  std::vector<int> order_;
  int Build(int begin, int end);
};

}  // namespace tvmmp::geometry
