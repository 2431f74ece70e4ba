// The physical contact of a fingertip sphere (metric/spec.md section 9) on the shipped box, cylinder and
// mug against analytic geometry; sharp edges; rays and winding numbers; shells turned outward; the
// convex decomposition covering the solid.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "tvmmp/error.h"
#include "tvmmp/geometry/convex_decomposition.h"
#include "tvmmp/geometry/mesh.h"
#include "tvmmp/geometry/surface.h"
#include "tvmmp/metric/convex_hull.h"

namespace tvmmp::geometry {
namespace {

const std::string kMeshes = std::string(TVMMP_SOURCE_DIR) + "/meshes/";
const Eigen::Vector3d kHalf(0.05, 0.03, 0.02);  // box.obj: 0.10 x 0.06 x 0.04 m, centred
// Mesh files hold single-precision coordinates (assimp): the mesh is the analytic shape to about
// 1e-9 m, normals a few millimetres away to about 1e-6.
constexpr double kPos = 1e-8, kDir = 1e-6;

// The closest point of the analytic box to q (q outside).
Eigen::Vector3d BoxClosest(const Eigen::Vector3d& q) { return q.cwiseMax(-kHalf).cwiseMin(kHalf); }

TEST(SphereContact, OnAFaceTheNormalIsTheFaceNormal) {
  const Surface s(LoadMesh(kMeshes + "box.obj"));
  const double r = 0.005;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    // A centre above the top face, inside its outline: the contact is below it, normal +z.
    const Eigen::Vector3d c(0.9 * kHalf.x() * u(rng), 0.9 * kHalf.y() * u(rng), kHalf.z() + r + 0.002 * u(rng));
    const SphereContact sc = s.Touch(c, r);
    EXPECT_LT((sc.point - BoxClosest(c)).norm(), kPos);
    EXPECT_NEAR(sc.normal.dot(Eigen::Vector3d::UnitZ()), 1.0, kDir);
    EXPECT_NEAR(sc.distance, (c - BoxClosest(c)).norm() - r, kPos);
    EXPECT_TRUE(sc.on_face);
  }
}

TEST(SphereContact, AtAnEdgeOrACornerTheNormalPointsFromTheFeatureToTheCentre) {
  const Surface s(LoadMesh(kMeshes + "box.obj"));
  const double r = 0.005;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  int edges = 0;
  for (int i = 0; i < 2000; ++i) {
    // A centre anywhere around the box at 2 to 8 mm.
    Eigen::Vector3d dir(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d c = BoxClosest(3.0 * kHalf.cwiseProduct(dir.normalized())) +
                              (0.002 + 0.006 * std::abs(n01(rng)) / 3) * dir.normalized();
    const Eigen::Vector3d p = BoxClosest(c);
    const SphereContact sc = s.Touch(c, r);
    EXPECT_LT((sc.point - p).norm(), kPos) << c.transpose();
    EXPECT_LT((sc.normal - (c - p).normalized()).norm(), kDir) << c.transpose();
    // On an edge or a corner (two or three coordinates clamped) the physical normal is not any
    // face's normal, nor the smooth normal there.
    const int clamped = (c.array().abs() > kHalf.array()).count();
    if (clamped >= 2) {
      ++edges;
      EXPECT_FALSE(sc.on_face);
      const SurfacePoint sp = s.Closest(c);
      EXPECT_LT(sc.normal.dot(sp.face_normal), 1.0 - 1e-6);
    }
  }
  EXPECT_GT(edges, 100);
}

TEST(SphereContact, OnTheCylindersRimAndSide) {
  const Surface s(LoadMesh(kMeshes + "cylinder.obj"));  // radius 0.04 (64 sides), height 0.12
  const double r = 0.005;
  // Beside the rim, 45 degrees up and out: the contact is on the rim, the normal along 45 degrees.
  const Eigen::Vector3d rim(0.04, 0.0, 0.06);
  const Eigen::Vector3d c = rim + (r + 0.001) * Eigen::Vector3d(1, 0, 1).normalized();
  const SphereContact sc = s.Touch(c, r);
  EXPECT_LT((sc.point - rim).norm(), kPos);
  EXPECT_NEAR(sc.normal.dot(Eigen::Vector3d(1, 0, 1).normalized()), 1.0, kDir);
  EXPECT_NEAR(sc.distance, 0.001, kPos);
  EXPECT_LT(s.SharpEdgeDistance(sc.point, 0.01), kPos);  // the rim is a sharp edge
  // Halfway up the side, the face normal of the 64-gon (not the smooth normal of the cylinder).
  const SphereContact side = s.Touch(Eigen::Vector3d(0.05, 0.0005, 0.0), r);
  EXPECT_TRUE(side.on_face);
  EXPECT_NEAR(side.normal.dot(s.Closest(Eigen::Vector3d(0.05, 0.0005, 0.0)).face_normal), 1.0, kDir);
  EXPECT_TRUE(std::isinf(s.SharpEdgeDistance(side.point, 0.02)));  // the side edges (5.6 degrees) are not sharp
}

TEST(SharpEdges, TheBoxHasItsTwelveAndTheBallNone) {
  const Surface box(LoadMesh(kMeshes + "box.obj"));
  EXPECT_EQ(box.sharp_edges().size(), 12u);  // the diagonals of its faces are flat
  EXPECT_NEAR(box.SharpEdgeDistance(Eigen::Vector3d(0.0, 0.0, 0.02), 0.05), 0.03,
              kPos);  // the top face centre: the long edges
  EXPECT_TRUE(std::isinf(box.SharpEdgeDistance(Eigen::Vector3d(0.0, 0.0, 0.02), 0.01)));
  const Surface ball(LoadMesh(kMeshes + "ball.obj"));
  EXPECT_TRUE(ball.sharp_edges().empty());
}

// A cube of side `side` centred at the origin, each face an n x n grid of squares split into
// triangles, outward; the vertices inside a face (not on the cube's edges) moved along the face
// normal by a uniform +-noise, as a scan's are: creases between neighbouring facets, straight
// real edges.
TriangleMesh NoisyCube(double side, int n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::map<std::array<int, 3>, int> index;
  TriangleMesh m;
  std::vector<Eigen::Vector3d> v;
  auto vertex = [&](std::array<int, 3> ijk) {
    const auto it = index.find(ijk);
    if (it != index.end()) return it->second;
    Eigen::Vector3d p;
    int on_boundary = 0;
    for (int k = 0; k < 3; ++k) {
      p[k] = side * (static_cast<double>(ijk[k]) / n - 0.5);
      on_boundary += ijk[k] == 0 || ijk[k] == n;
    }
    if (on_boundary == 1) {  // inside a face: noise along its normal
      for (int k = 0; k < 3; ++k) {
        if (ijk[k] == 0 || ijk[k] == n) p[k] += noise * u(rng);
      }
    }
    v.push_back(p);
    return index[ijk] = static_cast<int>(v.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int end = 0; end <= 1; ++end) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          std::array<int, 3> c[4];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            c[k][axis] = end * n;
            c[k][a] = i + di[k];
            c[k][b] = j + dj[k];
          }
          int q[4];
          for (int k = 0; k < 4; ++k) q[k] = vertex(c[k]);
          // (a, b, axis) is right-handed: counter-clockwise in (a, b) faces +axis.
          if (end == 1) {
            m.triangles.emplace_back(q[0], q[1], q[2]);
            m.triangles.emplace_back(q[0], q[2], q[3]);
          } else {
            m.triangles.emplace_back(q[0], q[2], q[1]);
            m.triangles.emplace_back(q[0], q[3], q[2]);
          }
        }
      }
    }
  }
  m.vertices.resize(3, static_cast<int>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<int>(i)) = v[i];
  return m;
}

