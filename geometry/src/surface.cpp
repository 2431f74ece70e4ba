#include "tvmmp/geometry/surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "closest_on_triangle.h"
#include "ray_triangle.h"
#include "tvmmp/error.h"

namespace tvmmp::geometry {

namespace {

// Squared distance from p to triangle t of `mesh`; *w gets the closest point's weights.
double TriangleDistance2(const TriangleMesh& mesh, int t, const Eigen::Vector3d& p, Eigen::Vector3d* w) {
  const Eigen::Vector3i& tri = mesh.triangles[t];
  const Eigen::Vector3d a = mesh.vertices.col(tri[0]), b = mesh.vertices.col(tri[1]), c = mesh.vertices.col(tri[2]);
  *w = ClosestOnTriangle(p, a, b, c);
  return ((*w)[0] * a + (*w)[1] * b + (*w)[2] * c - p).squaredNorm();
}

// The squared distance from q to the box [lo, hi] (0 inside).
double BoxDistance2(const Eigen::Vector3d& q, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (q - q.cwiseMax(lo).cwiseMin(hi)).squaredNorm();
}

}  // namespace

double Surface::PackedDistance2(int i, const Eigen::Vector3d& q, Eigen::Vector3d* w) const {
  const Packed& pk = packed_[i];
  *w = ClosestOnTriangle(q, pk.a, pk.b, pk.c);
  return ((*w)[0] * pk.a + (*w)[1] * pk.b + (*w)[2] * pk.c - q).squaredNorm();
}

Surface::Surface(const TriangleMesh& mesh, double patch_radius) : mesh_(mesh), patch_radius_(patch_radius) {
  if (!(patch_radius >= 0) || !std::isfinite(patch_radius)) {
    throw Error("surface: contact patch radius " + std::to_string(patch_radius) + " must be finite and >= 0");
  }
  const MeshProperties p = Analyze(mesh_);
  if (!p.oriented) {
    throw Error(std::string("surface: the mesh is ") +
                (p.closed ? "closed but not consistently oriented" : "not closed") +
                "; surface normals need a closed, oriented mesh");
  }
  if (!p.outward) {
    for (Eigen::Vector3i& t : mesh_.triangles) std::swap(t[1], t[2]);
  }
  const int nt = static_cast<int>(mesh_.triangles.size());
  face_normals_.resize(3, nt);
  vertex_normals_ = Eigen::Matrix3Xd::Zero(3, mesh_.vertices.cols());
  double total = 0.0;
  for (int i = 0; i < nt; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[i];
    const Eigen::Vector3d a = mesh_.vertices.col(t[0]), b = mesh_.vertices.col(t[1]), c = mesh_.vertices.col(t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    face_normals_.col(i) = n.normalized();
    total += 0.5 * n.norm();
    cumulative_.push_back(total);
    // Angle-weighted vertex normals: independent of how a face is split into triangles.
    const Eigen::Vector3d corner[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = (corner[(k + 1) % 3] - corner[k]).normalized();
      const Eigen::Vector3d e2 = (corner[(k + 2) % 3] - corner[k]).normalized();
      const double angle = std::acos(std::clamp(e1.dot(e2), -1.0, 1.0));
      vertex_normals_.col(t[k]) += angle * face_normals_.col(i);
    }
  }
  vertex_normals_.colwise().normalize();
  order_.resize(nt);
  for (int i = 0; i < nt; ++i) order_[i] = i;
  if (nt > 0) Build(0, nt);
  packed_.resize(nt);
  for (int i = 0; i < nt; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[order_[i]];
    Packed& pk = packed_[i];
    pk.a = mesh_.vertices.col(t[0]);
    pk.b = mesh_.vertices.col(t[1]);
    pk.c = mesh_.vertices.col(t[2]);
    pk.lo = pk.a.cwiseMin(pk.b).cwiseMin(pk.c);
    pk.hi = pk.a.cwiseMax(pk.b).cwiseMax(pk.c);
  }
  FindSharpEdges();
}

Eigen::Vector3d Surface::Centroid(int t) const {
  const Eigen::Vector3i& tri = mesh_.triangles[t];
  return (mesh_.vertices.col(tri[0]) + mesh_.vertices.col(tri[1]) + mesh_.vertices.col(tri[2])) / 3.0;
}

template <typename Enter, typename Leaf>
bool Surface::Descend(Enter&& enter, Leaf&& leaf) const {
  if (nodes_.empty()) return false;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (!enter(n)) continue;
    if (n.count == 0) {
      stack[top++] = n.first;
      stack[top++] = n.second;
      continue;
    }
    for (int i = n.first; i < n.first + n.count; ++i) {
      if (leaf(order_[i], i)) return true;
    }
  }
  return false;
}

template <typename Visit>
void Surface::CentroidsWithin(const Eigen::Vector3d& p, double radius, Visit&& visit) const {
  if (!(radius > 0)) return;
  const double r2 = radius * radius;
  // A node's box holds its triangles, so their centroids.
  Descend([&](const Node& n) { return BoxDistance2(p, n.lo, n.hi) <= r2; },
          [&](int t, int) {
            if ((Centroid(t) - p).squaredNorm() <= r2) visit(t);
            return false;
          });
}

double Surface::TriangleArea(int t) const { return cumulative_[t] - (t > 0 ? cumulative_[t - 1] : 0.0); }

Eigen::Vector3d Surface::PatchNormal(const Eigen::Vector3d& p, int t, double radius) const {
  Eigen::Vector3d sum = TriangleArea(t) * face_normals_.col(t);
  CentroidsWithin(p, radius, [&](int i) {
    if (i != t) sum += TriangleArea(i) * face_normals_.col(i);
  });
  const double norm = sum.norm();
  return norm > 0 ? Eigen::Vector3d(sum / norm) : Eigen::Vector3d(face_normals_.col(t));
}

// An edge is sharp when its two triangles meet at more than kSharpEdgeAngle and so do the mean
// normals of the two sides of it over the contact patch (the constructor's comment). A side is
// told by the centroid's offset from the edge's midpoint along d1 - d2, where d_i is the
// direction from the edge into triangle i within its plane: on a flat or a folded surface alike
// that separates the triangles beyond one side of the edge from those beyond the other.
void Surface::FindSharpEdges() {
  const int nt = static_cast<int>(mesh_.triangles.size());
  std::map<std::pair<int, int>, int> first;
  const double cos_sharp = std::cos(kSharpEdgeAngle);
  for (int i = 0; i < nt; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh_.triangles[i][k], b = mesh_.triangles[i][(k + 1) % 3];
      const std::pair<int, int> e(std::min(a, b), std::max(a, b));
      const auto it = first.find(e);
      if (it == first.end()) {
        first.emplace(e, i);
      } else if (face_normals_.col(it->second).dot(face_normals_.col(i)) < cos_sharp &&
                 SidesMeetSharply(e, it->second, i, cos_sharp)) {
        sharp_edges_.push_back(e);
      }
    }
  }
  const Eigen::Vector3d lo = mesh_.vertices.rowwise().minCoeff(), hi = mesh_.vertices.rowwise().maxCoeff();
  cell_ = std::max(2e-3, (hi - lo).norm() / 64.0);
  for (size_t e = 0; e < sharp_edges_.size(); ++e) {
    const Eigen::Vector3d a = mesh_.vertices.col(sharp_edges_[e].first), b = mesh_.vertices.col(sharp_edges_[e].second);
    const Eigen::Vector3d l = a.cwiseMin(b) / cell_, h = a.cwiseMax(b) / cell_;
    for (long long i = static_cast<long long>(std::floor(l.x())); i <= static_cast<long long>(std::floor(h.x())); ++i) {
      for (long long j = static_cast<long long>(std::floor(l.y())); j <= static_cast<long long>(std::floor(h.y()));
           ++j) {
        for (long long k = static_cast<long long>(std::floor(l.z())); k <= static_cast<long long>(std::floor(h.z()));
             ++k) {
          edge_grid_[CellKey(i, j, k)].push_back(static_cast<int>(e));
        }
      }
    }
  }
}

