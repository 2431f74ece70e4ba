// The collision world: distances against analytic values, penetration, the contact band.
#include "tvmmp/geometry/collision.h"

#include <gtest/gtest.h>

#include <random>

#include "tvmmp/error.h"

namespace tvmmp::geometry {
namespace {

const std::string kMeshes = std::string(TVMMP_SOURCE_DIR) + "/meshes/";
constexpr double kR = 0.1;     // ball radius
constexpr double kSag = 2e-5;  // the tessellated ball lies inside the sphere by at most this

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

LinkShape Capsule(double r, double l) {
  LinkShape s;
  s.type = LinkShape::Type::kCapsule;
  s.radius = r;
  s.length = l;
  return s;
}

LinkShape Sphere(double r) {
  LinkShape s;
  s.type = LinkShape::Type::kSphere;
  s.radius = r;
  return s;
}

TEST(Collision, CapsuleToBallDistanceIsAnalytic) {
  CollisionWorld w;
  const int ball = w.AddMesh(LoadMesh(kMeshes + "ball.obj"));
  const int cap = w.AddLink(Capsule(0.01, 0.05), At(0.15, 0, 0));  // axis z, beside the ball
  Proximity p = w.Query(cap, ball);
  EXPECT_NEAR(p.distance, 0.15 - kR - 0.01, kSag);
  EXPECT_GE(p.distance, 0.15 - kR - 0.01 - 1e-12);
  EXPECT_NEAR(p.point_a.x(), 0.14, 1e-3);
  EXPECT_EQ(p.state, PairState::kApart);
  // Turned to lie along x, its near cap centre at x = 0.175.
  Eigen::Isometry3d T = At(0.2, 0, 0);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  w.SetPose(cap, T);
  p = w.Query(cap, ball);
  EXPECT_NEAR(p.distance, 0.175 - kR - 0.01, kSag);
  EXPECT_FALSE(w.Collide(cap, ball));
}

TEST(Collision, PenetrationAndTheContactBand) {
  CollisionWorld w;
  const int ball = w.AddMesh(LoadMesh(kMeshes + "ball.obj"));
  const int tip = w.AddLink(Sphere(0.01));
  const ContactBand band;                        // [-0.5 mm, 1 mm]
  w.SetPose(tip, At(kR + 0.01 + 0.0005, 0, 0));  // 0.5 mm gap
  EXPECT_EQ(w.Query(tip, ball, band).state, PairState::kContact);
  w.SetPose(tip, At(kR + 0.01 + 0.003, 0, 0));  // 3 mm gap
  EXPECT_EQ(w.Query(tip, ball, band).state, PairState::kApart);
  w.SetPose(tip, At(kR + 0.01 - 0.004, 0, 0));  // 4 mm deep
  const Proximity p = w.Query(tip, ball, band);
  EXPECT_TRUE(w.Collide(tip, ball));
  EXPECT_EQ(p.state, PairState::kPenetrating);
  EXPECT_NEAR(p.distance, -0.004, 5e-4);
}

TEST(Collision, TableHalfSpace) {
  CollisionWorld w;
  const int table = w.AddTable(0.0);
  const int tip = w.AddLink(Sphere(0.01), At(0.0, 0.0, 0.03));
  EXPECT_NEAR(w.Query(tip, table).distance, 0.02, 1e-9);
  EXPECT_FALSE(w.Collide(tip, table));
  w.SetPose(tip, At(0.0, 0.0, 0.005));
  EXPECT_TRUE(w.Collide(tip, table));
  const Proximity p = w.Query(tip, table);
  EXPECT_NEAR(p.distance, -0.005, 1e-6);
  EXPECT_EQ(p.state, PairState::kPenetrating);
  // The ball resting on the table touches it.
  const int ball = w.AddMesh(LoadMesh(kMeshes + "ball.obj"), At(0, 0, kR));
  EXPECT_EQ(w.Query(ball, table).state, PairState::kContact);
}

// Links of different fingers: two parallel capsules, and a box and a cylinder on the table.
TEST(Collision, LinkToLinkAndPrimitivesOnTheTable) {
  CollisionWorld w;
  const int a = w.AddLink(Capsule(0.01, 0.05), At(0, 0, 0.1));
  const int b = w.AddLink(Capsule(0.012, 0.05), At(0.05, 0, 0.1));
  EXPECT_NEAR(w.Query(a, b).distance, 0.05 - 0.022, 1e-9);
  w.SetPose(b, At(0.015, 0, 0.1));
  EXPECT_TRUE(w.Collide(a, b));
  EXPECT_NEAR(w.Query(a, b).distance, 0.015 - 0.022, 1e-6);  // primitive pairs: FCL's EPA

  const int table = w.AddTable(0.0);
  LinkShape box;
  box.type = LinkShape::Type::kBox;
  box.size = Eigen::Vector3d(0.02, 0.04, 0.06);
  Eigen::Isometry3d T = At(0.3, 0, 0.05);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // z-size now along y
  const int boxed = w.AddLink(box, T);
  EXPECT_NEAR(w.Query(boxed, table).distance, 0.05 - 0.02, 1e-12);  // half of the 0.04 edge, now vertical
  LinkShape cyl;
  cyl.type = LinkShape::Type::kCylinder;
  cyl.radius = 0.01;
  cyl.length = 0.08;
  Eigen::Isometry3d C = At(-0.3, 0, 0.005);
  C.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // lying
  const int lying = w.AddLink(cyl, C);
  const Proximity p = w.Query(table, lying);
  EXPECT_NEAR(p.distance, 0.005 - 0.01, 1e-12);
  EXPECT_NEAR(p.point_b.z(), -0.005, 1e-12);
  EXPECT_NEAR(p.point_a.z(), 0.0, 1e-12);
}

TEST(Collision, BadShapesAreErrors) {
  CollisionWorld w;
  EXPECT_THROW(w.AddLink(Capsule(-0.01, 0.05)), Error);
  EXPECT_THROW(w.AddLink(Sphere(std::nan(""))), Error);
  EXPECT_THROW(w.Query(0, 1), Error);
}

}  // namespace
}  // namespace tvmmp::geometry

