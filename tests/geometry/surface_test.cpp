// Surface queries on the shipped ball against the analytic sphere.
#include "tvmmp/geometry/surface.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tvmmp/error.h"

namespace tvmmp::geometry {
namespace {

const std::string kMeshes = std::string(TVMMP_SOURCE_DIR) + "/meshes/";
constexpr double kR = 0.1;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(Surface, SamplesLieOnTheBallWithOutwardNormals) {
  const Surface s(LoadMesh(kMeshes + "ball.obj"));
  std::mt19937_64 rng(42), again(42);
  const auto pts = s.Sample(2000, rng);
  ASSERT_EQ(pts.size(), 2000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double worst_smooth = 0.0, worst_face = 0.0;
  for (const SurfacePoint& p : pts) {
    EXPECT_NEAR(p.position.norm(), kR, 1e-4);  // chord sag of the tessellation
    worst_smooth = std::max(worst_smooth, AngleDeg(p.normal, p.position));
    worst_face = std::max(worst_face, AngleDeg(p.face_normal, p.position));
    mean += p.position / 2000.0;
  }
  EXPECT_LT(worst_smooth, 0.1);  // a fraction of a degree
  EXPECT_LT(worst_smooth, worst_face);
  EXPECT_LT(mean.norm(), 0.01);  // area-weighted: no side favoured
  // Seeded: the same generator state gives the same points.
  EXPECT_TRUE(s.Sample(2000, again)[1999].position.isApprox(pts[1999].position));
}

TEST(Surface, ClosestPointMatchesTheSphere) {
  const Surface s(LoadMesh(kMeshes + "ball.obj"));
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(0.3, 0.1, 0.2), Eigen::Vector3d(0.01, -0.02, 0.03), Eigen::Vector3d(-0.05, 0.2, -0.4)}) {
    // The polyhedron's closest point may slide along a face by up to an edge (3.8 mm) from the
    // sphere's, but its distance is the sphere's within the chord sag, and its smooth normal is
    // the sphere's normal there within a fraction of a degree.
    const SurfacePoint p = s.Closest(q);
    EXPECT_NEAR((q - p.position).norm(), std::abs(q.norm() - kR), 1e-4) << q.transpose();
    EXPECT_LT((p.position - kR * q.normalized()).norm(), 4e-3) << q.transpose();
    EXPECT_LT(AngleDeg(p.normal, p.position), 0.1) << q.transpose();
  }
}

// The tree search is exact: the same triangle and point as testing every triangle, for queries
// inside, on and far outside each shipped object, and at the mug's concave handle.
TEST(Surface, TreeSearchEqualsTheBruteForceScan) {
  for (const char* name : {"ball.obj", "box.obj", "cylinder.obj", "mug.obj", "ycb/banana.obj"}) {
    const Surface s(LoadMesh(kMeshes + name));
    const Eigen::Vector3d lo = s.mesh().vertices.rowwise().minCoeff(), hi = s.mesh().vertices.rowwise().maxCoeff();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (int i = 0; i < 400; ++i) {
      Eigen::Vector3d q;
      for (int k = 0; k < 3; ++k) q[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
      if (i % 4 == 0) q = s.mesh().vertices.col(i % s.mesh().vertices.cols());  // on a vertex: ties
      const SurfacePoint a = s.Closest(q), b = s.ClosestBruteForce(q);
      EXPECT_EQ(a.triangle, b.triangle) << name << " query " << i;
      EXPECT_LT((a.position - b.position).norm(), 1e-15) << name << " query " << i;
    }
  }
}

// Within(q, d) is "the brute-force scan's distance is below d", on a YCB scan (16,384 small
// triangles, where the per-triangle box test prunes most) and the shipped mug, for points near
// and far; distances within 1e-12 of d are left out (either answer is right there).
TEST(Surface, WithinEqualsTheBruteForceDistance) {
  for (const std::string& path : {kMeshes + "ycb/banana.obj", kMeshes + "mug.obj"}) {
    const Surface s(LoadMesh(path));
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> gap(-0.01, 0.03), d(0.0, 0.02);
    int near = 0, checked = 0;
    for (const SurfacePoint& p : s.Sample(300, rng)) {
      const Eigen::Vector3d q = p.position + gap(rng) * p.face_normal;
      const double exact = (s.ClosestBruteForce(q).position - q).norm(), r = d(rng);
      if (std::abs(exact - r) < 1e-12) continue;
      EXPECT_EQ(s.Within(q, r), exact < r) << path << " at " << q.transpose() << ", d " << r;
      near += exact < r;
      ++checked;
    }
    EXPECT_GT(near, 50) << path;
    EXPECT_LT(near, checked - 50) << path;
  }
}

TEST(Surface, OpenMeshIsRefused) {
  TriangleMesh m = LoadMesh(kMeshes + "box.obj");
  m.triangles.pop_back();
  EXPECT_THROW(Surface{m}, Error);
}

}  // namespace
}  // namespace tvmmp::geometry