// Sharp edges at the fingertip's scale: on a scan-like cube of 1 mm facets whose creases reach
// past 20 degrees, the rule of the edge's two triangles alone flags creases all over the faces;
// judged over the 3 mm contact patch, only the cube's real edges (and creases within a patch of
// them) stay sharp, and every point of a real edge is on or next to a sharp edge.
TEST(SharpEdges, ANoisyScanKeepsItsFacesAndItsRealEdges) {
  const double side = 0.04, margin = 0.004;
  const TriangleMesh cube = NoisyCube(side, 40, 0.00025, 7);
  const Surface facets(cube, 0.0), patch(cube);
  // The band within the margin of the 12 real edges: 1 - ((side - 2 margin) / side)^2 = 0.36.
  const double band = 1.0 - std::pow((side - 2 * margin) / side, 2);
  EXPECT_GT(facets.AreaNearSharpEdges(margin), 0.8) << "facet rule";  // the creases are everywhere
  RecordProperty("facet_rule", std::to_string(facets.AreaNearSharpEdges(margin)));
  RecordProperty("patch_rule", std::to_string(patch.AreaNearSharpEdges(margin)));
  const double kept = patch.AreaNearSharpEdges(margin);
  EXPECT_GT(kept, band - 0.02);
  // Creases up to a patch from a real edge may join it (their patches straddle it): at most the
  // band of margin + patch radius.
  EXPECT_LT(kept, 1.0 - std::pow((side - 2 * (margin + kContactPatchRadius)) / side, 2));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 200; ++i) {  // points on the 4 vertical edges and the 4 top ones
    const double t = side * u(rng);
    const double sx = i % 2 ? 0.5 : -0.5, sy = (i / 2) % 2 ? 0.5 : -0.5;
    const Eigen::Vector3d p =
        i % 8 < 4 ? Eigen::Vector3d(sx * side, sy * side, t) : Eigen::Vector3d(t, sy * side, 0.5 * side);
    EXPECT_LT(patch.SharpEdgeDistance(p, 0.01), 1.5e-3) << p.transpose();
  }
  // The patch normal on a face is the face's within the noise's averaging.
  const SphereContact sc = patch.Touch(Eigen::Vector3d(0.003, -0.004, 0.5 * side + 0.006), 0.005);
  EXPECT_GT(patch.PatchNormal(sc.point, sc.triangle, kContactPatchRadius).dot(Eigen::Vector3d::UnitZ()),
            std::cos(0.05));
  EXPECT_THROW(Surface(cube, -1.0), Error);
  EXPECT_THROW(Surface(cube, std::nan("")), Error);
}

