// An approximate convex decomposition of a closed mesh, for simulators that collide convex
// shapes only (MuJoCo collides a mesh geom by its convex hull).
//
// The solid is cut by axis-aligned planes into boxes (a k-d tree); each piece is the convex hull
// of the solid inside its box, computed exactly from the vertices of that polyhedron: the mesh
// vertices in the box, the mesh edges' crossings of the box faces, the box edges' crossings of
// the mesh and the box corners inside the solid. A box is split, along the plane that lowers
// the larger of its halves' excess most, while the hull of its piece reaches farther than
// `tolerance` out of the solid (measured at points spread over the hull's facets). The pieces
// cover the solid; together they bulge out of it by at most the reported excess.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tvmmp/geometry/mesh.h"
#include "tvmmp/geometry/surface.h"

namespace tvmmp::geometry {

struct ConvexDecompositionOptions {
  double tolerance = 5e-4;  ///< [m] how far a piece's hull may reach out of the solid
  int max_pieces = 256;     ///< the splitting stops at this many boxes
};

struct ConvexDecomposition {
  std::vector<Eigen::Matrix3Xd> pieces;  ///< each piece's hull vertices (the mesh's frame)
  double excess = 0.0;                   ///< [m] the most any piece reaches out of the solid
  bool convex = false;                   ///< one piece within tolerance: the mesh is convex
};

/// Decomposes the solid bounded by `surface` (a closed, outward mesh).
ConvexDecomposition DecomposeConvex(const Surface& surface, const ConvexDecompositionOptions& options = {});

}  // namespace tvmmp::geometry
