// The collision copy of a dense mesh: vertex clustering with quadric representatives and the
// bound on how far the copy strays, checked against brute force.
#include "tvmmp/geometry/simplify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tvmmp/error.h"
#include "tvmmp/geometry/shape_mesh.h"
#include "tvmmp/geometry/surface.h"

namespace tvmmp::geometry {
namespace {

TriangleMesh Sphere(double radius, int segments) {
  LinkShape s;
  s.type = LinkShape::Type::kSphere;
  s.radius = radius;
  return ShapeMesh(s, segments);
}

// A cube of side `side` whose faces are n x n grids of squares, each two triangles, outward.
TriangleMesh GridCube(double side, int n) {
  TriangleMesh m;
  std::vector<Eigen::Vector3d> v;
  const auto face = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
    const int base = static_cast<int>(v.size());
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) v.push_back(origin + (side * i / n) * u + (side * j / n) * w);
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const int a = base + i * (n + 1) + j, b = a + (n + 1), c = b + 1, d = a + 1;
        m.triangles.emplace_back(a, b, c);
        m.triangles.emplace_back(a, c, d);
      }
    }
  };
  const double h = 0.5 * side;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  face({-h, -h, -h}, Y, X);  // -z
  face({-h, -h, h}, X, Y);   // +z
  face({-h, -h, -h}, X, Z);  // -y
  face({-h, h, -h}, Z, X);   // +y
  face({-h, -h, -h}, Z, Y);  // -x
  face({h, -h, -h}, Y, Z);   // +x
  m.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  return m;
}

double DistanceToSoup(const TriangleMesh& soup, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : soup.triangles) {
    const Eigen::Vector3d a = soup.vertices.col(t[0]), b = soup.vertices.col(t[1]), c = soup.vertices.col(t[2]);
    // Dense sampling of the triangle is enough here: the test wants an independent estimate.
    for (int i = 0; i <= 8; ++i) {
      for (int j = 0; i + j <= 8; ++j)
        best = std::min(best, (a + (b - a) * (i / 8.0) + (c - a) * (j / 8.0) - p).norm());
    }
  }
  return best;
}

TEST(ClusterVertices, TheBoundHoldsAgainstBruteForce) {
  const TriangleMesh dense = Sphere(0.05, 128);
  const ClusteredMesh c = ClusterVertices(dense, 0.006);
  ASSERT_GT(c.mesh.triangles.size(), 100u);
  EXPECT_LT(c.mesh.triangles.size(), dense.triangles.size() / 4);
  std::mt19937_64 rng(1);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Index i = std::uniform_int_distribution<Eigen::Index>(0, dense.vertices.cols() - 1)(rng);
    worst = std::max(worst, DistanceToSoup(c.mesh, dense.vertices.col(i)));
  }
  // The sampled brute force overestimates by at most an eighth of a copy triangle's span.
  EXPECT_LE(worst, c.vertex_to_copy + 0.006 / 8 * 2) << "bound " << c.vertex_to_copy;
  EXPECT_GT(c.vertex_to_copy, 0.0);
  // A 6 mm grid on a 5 cm sphere: chords sag by about h^2 / (8 r) < 0.2 mm.
  EXPECT_LT(c.vertex_to_copy, 0.3e-3);
}

TEST(ClusterVertices, QuadricsKeepACubesEdgesAndCorners) {
  const TriangleMesh dense = GridCube(0.06, 60);           // 1 mm squares
  const ClusteredMesh c = ClusterVertices(dense, 0.0043);  // cells not aligned with the faces
  EXPECT_LT(c.mesh.triangles.size(), dense.triangles.size() / 10);
  // Every representative on the cube's surface and the surface still reaching its corners.
  double off = 0, corner = 0;
  for (Eigen::Index i = 0; i < c.mesh.vertices.cols(); ++i)
    off = std::max(off, 0.03 - c.mesh.vertices.col(i).cwiseAbs().maxCoeff());
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d x(k & 1 ? 0.03 : -0.03, k & 2 ? 0.03 : -0.03, k & 4 ? 0.03 : -0.03);
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < c.mesh.vertices.cols(); ++i)
      nearest = std::min(nearest, (c.mesh.vertices.col(i) - x).norm());
    corner = std::max(corner, nearest);
  }
  EXPECT_LT(off, 1e-9);
  EXPECT_LT(corner, 1e-9);
  EXPECT_LT(c.vertex_to_copy, 1e-9);
}

TEST(CollisionCopy, OnlyForDenseMeshesAndWithinItsDeviation) {
  const TriangleMesh small = Sphere(0.05, 64);
  ASSERT_LE(static_cast<int>(small.triangles.size()), kCollisionCopyAbove);
  EXPECT_FALSE(CollisionCopy(small, Surface(small, 0.0)).has_value());
  const TriangleMesh dense = Sphere(0.05, 320);  // about 200,000 triangles
  ASSERT_GT(static_cast<int>(dense.triangles.size()), kCollisionCopyAbove);
  const Surface surface(dense, 0.0);
  const std::optional<ClusteredMesh> copy = CollisionCopy(dense, surface);
  ASSERT_TRUE(copy.has_value());
  EXPECT_LE(copy->deviation, kCollisionCopyDeviation);
  EXPECT_GE(copy->deviation, copy->vertex_to_copy);
  EXPECT_LT(static_cast<int>(copy->mesh.triangles.size()), 2 * kCollisionCopyTriangles);
  // Asked for a closer copy than any of at most kCollisionCopyAbove triangles can be: none.
  EXPECT_FALSE(CollisionCopy(dense, surface, kCollisionCopyTriangles, 1e-9).has_value());
  EXPECT_THROW(ClusterVertices(dense, 0.0), Error);
}

TEST(LoadMesh, MoreTrianglesThanTheLimitAreRefusedWithTheCount) {
  MeshLoadOptions o;
  o.max_triangles = 100;
  try {
    (void)LoadMesh(std::string(TVMMP_SOURCE_DIR) + "/meshes/ball.obj", o);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ball.obj: more than 100 triangles"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvmmp::geometry