// A closed cylinder of `radius` and `length` along z, `around` segments and `rings` rings on its
// side, each side vertex moved radially by a uniform +-noise (as a scan's are), flat caps.
TriangleMesh NoisyCylinder(double radius, double length, int around, int rings, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TriangleMesh m;
  std::vector<Eigen::Vector3d> v;
  for (int j = 0; j <= rings; ++j) {
    for (int i = 0; i < around; ++i) {
      const double phi = 2.0 * M_PI * i / around;
      const double rho = radius + (j == 0 || j == rings ? 0.0 : noise * u(rng));
      v.emplace_back(rho * std::cos(phi), rho * std::sin(phi), length * (static_cast<double>(j) / rings - 0.5));
    }
  }
  const int bottom = static_cast<int>(v.size()), top = bottom + 1;
  v.emplace_back(0.0, 0.0, -0.5 * length);
  v.emplace_back(0.0, 0.0, 0.5 * length);
  auto at = [&](int i, int j) { return j * around + (i % around); };
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < around; ++i) {
      m.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  for (int i = 0; i < around; ++i) {
    m.triangles.emplace_back(bottom, at(i + 1, 0), at(i, 0));
    m.triangles.emplace_back(top, at(i, rings), at(i + 1, rings));
  }
  m.vertices.resize(3, static_cast<int>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) m.vertices.col(static_cast<int>(i)) = v[i];
  return m;
}

// A marker-sized scan (radius 10 mm, 1 mm facets, 0.2 mm of noise): single facets meet at more
// than 20 degrees all over its side, and over a 3 mm patch the side still turns by 15 degrees
// with the curvature alone, so that the noise takes a third of the side past 20 (0.33 without
// the bend test). The side is a bend, not an edge: most of it keeps its surface (0.12), and the
// rims of its caps stay sharp.
TEST(SharpEdges, ACurvedScanIsABendNotAnEdge) {
  const double radius = 0.01, length = 0.08, margin = 0.004;
  const TriangleMesh marker = NoisyCylinder(radius, length, 63, 80, 0.0002, 3);
  const Surface facets(marker, 0.0), patch(marker);
  const auto side_near = [&](const Surface& s) {  // the side's share within the margin, away from the rims
    std::mt19937_64 rng(9);
    int side = 0, near = 0;
    for (const SurfacePoint& p : s.Sample(20000, rng)) {
      if (std::abs(p.position.z()) > 0.5 * length - 2 * margin) continue;
      ++side;
      near += std::isfinite(s.SharpEdgeDistance(p.position, margin)) ? 1 : 0;
    }
    return static_cast<double>(near) / side;
  };
  EXPECT_GT(side_near(facets), 0.5) << "facet rule";
  RecordProperty("facet_rule", std::to_string(side_near(facets)));
  RecordProperty("patch_rule", std::to_string(side_near(patch)));
  EXPECT_LT(side_near(patch), 0.2);
  for (int i = 0; i < 24; ++i) {  // the rims
    const double phi = 2.0 * M_PI * (i + 0.5) / 24;
    const Eigen::Vector3d p(radius * std::cos(phi), radius * std::sin(phi), (i % 2 ? 0.5 : -0.5) * length);
    EXPECT_LT(patch.SharpEdgeDistance(p, 0.01), 1.0e-3) << p.transpose();
  }
}

