// Convex hulls through qhull: the only place the project talks to qhull.
//
// Points are the columns of a k x n matrix (2 <= k <= 8). Coplanar facets are merged (qhull's
// default pre-merging; exact pre-merges 'Qx' from 5-D on), so a cube gives 6 facets, not 12. When
// qhull reports a precision error on a nearly degenerate point set, the hull is computed once
// more with joggled input ('QJ'); the facets are then simplicial and `joggled` says so.
#pragma once

#include <limits>
#include <vector>

#include "tvmmp/metric/types.h"

namespace tvmmp {

struct HullFacet {
  VectorXd normal;            ///< unit, outward
  double offset = 0.0;        ///< normal . x <= offset inside
  std::vector<int> vertices;  ///< indices into the input points
};

struct ConvexHull {
  std::vector<int> vertices;  ///< indices of the input points that are hull vertices, ascending
  std::vector<HullFacet> facets;
  double volume = std::numeric_limits<double>::quiet_NaN();  ///< k-D volume, when asked for
  bool joggled = false;
};

/// The hull of the columns of `points`, which must span k dimensions (k + 1 affinely
/// independent points at least). Throws Error when they do not or qhull fails. `joggle`: go
/// straight to joggled input (simplicial facets, as 'QJ').
ConvexHull ComputeConvexHull(const MatrixXd& points, bool volume = false, bool joggle = false);

/// The k-D volume of the hull of the columns of `points` as the sum of the simplices from their
/// centroid over the facets of qhull's hull of the points joggled by `joggle` (relative, 'QJn'),
/// each simplex taken at the original points (all in coordinates where their second moment is
/// the identity, so that the joggle means the same along a thin direction). The facets of the
/// joggled hull are simplices whose vertices lie on the true boundary to within the joggle, so
/// the sum is the true volume to about joggle x k relative, where qhull's own volume of thousands of nearly coplanar
/// 6-D points (merged facets, averaged hyperplanes) has been seen 1.5e-6 off. Throws Error as ComputeConvexHull.
double SimplicialHullVolume(const MatrixXd& points, double joggle = 1e-11);

/// A closed, outward-oriented triangle mesh of the hull of 3-D points. Flat point sets (rank 2)
/// give the polygon triangulated as a fan, facing +normal of its plane. Throws Error for point
/// sets of rank 0 or 1 (nothing to mesh); `rank_tolerance` is relative to the set's diameter.
struct TriangleMesh3 {
  Matrix3Xd vertices;
  std::vector<Vector3i> triangles;
};
TriangleMesh3 HullMesh(const Matrix3Xd& points, double rank_tolerance = 1e-9);

}  // namespace tvmmp