namespace tvmmp::geometry {
namespace {

// Capsules and spheres against each other are exact from their axis segments.
TEST(CollisionRound, CapsuleCapsuleAndSphereDistancesAreExact) {
  CollisionWorld w;
  LinkShape cap;
  cap.type = LinkShape::Type::kCapsule;
  cap.radius = 0.01;
  cap.length = 0.1;
  LinkShape ball;
  ball.type = LinkShape::Type::kSphere;
  ball.radius = 0.02;
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  // Crossed capsules: a along z at the origin, b along x at height 0 and 0.015 off in y.
  b.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  b.translation() << 0, 0.015, 0;
  const int ia = w.AddLink(cap, a), ib = w.AddLink(cap, b), is = w.AddLink(ball);
  Proximity p = w.Query(ia, ib);
  EXPECT_NEAR(p.distance, 0.015 - 0.02, 1e-15);
  EXPECT_EQ(p.state, PairState::kPenetrating);
  EXPECT_TRUE(w.Collide(ia, ib));
  b.translation() << 0, 0.05, 0.3;  // beyond a's end cap: distance from (0,0,0.05) to the x-line at (y 0.05, z 0.3)
  w.SetPose(ib, b);
  p = w.Query(ia, ib);
  EXPECT_NEAR(p.distance, std::hypot(0.05, 0.25) - 0.02, 1e-15);
  EXPECT_FALSE(w.Collide(ia, ib));
  w.SetPose(is, Eigen::Isometry3d(Eigen::Translation3d(0.04, 0, 0.02)));
  p = w.Query(is, ia);
  EXPECT_NEAR(p.distance, 0.04 - 0.03, 1e-15);
  EXPECT_NEAR((p.point_a - Eigen::Vector3d(0.02, 0, 0.02)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.point_b - Eigen::Vector3d(0.01, 0, 0.02)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace tvmmp::geometry

namespace tvmmp::geometry {
namespace {

// Overlapping primitives in many random poses: every query returns a depth (negative) and
// none aborts. libccd's EPA, FCL's default, asserts on some nearly degenerate simplices
// (fcl issue #322): the Shadow hand's finger cylinders hit it while planning.
TEST(Collision, OverlappingPrimitivesNeverAbortAndReportADepth) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LinkShape cyl;
  cyl.type = LinkShape::Type::kCylinder;
  cyl.radius = 0.008;
  cyl.length = 0.045;
  LinkShape box;
  box.type = LinkShape::Type::kBox;
  box.size = Eigen::Vector3d(0.02, 0.006, 0.03);
  CollisionWorld w;
  const int a = w.AddLink(cyl), b = w.AddLink(cyl), c = w.AddLink(box);
  int overlaps = 0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    T.translation() = 0.012 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    w.SetPose(b, T);
    w.SetPose(c, T);
    for (const int other : {b, c}) {
      if (!w.Collide(a, other)) continue;
      ++overlaps;
      const Proximity p = w.Query(a, other);
      EXPECT_LE(p.distance, 1e-9) << k;
      EXPECT_GT(p.distance, -0.05) << k;
    }
  }
  EXPECT_GT(overlaps, 1000);
}

}  // namespace
}  // namespace tvmmp::geometry
