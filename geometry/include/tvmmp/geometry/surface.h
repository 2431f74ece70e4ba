// Surface queries on an object mesh: seeded area-weighted sampling of points with outward
// normals, the closest surface point to a query, the physical contact of a sphere (spec
// section 9), the mesh's sharp edges and the distance to them, and smooth normals
// (angle-weighted vertex normals interpolated across each face, for drawing only: at an edge or
// a corner they are not the direction a touching body is pushed in).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <random>
#include <unordered_map>
#include <vector>

#include "tvmmp/geometry/mesh.h"

namespace tvmmp::geometry {

struct SurfacePoint {
  Eigen::Vector3d position;     ///< [m]
  Eigen::Vector3d face_normal;  ///< unit, outward, of the triangle
  Eigen::Vector3d normal;       ///< unit, outward, smooth (interpolated)
  int triangle = -1;
  Eigen::Vector3d barycentric;  ///< weights of the triangle's vertices
};

/// A sphere against the surface (metric/spec.md section 9): the contact point is the surface point closest
/// to the sphere's centre c, the normal the unit vector from it to c (outward: the object pushes
/// the sphere along it; the force on the object is along its opposite). Inside a face it is the
/// face normal; at an edge or a corner it is the direction from that feature to c.
struct SphereContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, outward
  /// |c - point| - radius [m]: positive apart, negative penetrating; c inside the object counts
  /// as -(|c - point| + radius).
  double distance = 0.0;
  int triangle = -1;
  /// Whether the point is inside a face (not on an edge or a vertex of its triangle).
  bool on_face = true;
};

/// Edges whose two sides meet at more than this angle between their normals are sharp: a
/// touching fingertip's normal turns by that much as it rolls over them. 20 degrees: the side
/// edges of a 64-sided cylinder (5.6) and of a finely tessellated sphere are not sharp, a box's
/// edges (90) and a rim are.
constexpr double kSharpEdgeAngle = 20.0 * 3.14159265358979323846 / 180.0;

/// The radius of a fingertip's contact patch [m] at which edges are judged: a soft tip of radius
/// 6-15 mm pressed 0.5 mm (the planner's penetration band) into a surface covers a disc of radius
/// sqrt(2 r d) = 2.4-3.9 mm. A crease between two 1 mm facets of a scan is not felt at that
/// scale; a box's edge or a can's rim is.
constexpr double kContactPatchRadius = 0.003;

class Surface {
 public:
  /// `mesh` must be closed and consistently oriented (Analyze()); an inward-oriented mesh is
  /// turned outward. Throws tvmmp::Error otherwise.
  ///
  /// Sharp edges are judged at the scale of a contact patch of radius `patch_radius` [m]: an
  /// edge whose two triangles meet at more than kSharpEdgeAngle is sharp when
  ///  - the area-weighted mean normals of the surface on its two sides, over the triangles whose
  ///    centroids lie within `patch_radius` of the edge's midpoint and that face the same way as
  ///    the edge (not the other face of a thin wall; the edge's own two triangles always count),
  ///    also meet at more than kSharpEdgeAngle, and
  ///  - it is not a bend: a bend is where each side's own mean normal turns, from the patch to
  ///    the ring between one and two patch radii, at a curvature of radius at least
  ///    `patch_radius` that accounts for at least half of the angle across the edge.
  /// On a mesh whose triangles are larger than the patch this is the plain dihedral angle; on a
  /// scan, the noise of single facets averages out while a real edge, whose two sides keep their
  /// directions across the patch, stays sharp, and a curved side (a 10 mm marker's) stays a
  /// surface. 0 judges every edge by its two triangles alone.
  explicit Surface(const TriangleMesh& mesh, double patch_radius = kContactPatchRadius);

