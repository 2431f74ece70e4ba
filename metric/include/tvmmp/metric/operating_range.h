// Joint torque-velocity pair set (TVS) of one joint, metric/spec.md section 3, eqs. (1)-(2).
//
// An operating range is a convex polygon in (|tau| [N m], |qdot| [rad/s]) given by its vertices
// in order (either orientation), every coordinate >= 0. One polygon serves all four sign
// quadrants (the paper), or each quadrant has its own (beyond the paper):
//   pp: tau and qdot of the same sign, positive (motoring), mm: both negative (motoring),
//   pm: tau >= 0, qdot <= 0 (braking),                     mp: tau <= 0, qdot >= 0 (braking).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "tvmmp/metric/types.h"

namespace tvmmp {

enum class Quadrant : int { kPP = 0, kPM = 1, kMP = 2, kMM = 3 };
const char* ToString(Quadrant q);

/// One side of a convex polygon: a . x <= c, with |a| = 1.
struct HalfPlane {
  Vector2d a;
  double c;
};

class OperatingRange {
 public:
  using Polygon = std::vector<Vector2d>;

  /// The same polygon in every quadrant. Throws Error naming the offending vertex when the
  /// polygon is not convex, has fewer than 3 vertices, zero area, a negative or non-finite
  /// coordinate.
  static OperatingRange Uniform(const Polygon& vertices);
  /// One polygon per quadrant, indexed by Quadrant.
  static OperatingRange PerQuadrant(const std::array<Polygon, 4>& quadrants);

  bool uniform() const { return uniform_; }
  /// Vertices in counter-clockwise order.
  const Polygon& polygon(Quadrant q) const { return polygons_[static_cast<int>(q)]; }
  /// Half-planes of the polygon (outward normals), one per edge.
  const std::vector<HalfPlane>& half_planes(Quadrant q) const { return half_planes_[static_cast<int>(q)]; }

 private:
  bool uniform_ = true;
  std::array<Polygon, 4> polygons_;
  std::array<std::vector<HalfPlane>, 4> half_planes_;
};

/// Checks a polygon and returns it counter-clockwise with its half-planes. Throws Error.
void CheckConvexPolygon(const OperatingRange::Polygon& in, OperatingRange::Polygon* ccw,
                        std::vector<HalfPlane>* half_planes);

}  // namespace tvmmp
