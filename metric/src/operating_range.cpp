#include "tvmmp/metric/operating_range.h"

#include <cmath>
#include <sstream>

#include "tvmmp/error.h"

namespace tvmmp {

const char* ToString(Quadrant q) {
  switch (q) {
    case Quadrant::kPP:
      return "pp";
    case Quadrant::kPM:
      return "pm";
    case Quadrant::kMP:
      return "mp";
    case Quadrant::kMM:
      return "mm";
  }
  return "?";
}

namespace {

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

std::string Str(const Vector2d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << "]";
  return s.str();
}

}  // namespace

void CheckConvexPolygon(const OperatingRange::Polygon& in, OperatingRange::Polygon* ccw,
                        std::vector<HalfPlane>* half_planes) {
  const int n = static_cast<int>(in.size());
  if (n < 3) {
    throw Error("an operating range needs at least 3 vertices, got " + std::to_string(n));
  }
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vector2d& v = in[i];
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || v.cwiseAbs().maxCoeff() > 1e9 ||
        std::fpclassify(v.x()) == FP_SUBNORMAL || std::fpclassify(v.y()) == FP_SUBNORMAL) {
      throw Error("vertex " + std::to_string(i) + " " + Str(v) +
                  " is not a finite number within 1e9 (N m, rad/s), nor subnormal");
    }
    if (v.x() < 0.0 || v.y() < 0.0) {
      throw Error("vertex " + std::to_string(i) + " " + Str(v) +
                  " has a negative coordinate; operating ranges are given in (|tau|, |qdot|) >= 0");
    }
    scale = std::max(scale, v.cwiseAbs().maxCoeff());
  }
  // Signed area decides the orientation; zero area is a degenerate range.
  double area2 = 0.0;
  for (int i = 0; i < n; ++i) area2 += Cross(in[i], in[(i + 1) % n]);
  // Relative tolerance: vertex coordinates are of order `scale`, areas of order scale^2.
  const double eps = 1e-12 * std::max(scale * scale, 1e-300);
  if (std::abs(area2) <= eps) throw Error("the operating range has zero area");
  OperatingRange::Polygon p = in;
  if (area2 < 0.0) std::reverse(p.begin(), p.end());
  for (int i = 0; i < n; ++i) {
    const Vector2d e = p[(i + 1) % n] - p[i];
    if (e.norm() <= 1e-12 * scale) {
      throw Error("vertex " + std::to_string(i) + " " + Str(p[i]) + " is repeated");
    }
  }
  half_planes->clear();
  for (int i = 0; i < n; ++i) {
    const Vector2d e = p[(i + 1) % n] - p[i];
    Vector2d a(e.y(), -e.x());  // outward normal of a counter-clockwise polygon
    a.normalize();
    half_planes->push_back({a, a.dot(p[i])});
  }
  // Convex iff every vertex lies inside every edge's half-plane (this also rejects
  // self-intersecting, star-shaped vertex orders whose turns all have one sign).
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const HalfPlane& h = (*half_planes)[j];
      if (h.a.dot(p[i]) > h.c + 1e-9 * std::max(scale, 1.0)) {
        throw Error("the operating range is not convex: vertex " + Str(p[i]) + " lies outside the edge from " +
                    Str(p[j]) + " to " + Str(p[(j + 1) % n]));
      }
    }
  }
  *ccw = std::move(p);
}

OperatingRange OperatingRange::Uniform(const Polygon& vertices) {
  OperatingRange r;
  r.uniform_ = true;
  CheckConvexPolygon(vertices, &r.polygons_[0], &r.half_planes_[0]);
  for (int q = 1; q < 4; ++q) {
    r.polygons_[q] = r.polygons_[0];
    r.half_planes_[q] = r.half_planes_[0];
  }
  return r;
}

OperatingRange OperatingRange::PerQuadrant(const std::array<Polygon, 4>& quadrants) {
  OperatingRange r;
  r.uniform_ = false;
  for (int q = 0; q < 4; ++q) {
    try {
      CheckConvexPolygon(quadrants[q], &r.polygons_[q], &r.half_planes_[q]);
    } catch (const Error& e) {
      throw Error(std::string("quadrant ") + ToString(static_cast<Quadrant>(q)) + ": " + e.what());
    }
  }
  return r;
}

}  // namespace tvmmp