  /// The physical contact of a sphere of `radius` centred at `centre`.
  SphereContact Touch(const Eigen::Vector3d& centre, double radius) const;
  /// Distance from `p` to the nearest sharp edge (kSharpEdgeAngle) when it is below `within`,
  /// else +infinity [m].
  double SharpEdgeDistance(const Eigen::Vector3d& p, double within) const;
  /// Distance along the unit direction `dir` from `origin` to the first triangle the ray hits
  /// within `max` [m], or +infinity.
  double Ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max) const;
  /// The winding number of the surface around `p`: the signed count of crossings of a ray from
  /// p (+1 where it leaves through an outward face, -1 where it enters). 0 outside, 1 inside,
  /// more where closed shells overlap (a mug's handle sunk into its wall). Three rays vote.
  int Winding(const Eigen::Vector3d& p) const;
  /// Whether `p` is inside the solid (winding number at least 1).
  bool Inside(const Eigen::Vector3d& p) const { return Winding(p) >= 1; }
  /// The sharp edges, as pairs of vertex indices.
  const std::vector<std::pair<int, int>>& sharp_edges() const { return sharp_edges_; }
  /// The area-weighted mean outward normal of the triangles whose centroids lie within `radius`
  /// of `p`, and of triangle `t` (which always counts): the normal a contact patch of that
  /// radius around a point of triangle t feels (unit).
  Eigen::Vector3d PatchNormal(const Eigen::Vector3d& p, int t, double radius) const;
  /// The fraction of the surface's area within `margin` of a sharp edge, estimated from `n`
  /// area-weighted samples of a generator seeded with `seed` (what the sharp-edge margin leaves
  /// out of reach).
  double AreaNearSharpEdges(double margin, int n = 20000, unsigned long long seed = 1) const;

  /// `n` points, area-weighted, reproducible for a given generator state.
  std::vector<SurfacePoint> Sample(int n, std::mt19937_64& rng) const;
  /// The closest point of the surface to q (exact: a branch-and-bound search of a bounding-box
  /// tree over the triangles, the nearer box first).
  SurfacePoint Closest(const Eigen::Vector3d& q) const;
  /// Whether some point of the surface is closer than `distance` to q (a search that stops at
  /// the first such triangle and skips every box farther away: cheap when q is far).
  bool Within(const Eigen::Vector3d& q, double distance) const;
  /// The same by testing every triangle (the reference for tests).
  SurfacePoint ClosestBruteForce(const Eigen::Vector3d& q) const;
  /// The point of triangle t with barycentric weights w, with both normals.
  SurfacePoint At(int t, const Eigen::Vector3d& w) const;

  const TriangleMesh& mesh() const { return mesh_; }
  double area() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

 private:
  TriangleMesh mesh_;
  Eigen::Matrix3Xd face_normals_, vertex_normals_;
  std::vector<double> cumulative_;  // cumulative triangle areas
  // Bounding-box tree over the triangles: a leaf holds order_[first, first + count); an inner
  // node (count = 0) has children `first` and `second`.
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int first = 0, second = 0, count = 0;
  };
  std::vector<Node> nodes_;
  std::vector<int> order_;
  // The triangles in the tree's order (entry i is triangle order_[i]): corners and bounding box,
  // side by side for the distance queries, which skip a triangle whose box is too far.
  struct Packed {
    Eigen::Vector3d a, b, c, lo, hi;
  };
  std::vector<Packed> packed_;
  int Build(int begin, int end);
  // The squared distance from q to packed triangle i, with its barycentric weights into *w.
  double PackedDistance2(int i, const Eigen::Vector3d& q, Eigen::Vector3d* w) const;
  // Sharp edges, and a uniform grid of cells (side cell_) listing the edges crossing each.
  std::vector<std::pair<int, int>> sharp_edges_;
  double patch_radius_ = kContactPatchRadius;
  double cell_ = 1.0;
  void FindSharpEdges();
  bool SidesMeetSharply(const std::pair<int, int>& e, int t1, int t2, double cos_sharp) const;
  double TriangleArea(int t) const;
  Eigen::Vector3d Centroid(int t) const;
  // Depth-first over the box tree: the nodes `enter(node)` accepts, and `leaf(t, i)` for each
  // triangle t (entry i of the tree's order) of the leaves reached, until a `leaf` returns true
  // (then Descend returns true).
  template <typename Enter, typename Leaf>
  bool Descend(Enter&& enter, Leaf&& leaf) const;
  // Calls visit(t) for every triangle whose centroid is within `radius` of p.
  template <typename Visit>
  void CentroidsWithin(const Eigen::Vector3d& p, double radius, Visit&& visit) const;
  std::unordered_map<long long, std::vector<int>> edge_grid_;
  long long CellKey(long long i, long long j, long long k) const;
  int Crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  // Calls hit(triangle, t) for every triangle the ray origin + t dir crosses at 0 < t < *max,
  // the boxes it enters beyond *max (which `hit` may lower) skipped.
  template <typename Hit>
  void RayHits(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const double* max, Hit&& hit) const;
};

}  // namespace tvmmp::geometry
