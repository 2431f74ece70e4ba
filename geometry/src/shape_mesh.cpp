#include "tvmmp/geometry/shape_mesh.h"

#include <cmath>
#include <vector>

#include "tvmmp/error.h"

namespace tvmmp::geometry {

namespace {

// A surface of revolution about z through the profile points (r, z), bottom to top; rings of
// radius 0 become poles.
TriangleMesh Revolve(const std::vector<Eigen::Vector2d>& profile, int segments) {
  TriangleMesh m;
  std::vector<std::vector<int>> ring(profile.size());
  std::vector<Eigen::Vector3d> v;
  for (size_t k = 0; k < profile.size(); ++k) {
    const double r = profile[k].x(), z = profile[k].y();
    if (r <= 0.0) {
      ring[k].assign(segments, static_cast<int>(v.size()));
      v.emplace_back(0.0, 0.0, z);
      continue;
    }
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * M_PI * s / segments;
      ring[k].push_back(static_cast<int>(v.size()));
      v.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  for (size_t k = 0; k + 1 < profile.size(); ++k) {
    for (int s = 0; s < segments; ++s) {
      const int t = (s + 1) % segments;
      const int a = ring[k][s], b = ring[k][t], c = ring[k + 1][t], d = ring[k + 1][s];
      if (a != b) m.triangles.emplace_back(a, b, c);
      if (c != d) m.triangles.emplace_back(a, c, d);
    }
  }
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

// Quarter circle of radius r about (0, z0), from the pole (`up`: the top one) to the equator.
void Cap(double r, double z0, bool up, int steps, std::vector<Eigen::Vector2d>* profile) {
  for (int i = 0; i <= steps; ++i) {
    const double a = 0.5 * M_PI * (up ? static_cast<double>(i) / steps : 1.0 - static_cast<double>(i) / steps);
    const bool pole = i == (up ? steps : 0);
    profile->emplace_back(pole ? 0.0 : r * std::cos(a), up ? z0 + r * std::sin(a) : z0 - r * std::sin(a));
  }
}

}  // namespace

TriangleMesh ShapeMesh(const LinkShape& s, int segments) {
  if (segments < 3) throw Error("ShapeMesh: segments " + std::to_string(segments) + " must be at least 3");
  const int steps = std::max(2, segments / 4);
  std::vector<Eigen::Vector2d> profile;
  switch (s.type) {
    case LinkShape::Type::kSphere:
      Cap(s.radius, 0.0, false, steps, &profile);  // bottom pole to the equator
      profile.pop_back();
      Cap(s.radius, 0.0, true, steps, &profile);  // equator to the top pole
      return Revolve(profile, segments);
    case LinkShape::Type::kCapsule:
      Cap(s.radius, -0.5 * s.length, false, steps, &profile);
      Cap(s.radius, 0.5 * s.length, true, steps, &profile);
      return Revolve(profile, segments);
    case LinkShape::Type::kCylinder:
      profile = {
          {0.0, -0.5 * s.length}, {s.radius, -0.5 * s.length}, {s.radius, 0.5 * s.length}, {0.0, 0.5 * s.length}};
      return Revolve(profile, segments);
    case LinkShape::Type::kBox: {
      TriangleMesh m;
      m.vertices.resize(3, 8);
      for (int k = 0; k < 8; ++k) {
        m.vertices.col(k) = 0.5 * Eigen::Vector3d(k & 1 ? s.size.x() : -s.size.x(), k & 2 ? s.size.y() : -s.size.y(),
                                                  k & 4 ? s.size.z() : -s.size.z());
      }
      // Faces -x, +x, -y, +y, -z, +z, each as two triangles, outward.
      const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
      for (const auto& q : quads) {
        m.triangles.emplace_back(q[0], q[1], q[2]);
        m.triangles.emplace_back(q[0], q[2], q[3]);
      }
      return m;
    }
    case LinkShape::Type::kMesh:
      return s.mesh;
  }
  return {};
}

void AppendMesh(const TriangleMesh& part, const Eigen::Isometry3d& pose, TriangleMesh* mesh) {
  const int offset = static_cast<int>(mesh->vertices.cols());
  mesh->vertices.conservativeResize(3, offset + part.vertices.cols());
  mesh->vertices.rightCols(part.vertices.cols()) = pose * part.vertices;
  for (const Eigen::Vector3i& t : part.triangles) mesh->triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

}  // namespace tvmmp::geometry
