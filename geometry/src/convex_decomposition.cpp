#include "tvmmp/geometry/convex_decomposition.h"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

#include "ray_triangle.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/convex_hull.h"

namespace tvmmp::geometry {

namespace {

struct Box {
  Eigen::Vector3d lo, hi;
};

// The vertices of the polyhedron solid ∩ box (see the header), from the triangles `tris` (those
// that may overlap the box); *inside gets the ones that do.
Eigen::Matrix3Xd CellPoints(const Surface& s, const Box& b, const std::vector<int>& tris, std::vector<int>* inside) {
  const TriangleMesh& m = s.mesh();
  std::vector<Eigen::Vector3d> pts;
  const double eps = 1e-12 * std::max(1.0, (b.hi - b.lo).norm());
  std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 12> edges;
  int e = 0;
  for (int k = 0; k < 3; ++k) {  // 4 edges along axis k
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector3d a = b.lo;
      const int u = (k + 1) % 3, v = (k + 2) % 3;
      a[u] = (c & 1) ? b.hi[u] : b.lo[u];
      a[v] = (c & 2) ? b.hi[v] : b.lo[v];
      Eigen::Vector3d z = a;
      z[k] = b.hi[k];
      edges[e++] = {a, z};
    }
  }
  inside->clear();
  for (int ti : tris) {
    const Eigen::Vector3i& t = m.triangles[ti];
    const Eigen::Vector3d p0 = m.vertices.col(t[0]), p1 = m.vertices.col(t[1]), p2 = m.vertices.col(t[2]);
    const Eigen::Vector3d tlo = p0.cwiseMin(p1).cwiseMin(p2), thi = p0.cwiseMax(p1).cwiseMax(p2);
    if ((tlo.array() > b.hi.array() + eps).any() || (thi.array() < b.lo.array() - eps).any()) continue;
    inside->push_back(ti);
    // The triangle clipped to the box (Sutherland-Hodgman against its six planes).
    std::vector<Eigen::Vector3d> poly = {p0, p1, p2}, next;
    for (int k = 0; k < 3 && !poly.empty(); ++k) {
      for (int side = 0; side < 2 && !poly.empty(); ++side) {
        auto in = [&](const Eigen::Vector3d& x) { return side == 0 ? x[k] >= b.lo[k] - eps : x[k] <= b.hi[k] + eps; };
        const double plane = side == 0 ? b.lo[k] : b.hi[k];
        next.clear();
        for (size_t i = 0; i < poly.size(); ++i) {
          const Eigen::Vector3d& a = poly[i];
          const Eigen::Vector3d& c = poly[(i + 1) % poly.size()];
          const bool ia = in(a), ic = in(c);
          if (ia) next.push_back(a);
          if (ia != ic) next.push_back(a + (plane - a[k]) / (c[k] - a[k]) * (c - a));
        }
        poly.swap(next);
      }
    }
    pts.insert(pts.end(), poly.begin(), poly.end());
    // The box's edges crossing this triangle.
    for (const auto& edge : edges) {
      const Eigen::Vector3d d = edge.second - edge.first;
      double w = 0.0;
      if (RayCrossesTriangle(edge.first, d, p0, p1, p2, &w) && w <= 1.0) pts.push_back(edge.first + w * d);
    }
  }
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d x((c & 1) ? b.hi.x() : b.lo.x(), (c & 2) ? b.hi.y() : b.lo.y(),
                            (c & 4) ? b.hi.z() : b.lo.z());
    if (s.Inside(x)) pts.push_back(x);
  }
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

// A box's piece: its hull's vertices and how far the hull reaches out of the solid. Empty (no
// columns) when the solid has no volume in the box.
struct Piece {
  Box box;
  std::vector<int> tris;  // the triangles overlapping the box
  Eigen::Matrix3Xd vertices;
  double excess = 0.0;
  double hull_volume = 0.0;
};

// The piece of box b (from the parent's triangles); its excess only when `excess` is asked for
// (choosing a split needs the hull volumes only).
Piece MakePiece(const Surface& s, const Box& b, const std::vector<int>& tris, bool excess) {
  Piece p;
  p.box = b;
  const Eigen::Matrix3Xd pts = CellPoints(s, b, tris, &p.tris);
  if (pts.cols() < 4) return p;
  // A piece thinner than a micrometre (a flat or needle-like set) has no volume to model, and
  // hull programs (MuJoCo's too) reject it.
  const Eigen::Matrix3Xd centred = pts.colwise() - pts.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const double width = svd.singularValues()[2] / std::sqrt(static_cast<double>(pts.cols()));
  if (width < 1e-6 || svd.singularValues()[2] < 1e-6 * svd.singularValues()[0]) return p;
  ConvexHull hull;
  try {
    hull = ComputeConvexHull(pts, true);
  } catch (const Error&) {
    return p;  // flat: no volume
  }
  // The box shrinks to the material in it: a split of it then leaves material on both sides.
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-9 * std::max(1.0, (b.hi - b.lo).norm()));
  p.box.lo = (pts.rowwise().minCoeff() - pad).cwiseMax(b.lo);
  p.box.hi = (pts.rowwise().maxCoeff() + pad).cwiseMin(b.hi);
  p.vertices.resize(3, static_cast<Eigen::Index>(hull.vertices.size()));
  for (size_t i = 0; i < hull.vertices.size(); ++i)
    p.vertices.col(static_cast<Eigen::Index>(i)) = pts.col(hull.vertices[i]);
  // How far the hull reaches out of the solid: at every facet's centre and halfway from it to
  // each of the facet's vertices and to the midpoints of pairs of them.
  auto outside = [&](const Eigen::Vector3d& x) { return s.Inside(x) ? 0.0 : (x - s.Closest(x).position).norm(); };
  p.hull_volume = hull.volume;
  if (!excess) return p;
  // Every facet fanned into triangles from its centre, each sampled on a barycentric grid.
  for (const HullFacet& f : hull.facets) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : f.vertices) c += pts.col(v);
    c /= static_cast<double>(f.vertices.size());
    const Eigen::Vector3d nrm = f.normal;
    Eigen::Vector3d e1 = (pts.col(f.vertices[0]) - c);
    e1 = (e1 - e1.dot(nrm) * nrm).normalized();
    const Eigen::Vector3d e2 = nrm.cross(e1);
    std::vector<std::pair<double, int>> ring;
    for (int v : f.vertices) ring.push_back({std::atan2((pts.col(v) - c).dot(e2), (pts.col(v) - c).dot(e1)), v});
    std::sort(ring.begin(), ring.end());
    const int N = 3;
    for (size_t i = 0; i < ring.size(); ++i) {
      const Eigen::Vector3d a = pts.col(ring[i].second), z = pts.col(ring[(i + 1) % ring.size()].second);
      for (int u = 0; u <= N; ++u) {
        for (int v = 0; u + v <= N; ++v) {
          if (u + v == 0) continue;  // the hull's vertices are on the surface
          const double wa = static_cast<double>(u) / N, wz = static_cast<double>(v) / N;
          p.excess = std::max(p.excess, outside((1 - wa - wz) * c + wa * a + wz * z));
        }
      }
    }
  }
  return p;
}

}  // namespace

