#include "tvmmp/metric/operating_range.h"

#include <gtest/gtest.h>

#include "tvmmp/error.h"

namespace tvmmp {
namespace {

TEST(OperatingRange, Re25HalfPlanesContainTheVerticesAndOrientCounterClockwise) {
  // Given clockwise: it is turned counter-clockwise.
  const OperatingRange r = OperatingRange::Uniform({{0, 0}, {0, 25.03}, {1.052, 22.25}, {1.052, 0}});
  ASSERT_EQ(r.half_planes(Quadrant::kPP).size(), 4u);
  for (const Vector2d& v : r.polygon(Quadrant::kMM)) {
    for (const HalfPlane& h : r.half_planes(Quadrant::kMM)) EXPECT_LE(h.a.dot(v), h.c + 1e-12);
  }
  // The speed-torque line: 22.25 rad/s at 1.052 N m, 25.03 rad/s at no load.
  const Vector2d mid(0.526, 0.5 * (22.25 + 25.03));
  double slack = 1e9;
  for (const HalfPlane& h : r.half_planes(Quadrant::kPP)) slack = std::min(slack, h.c - h.a.dot(mid));
  EXPECT_NEAR(slack, 0.0, 1e-12);
  EXPECT_TRUE(r.uniform());
}

TEST(OperatingRange, RejectsNonConvexPolygon) {
  try {
    OperatingRange::Uniform({{0, 0}, {2, 0}, {0.5, 0.5}, {0, 2}});
    FAIL() << "accepted a non-convex range";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not convex"), std::string::npos) << e.what();
  }
}

TEST(OperatingRange, RejectsSelfIntersectingVertexOrder) {
  // A pentagram visits convex-hull points with turns of one sign but winds twice.
  std::vector<Vector2d> star;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * (2 * k) / 5;
    star.emplace_back(2 + std::cos(a), 2 + std::sin(a));
  }
  EXPECT_THROW(OperatingRange::Uniform(star), Error);
}

TEST(OperatingRange, RejectsNegativeCoordinatesDegenerateAndTooFewVertices) {
  EXPECT_THROW(OperatingRange::Uniform({{0, 0}, {1, -0.1}, {0, 1}}), Error);
  EXPECT_THROW(OperatingRange::Uniform({{0, 0}, {1, 1}, {2, 2}}), Error);
  EXPECT_THROW(OperatingRange::Uniform({{0, 0}, {1, 1}}), Error);
  EXPECT_THROW(OperatingRange::Uniform({{0, 0}, {NAN, 1}, {0, 1}}), Error);
}

TEST(OperatingRange, PerQuadrantNamesTheBadQuadrant) {
  const OperatingRange::Polygon ok{{0, 0}, {1, 0}, {0, 1}};
  const OperatingRange::Polygon bad{{0, 0}, {1, 0}, {0.2, 0.2}, {0, 1}};
  try {
    OperatingRange::PerQuadrant({ok, ok, bad, ok});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("quadrant mp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvmmp
