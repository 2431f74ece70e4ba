// Ray-triangle intersection (Moller and Trumbore, 1997), shared by the surface queries, the shell
// orientation and the convex decomposition. Internal to tvmmp::geometry.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace tvmmp::geometry {

/// Whether the ray origin + t dir (t > 0) crosses triangle (a, b, c); *t gets the parameter.
/// `dir` need not be unit (t is then in its units: 0..1 along a segment from origin to origin +
/// dir). Rays in the triangle's plane do not cross it.
inline bool RayCrossesTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c, double* t) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = dir.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const Eigen::Vector3d s = origin - a;
  const double u = s.dot(p) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = dir.dot(q) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  *t = e2.dot(q) / det;
  return *t > 0.0;
}

}  // namespace tvmmp::geometry