ConvexDecomposition DecomposeConvex(const Surface& surface, const ConvexDecompositionOptions& o) {
  if (!(o.tolerance > 0) || o.max_pieces < 1)
    throw Error("convex decomposition: tolerance and max_pieces must be positive");
  const TriangleMesh& m = surface.mesh();
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(
      1e-9 * std::max(1.0, (m.vertices.rowwise().maxCoeff() - m.vertices.rowwise().minCoeff()).norm()));
  const Box all{m.vertices.rowwise().minCoeff() - pad, m.vertices.rowwise().maxCoeff() + pad};
  auto worse = [](const Piece& a, const Piece& b) { return a.excess < b.excess; };
  std::priority_queue<Piece, std::vector<Piece>, decltype(worse)> open(worse);
  std::vector<Piece> done;
  std::vector<int> every(m.triangles.size());
  for (size_t i = 0; i < every.size(); ++i) every[i] = static_cast<int>(i);
  open.push(MakePiece(surface, all, every, true));
  ConvexDecomposition out;
  out.convex = open.top().excess <= o.tolerance;
  while (!open.empty()) {
    Piece p = open.top();
    open.pop();
    const Eigen::Vector3d size = p.box.hi - p.box.lo;
    const int count = static_cast<int>(open.size() + done.size());
    if (p.vertices.cols() == 0) continue;
    if (p.excess <= o.tolerance || count + 2 > o.max_pieces || size.maxCoeff() < 2 * o.tolerance) {
      done.push_back(p);
      continue;
    }
    // The split with the least total hull volume (the material's volume is the same whatever
    // the split: this is the least total concavity), among planes at a quarter, half and three
    // quarters along each axis.
    Piece best_a, best_b;
    double best = INFINITY;
    for (int k = 0; k < 3; ++k) {
      for (double f : {0.25, 0.5, 0.75}) {
        Box a = p.box, b = p.box;
        a.hi[k] = b.lo[k] = p.box.lo[k] + f * size[k];
        const Piece pa = MakePiece(surface, a, p.tris, false), pb = MakePiece(surface, b, p.tris, false);
        const double volume = pa.hull_volume + pb.hull_volume;
        if (volume < best) {
          best = volume;
          best_a = pa;
          best_b = pb;
        }
      }
    }
    open.push(MakePiece(surface, best_a.box, p.tris, true));
    open.push(MakePiece(surface, best_b.box, p.tris, true));
  }
  for (const Piece& p : done) {
    out.pieces.push_back(p.vertices);
    out.excess = std::max(out.excess, p.excess);
  }
  return out;
}

}  // namespace tvmmp::geometry
