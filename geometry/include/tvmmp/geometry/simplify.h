// A coarser copy of a dense mesh for collision queries: vertex clustering with quadric
// representatives (Lindstrom, "Out-of-core simplification of large polygonal models",
// SIGGRAPH 2000), and the distance between the copy and the mesh it stands for.
#pragma once

#include <limits>
#include <optional>

#include "tvmmp/geometry/mesh.h"
#include "tvmmp/geometry/surface.h"

namespace tvmmp::geometry {

/// A clustered copy of a mesh and how far it strays from it.
struct ClusteredMesh {
  TriangleMesh mesh;
  double cell = 0.0;  ///< the grid's cell [m]
  /// An upper bound on the distance from any vertex of the dense mesh to the copy [m]: its
  /// distance to the copy's triangles at the representatives of its cell and the 26 around it
  /// (infinite if they all lost every triangle).
  double vertex_to_copy = 0.0;
  /// The farthest either mesh's vertices lie from the other's surface [m] (CollisionCopy sets
  /// it: vertex_to_copy and every copy vertex's distance to the dense surface).
  double deviation = std::numeric_limits<double>::quiet_NaN();
};

/// Every vertex of `mesh` snapped to one representative per cell of a grid of `cell` [m]: the
/// point that minimises the summed squared distance to the planes of the cell's triangles
/// (area-weighted; singular directions stay at the cell's mean vertex, and a point outside
/// the cell grown by half a cell becomes that mean). Triangles with two corners in one cell
/// vanish, and repeated ones are kept once. The copy is a triangle soup: a wall thinner than a
/// cell may fold, so it is for distance and overlap queries, not for volume or orientation.
/// Error for a cell that is not a positive finite length.
ClusteredMesh ClusterVertices(const TriangleMesh& mesh, double cell);

/// Collision queries on a mesh of more than this many triangles go to a clustered copy: FCL's
/// queries of a fingertip pressed into a surface visit every triangle under the tip, so on a
/// 1.3-million-triangle scan they are 10-20 times slower than on the YCB scans' 16,384, and its
/// bounding-volume tree takes 0.5 kB per triangle.
inline constexpr int kCollisionCopyAbove = 100000;
/// The copy's first size: the YCB scans' density on a hand-sized object.
inline constexpr int kCollisionCopyTriangles = 25000;
/// How far the copy may stray from the mesh [m]: a tenth of the planner's penetration tolerance
/// (ContactBand::penetration_tol, 0.5 mm).
inline constexpr double kCollisionCopyDeviation = 0.05e-3;

/// A copy of `mesh` (whose surface is `surface`) for collision queries: std::nullopt for a mesh
/// of at most kCollisionCopyAbove triangles; otherwise the coarsest clustering, starting at about
/// `target` triangles and doubling, whose vertices and the mesh's lie within `max_deviation` of
/// each other's surfaces (ClusteredMesh::deviation), or std::nullopt if none of at most
/// kCollisionCopyAbove triangles does.
std::optional<ClusteredMesh> CollisionCopy(const TriangleMesh& mesh, const Surface& surface,
                                           int target = kCollisionCopyTriangles,
                                           double max_deviation = kCollisionCopyDeviation);

}  // namespace tvmmp::geometry