// A 2 mm plate of scanned faces: a 3 mm patch around a crease of its top face reaches the bottom
// face, whose normals are not the top's side of that crease. Only the plate's real edges stay
// sharp.
TEST(SharpEdges, AThinWallsOtherFaceIsNotASideOfAnEdge) {
  const double side = 0.04, thickness = 0.002, margin = 0.004, noise = 0.00025;
  TriangleMesh plate = NoisyCube(side, 40, 0.0, 1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < plate.vertices.cols(); ++i) {
    Eigen::Ref<Eigen::Vector3d> p = plate.vertices.col(i);
    const bool inside_face = std::abs(std::abs(p.z()) - 0.5 * side) < 1e-12 && std::abs(p.x()) < 0.5 * side - 1e-9 &&
                             std::abs(p.y()) < 0.5 * side - 1e-9;
    p.z() *= thickness / side;
    if (inside_face) p.z() += noise * u(rng);
  }
  const Surface patch(plate);
  // The faces' share within the margin of the plate's outline: 1 - ((side - 2 margin) / side)^2.
  std::mt19937_64 rng64(2);
  int faces = 0, near = 0;
  for (const SurfacePoint& p : patch.Sample(20000, rng64)) {
    if (std::abs(p.face_normal.z()) < 0.5) continue;
    ++faces;
    near += std::isfinite(patch.SharpEdgeDistance(p.position, margin)) ? 1 : 0;
  }
  const double band = 1.0 - std::pow((side - 2 * margin) / side, 2);
  RecordProperty("faces_near", std::to_string(static_cast<double>(near) / faces));
  EXPECT_GT(static_cast<double>(near) / faces, band - 0.03);
  EXPECT_LT(static_cast<double>(near) / faces, 1.0 - std::pow((side - 2 * (margin + kContactPatchRadius)) / side, 2));
  EXPECT_LT(patch.SharpEdgeDistance(Eigen::Vector3d(0.5 * side, 0.0, 0.5 * thickness), 0.01), 1.0e-3);
}

TEST(Surface, RaysWithinAndWinding) {
  const Surface box(LoadMesh(kMeshes + "box.obj"));
  EXPECT_NEAR(box.Ray(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitX(), 1.0), 0.05, kPos);
  EXPECT_NEAR(box.Ray(Eigen::Vector3d(-1, 0.01, 0.005), Eigen::Vector3d::UnitX(), 2.0), 0.95, kPos);
  EXPECT_TRUE(std::isinf(box.Ray(Eigen::Vector3d(-1, 0.5, 0), Eigen::Vector3d::UnitX(), 2.0)));
  EXPECT_TRUE(box.Within(Eigen::Vector3d(0.055, 0, 0), 0.0051));
  EXPECT_FALSE(box.Within(Eigen::Vector3d(0.055, 0, 0), 0.0049));
  EXPECT_EQ(box.Winding(Eigen::Vector3d(0.01, 0.01, 0.01)), 1);
  EXPECT_EQ(box.Winding(Eigen::Vector3d(0.06, 0.0, 0.0)), 0);
  // The mug: its handle is a second shell sunk into the wall (winding 2 where they overlap).
  const Surface mug(LoadMesh(kMeshes + "mug.obj"));
  EXPECT_EQ(mug.Winding(Eigen::Vector3d(0.0, 0.0, 0.05)), 0);     // the cavity
  EXPECT_EQ(mug.Winding(Eigen::Vector3d(0.0, 0.0, 0.004)), 1);    // the bottom
  EXPECT_EQ(mug.Winding(Eigen::Vector3d(0.0935, 0.0, 0.05)), 1);  // the handle
  EXPECT_EQ(mug.Winding(Eigen::Vector3d(0.0375, 0.0, 0.05)), 2);  // handle inside the wall
}