namespace {

// A crease is a bend of the surface when the curvature of its two sides accounts for at least
// 1 / kBendShare of the angle between them.
constexpr double kBendShare = 2.0;

// The angle between two non-zero vectors [rad], accurate near 0 and pi.
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The surface on one side of an edge: area-weighted sums of the face normals and of the
// distances from the edge, over the triangles within the patch radius and over those in the ring
// between one and two patch radii.
struct EdgeSide {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), ring_normal = Eigen::Vector3d::Zero();
  double area = 0.0, distance = 0.0, ring_area = 0.0, ring_distance = 0.0;
  double MeanDistance() const { return distance / area; }
  // How fast the side's own normal turns away from the edge [rad/m], or -1 when the ring is
  // empty (the side ends within the patch).
  double Curvature() const {
    const double span = ring_distance / ring_area - MeanDistance();
    if (!(ring_area > 0) || !(span > 0)) return -1.0;
    return AngleBetween(normal, ring_normal) / span;
  }
};

}  // namespace

bool Surface::SidesMeetSharply(const std::pair<int, int>& e, int t1, int t2, double cos_sharp) const {
  if (!(patch_radius_ > 0)) return true;
  const Eigen::Vector3d a = mesh_.vertices.col(e.first), b = mesh_.vertices.col(e.second);
  const Eigen::Vector3d m = 0.5 * (a + b), u = (b - a).normalized();
  auto into = [&](int t) {  // from the edge into triangle t, in its plane
    Eigen::Vector3d c = Centroid(t) - m;
    c -= c.dot(u) * u;
    return c.normalized();
  };
  if ((into(t1) - into(t2)).norm() < 1.0)
    return true;  // a fold whose normals turn by over 120 degrees: sharp at any scale
  // Across the edge in its mean tangent plane, towards t1's side.
  const Eigen::Vector3d edge_normal = (face_normals_.col(t1) + face_normals_.col(t2)).normalized();
  Eigen::Vector3d across = u.cross(edge_normal);
  if (across.dot(into(t1)) < 0) across = -across;
  EdgeSide side[2];
  auto add = [&](int t, int k, double s, bool ring) {
    const double area = TriangleArea(t);
    EdgeSide& sd = side[k];
    (ring ? sd.ring_normal : sd.normal) += area * face_normals_.col(t);
    (ring ? sd.ring_area : sd.area) += area;
    (ring ? sd.ring_distance : sd.distance) += area * std::abs(s);
  };
  add(t1, 0, (Centroid(t1) - m).dot(across), false);
  add(t2, 1, (Centroid(t2) - m).dot(across), false);
  const double r2 = patch_radius_ * patch_radius_;
  CentroidsWithin(m, 2.0 * patch_radius_, [&](int i) {
    // Only the sheet of surface the edge is on: not the other face of a thin wall.
    if (i == t1 || i == t2 || face_normals_.col(i).dot(edge_normal) <= 0) return;
    const Eigen::Vector3d c = Centroid(i) - m;
    const double s = c.dot(across);
    if (s != 0) add(i, s > 0 ? 0 : 1, s, c.squaredNorm() > r2);
  });
  if (side[0].normal.normalized().dot(side[1].normal.normalized()) >= cos_sharp) return false;
  // A bend, not an edge: each side curves on its own, at a radius of at least the patch's, and
  // that curvature accounts for at least half of the angle across the edge.
  const double k0 = side[0].Curvature(), k1 = side[1].Curvature();
  if (k0 < 0 || k1 < 0) return true;
  const double curvature = 0.5 * (k0 + k1);
  const double angle = AngleBetween(side[0].normal, side[1].normal);
  const bool bend = curvature * patch_radius_ <= 1.0 &&
                    angle <= kBendShare * curvature * (side[0].MeanDistance() + side[1].MeanDistance());
  return !bend;
}

