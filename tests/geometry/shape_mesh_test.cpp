// Tessellated collision shapes (scene export): closed, outward, and close to the exact volume.
#include "tvmmp/geometry/shape_mesh.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tvmmp/error.h"

namespace tvmmp::geometry {
namespace {

LinkShape Shape(LinkShape::Type type, double radius, double length,
                const Eigen::Vector3d& size = Eigen::Vector3d::Zero()) {
  LinkShape s;
  s.type = type;
  s.radius = radius;
  s.length = length;
  s.size = size;
  return s;
}

void ExpectClosedWithVolume(const TriangleMesh& m, double exact, double rel) {
  const MeshProperties p = Analyze(m);
  EXPECT_TRUE(p.closed);
  EXPECT_TRUE(p.oriented);
  EXPECT_TRUE(p.outward);
  EXPECT_LE(p.volume, exact * (1 + 1e-12)) << "an inscribed polyhedron";
  EXPECT_GE(p.volume, exact * (1 - rel));
}

TEST(ShapeMesh, PrimitivesAreClosedOutwardAndNearTheirVolume) {
  const double r = 0.01, l = 0.05;
  ExpectClosedWithVolume(ShapeMesh(Shape(LinkShape::Type::kSphere, r, 0), 32), 4.0 / 3.0 * M_PI * r * r * r, 0.03);
  ExpectClosedWithVolume(ShapeMesh(Shape(LinkShape::Type::kCapsule, r, l), 32),
                         M_PI * r * r * l + 4.0 / 3.0 * M_PI * r * r * r, 0.03);
  ExpectClosedWithVolume(ShapeMesh(Shape(LinkShape::Type::kCylinder, r, l), 32), M_PI * r * r * l, 0.01);
  ExpectClosedWithVolume(ShapeMesh(Shape(LinkShape::Type::kBox, 0, 0, {0.01, 0.02, 0.03})), 6e-6, 1e-12);
  // Coarser tessellations are further inside.
  EXPECT_LT(Analyze(ShapeMesh(Shape(LinkShape::Type::kSphere, r, 0), 8)).volume,
            Analyze(ShapeMesh(Shape(LinkShape::Type::kSphere, r, 0), 32)).volume);
}

TEST(ShapeMesh, AppendMovesThePart) {
  const TriangleMesh box = ShapeMesh(Shape(LinkShape::Type::kBox, 0, 0, {0.02, 0.02, 0.02}));
  TriangleMesh both;
  AppendMesh(box, Eigen::Isometry3d::Identity(), &both);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 0, 0);
  AppendMesh(box, T, &both);
  EXPECT_EQ(both.vertices.cols(), 16);
  EXPECT_EQ(both.triangles.size(), 24u);
  EXPECT_NEAR(both.vertices.row(0).maxCoeff(), 1.01, 1e-15);
  EXPECT_NEAR(Analyze(both).volume, 2 * 8e-6, 1e-18);
}

TEST(ShapeMesh, TooFewSegmentsIsAnError) {
  EXPECT_THROW(ShapeMesh(Shape(LinkShape::Type::kSphere, 0.01, 0), 2), Error);
}

}  // namespace
}  // namespace tvmmp::geometry