TEST(OrientShells, AShellWoundInsideOutIsTurnedAndACavityIsLeft) {
  const TriangleMesh box = LoadMesh(kMeshes + "box.obj");
  auto shifted = [&](const Eigen::Vector3d& d, double scale, bool flip) {
    TriangleMesh m = box;
    m.vertices = (scale * m.vertices).colwise() + d;
    if (flip) {
      for (Eigen::Vector3i& t : m.triangles) std::swap(t[1], t[2]);
    }
    return m;
  };
  auto join = [](const TriangleMesh& a, const TriangleMesh& b) {
    TriangleMesh m = a;
    const int n = static_cast<int>(a.vertices.cols());
    m.vertices.conservativeResize(3, n + b.vertices.cols());
    m.vertices.rightCols(b.vertices.cols()) = b.vertices;
    for (const Eigen::Vector3i& t : b.triangles) m.triangles.push_back(t.array() + n);
    return m;
  };
  // Two boxes side by side, the second inside out: it is turned.
  TriangleMesh two = join(box, shifted(Eigen::Vector3d(0.2, 0, 0), 1.0, true));
  EXPECT_EQ(OrientShells(&two), 1);
  EXPECT_NEAR(Analyze(two).volume, 2 * 0.1 * 0.06 * 0.04, 1e-10);
  EXPECT_EQ(OrientShells(&two), 0);
  // A box with a half-size cavity (the inner shell inward): nothing to turn.
  TriangleMesh hollow = join(box, shifted(Eigen::Vector3d::Zero(), 0.5, true));
  EXPECT_EQ(OrientShells(&hollow), 0);
  EXPECT_NEAR(Analyze(hollow).volume, (1 - 0.125) * 0.1 * 0.06 * 0.04, 1e-10);
}

// The decomposition of the mug covers it: points inside the solid are inside some piece, and
// points on the pieces' hulls are within the reported excess of the solid.
TEST(ConvexDecomposition, CoversTheMugAndStaysNearIt) {
  const Surface mug(LoadMesh(kMeshes + "mug.obj"));
  const ConvexDecomposition d = DecomposeConvex(mug);
  EXPECT_FALSE(d.convex);
  EXPECT_GT(d.pieces.size(), 8u);
  EXPECT_LE(d.pieces.size(), 256u);
  EXPECT_LT(d.excess, 1e-3);
  std::vector<ConvexHull> hulls;
  for (const Eigen::Matrix3Xd& p : d.pieces) hulls.push_back(ComputeConvexHull(p));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-0.04, 0.0955), uy(-0.04, 0.04), uz(0.0, 0.1);
  int inside = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    if (!mug.Inside(x) || mug.Within(x, 1e-5)) continue;
    ++inside;
    bool covered = false;
    for (const ConvexHull& h : hulls) {
      bool in = true;
      for (const HullFacet& f : h.facets) in = in && f.normal.dot(x) <= f.offset + 1e-9;
      covered = covered || in;
    }
    EXPECT_TRUE(covered) << x.transpose();
  }
  EXPECT_GT(inside, 100);
  // Hull vertices of the pieces lie on or in the solid (within the excess).
  for (const Eigen::Matrix3Xd& p : d.pieces) {
    for (Eigen::Index k = 0; k < p.cols(); ++k) {
      const Eigen::Vector3d x = p.col(k);
      if (!mug.Inside(x)) {
        EXPECT_LT((x - mug.Closest(x).position).norm(), d.excess + 1e-9);
      }
    }
  }
  // A convex object is one piece.
  const ConvexDecomposition box = DecomposeConvex(Surface(LoadMesh(kMeshes + "box.obj")));
  EXPECT_TRUE(box.convex);
  EXPECT_EQ(box.pieces.size(), 1u);
}

}  // namespace
}  // namespace tvmmp::geometry