double Surface::AreaNearSharpEdges(double margin, int n, unsigned long long seed) const {
  if (n <= 0 || sharp_edges_.empty() || !(margin > 0)) return 0.0;
  std::mt19937_64 rng(seed);
  int near = 0;
  for (const SurfacePoint& sp : Sample(n, rng)) near += std::isfinite(SharpEdgeDistance(sp.position, margin)) ? 1 : 0;
  return static_cast<double>(near) / n;
}

// Median split along the widest axis of the triangle centroids, leaves of up to 8 triangles.
int Surface::Build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3i& t = mesh_.triangles[order_[i]];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh_.vertices.col(t[k]));
      hi = hi.cwiseMax(mesh_.vertices.col(t[k]));
      centroid += mesh_.vertices.col(t[k]) / 3.0;
    }
    clo = clo.cwiseMin(centroid);
    chi = chi.cwiseMax(centroid);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= 8) {
    nodes_[id].first = begin;
    nodes_[id].count = end - begin;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  auto key = [&](int t) {
    const Eigen::Vector3i& tri = mesh_.triangles[t];
    return mesh_.vertices(axis, tri[0]) + mesh_.vertices(axis, tri[1]) + mesh_.vertices(axis, tri[2]);
  };
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return key(a) < key(b); });
  const int left = Build(begin, mid);
  const int right = Build(mid, end);
  nodes_[id].first = left;
  nodes_[id].second = right;
  return id;
}

SurfacePoint Surface::At(int t, const Eigen::Vector3d& w) const {
  const Eigen::Vector3i& tri = mesh_.triangles.at(t);
  SurfacePoint s;
  s.triangle = t;
  s.barycentric = w;
  s.position =
      w[0] * mesh_.vertices.col(tri[0]) + w[1] * mesh_.vertices.col(tri[1]) + w[2] * mesh_.vertices.col(tri[2]);
  s.face_normal = face_normals_.col(t);
  s.normal =
      (w[0] * vertex_normals_.col(tri[0]) + w[1] * vertex_normals_.col(tri[1]) + w[2] * vertex_normals_.col(tri[2]))
          .normalized();
  return s;
}

std::vector<SurfacePoint> Surface::Sample(int n, std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SurfacePoint> out;
  out.reserve(std::max(n, 0));
  for (int i = 0; i < n; ++i) {
    const double pick = u(rng) * area();
    const int t =
        static_cast<int>(std::lower_bound(cumulative_.begin(), cumulative_.end(), pick) - cumulative_.begin());
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1.0) {  // uniform on the triangle
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    out.push_back(At(std::min(t, static_cast<int>(cumulative_.size()) - 1), Eigen::Vector3d(1.0 - r1 - r2, r1, r2)));
  }
  return out;
}

SurfacePoint Surface::Closest(const Eigen::Vector3d& q) const {
  if (nodes_.empty()) throw Error("surface: no triangles");
  auto box_distance2 = [&](const Node& n) { return BoxDistance2(q, n.lo, n.hi); };
  double best = std::numeric_limits<double>::infinity();
  int best_t = 0;
  Eigen::Vector3d best_w(1, 0, 0);
  // Nodes to visit with their boxes' squared distances (computed once, at the parent).
  std::pair<int, double> stack[128];
  int top = 0;
  stack[top++] = {0, box_distance2(nodes_[0])};
  while (top > 0) {
    const auto [id, box_d2] = stack[--top];
    if (box_d2 > best) continue;  // equal: a tie may still win on its index
    const Node& n = nodes_[id];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        // A triangle is no nearer than its box (less a relative 1e-9, so that the exact
        // distance's round-off never makes this skip a triangle the full test would take).
        if (BoxDistance2(q, packed_[i].lo, packed_[i].hi) * (1.0 - 1e-9) > best) continue;
        const int t = order_[i];
        Eigen::Vector3d w;
        const double d = PackedDistance2(i, q, &w);
        if (d < best || (d == best && t < best_t)) {  // ties: the lowest triangle, as the scan
          best = d;
          best_t = t;
          best_w = w;
        }
      }
      continue;
    }
    // The nearer child is searched first (pushed last).
    const double d_first = box_distance2(nodes_[n.first]), d_second = box_distance2(nodes_[n.second]);
    if (d_first <= d_second) {
      stack[top++] = {n.second, d_second};
      stack[top++] = {n.first, d_first};
    } else {
      stack[top++] = {n.first, d_first};
      stack[top++] = {n.second, d_second};
    }
  }
  return At(best_t, best_w);
}

bool Surface::Within(const Eigen::Vector3d& q, double distance) const {
  if (!(distance > 0)) return false;
  const double d2 = distance * distance;
  return Descend([&](const Node& n) { return BoxDistance2(q, n.lo, n.hi) < d2; },
                 [&](int, int i) {
                   // No nearer than its box (see Closest).
                   if (BoxDistance2(q, packed_[i].lo, packed_[i].hi) * (1.0 - 1e-9) >= d2) return false;
                   Eigen::Vector3d w;
                   return PackedDistance2(i, q, &w) < d2;
                 });
}

SurfacePoint Surface::ClosestBruteForce(const Eigen::Vector3d& q) const {
  double best = std::numeric_limits<double>::infinity();
  int best_t = 0;
  Eigen::Vector3d best_w(1, 0, 0);
  for (int t = 0; t < static_cast<int>(mesh_.triangles.size()); ++t) {
    Eigen::Vector3d w;
    const double d = TriangleDistance2(mesh_, t, q, &w);
    if (d < best) {
      best = d;
      best_t = t;
      best_w = w;
    }
  }
  return At(best_t, best_w);
}

long long Surface::CellKey(long long i, long long j, long long k) const {
  return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
}

double Surface::SharpEdgeDistance(const Eigen::Vector3d& p, double within) const {
  double best = std::numeric_limits<double>::infinity();
  if (sharp_edges_.empty() || !(within > 0)) return best;
  const Eigen::Vector3d l = (p.array() - within).matrix() / cell_, h = (p.array() + within).matrix() / cell_;
  for (long long i = static_cast<long long>(std::floor(l.x())); i <= static_cast<long long>(std::floor(h.x())); ++i) {
    for (long long j = static_cast<long long>(std::floor(l.y())); j <= static_cast<long long>(std::floor(h.y())); ++j) {
      for (long long k = static_cast<long long>(std::floor(l.z())); k <= static_cast<long long>(std::floor(h.z()));
           ++k) {
        const auto it = edge_grid_.find(CellKey(i, j, k));
        if (it == edge_grid_.end()) continue;
        for (int e : it->second) {  // hash collisions only add candidates: the distance is exact
          const Eigen::Vector3d a = mesh_.vertices.col(sharp_edges_[e].first),
                                b = mesh_.vertices.col(sharp_edges_[e].second);
          const double t = std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
          best = std::min(best, (a + t * (b - a) - p).norm());
        }
      }
    }
  }
  return best < within ? best : std::numeric_limits<double>::infinity();
}

SphereContact Surface::Touch(const Eigen::Vector3d& centre, double radius) const {
  const SurfacePoint sp = Closest(centre);
  SphereContact c;
  c.point = sp.position;
  c.triangle = sp.triangle;
  // Inside the face: every barycentric weight clearly positive (relative 1e-9 of the triangle).
  c.on_face = sp.barycentric.minCoeff() > 1e-9;
  const Eigen::Vector3d d = centre - sp.position;
  const double r = d.norm();
  // The side the centre is on: the face normal inside a face; at an edge or a vertex the
  // interpolated vertex normal (both adjacent faces' normals agree on it for a closed mesh).
  const double side = (c.on_face ? sp.face_normal : sp.normal).dot(d);
  if (r <= 1e-12 * std::max(1.0, centre.norm())) {
    c.normal = sp.face_normal;
    c.distance = -radius;
  } else {
    c.normal = side >= 0 ? Eigen::Vector3d(d / r) : Eigen::Vector3d(-d / r);
    c.distance = side >= 0 ? r - radius : -(r + radius);
  }
  return c;
}

template <typename Hit>
void Surface::RayHits(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const double* max, Hit&& hit) const {
  if (nodes_.empty()) return;
  const Eigen::Vector3d inv = dir.cwiseInverse();
  // Slab test: whether the ray enters the node's box before *max.
  auto enters = [&](const Node& n) {
    double t0 = 0.0, t1 = *max;
    for (int k = 0; k < 3; ++k) {
      double a = (n.lo[k] - origin[k]) * inv[k], b = (n.hi[k] - origin[k]) * inv[k];
      if (std::isnan(a) || std::isnan(b)) {  // parallel to this slab and on its boundary
        if (origin[k] < n.lo[k] || origin[k] > n.hi[k]) return false;
        continue;
      }
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return true;
  };
  Descend(enters, [&](int i, int) {
    const Eigen::Vector3i& t = mesh_.triangles[i];
    double d = 0.0;
    if (RayCrossesTriangle(origin, dir, mesh_.vertices.col(t[0]), mesh_.vertices.col(t[1]), mesh_.vertices.col(t[2]),
                           &d) &&
        d < *max) {
      hit(i, d);
    }
    return false;
  });
}

int Surface::Crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  int sum = 0;
  const double all = std::numeric_limits<double>::infinity();
  RayHits(origin, dir, &all, [&](int t, double) { sum += face_normals_.col(t).dot(dir) > 0 ? 1 : -1; });
  return sum;
}

int Surface::Winding(const Eigen::Vector3d& p) const {
  // Directions unlikely to run along an edge or a face of a modelled object.
  static const Eigen::Vector3d dirs[3] = {Eigen::Vector3d(0.5773, 0.5919, 0.5626).normalized(),
                                          Eigen::Vector3d(-0.6312, 0.3307, 0.7013).normalized(),
                                          Eigen::Vector3d(0.2216, -0.8531, -0.4723).normalized()};
  const int a = Crossings(p, dirs[0]), b = Crossings(p, dirs[1]);
  if (a == b) return a;
  const int c = Crossings(p, dirs[2]);
  return c == a ? a : c == b ? b : std::max({a, b, c});
}

double Surface::Ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max) const {
  double best = max;
  bool hit = false;
  RayHits(origin, dir, &best, [&](int, double t) {
    best = t;
    hit = true;
  });
  return hit ? best : std::numeric_limits<double>::infinity();
}

}  // namespace tvmmp::geometry
