// Problem 1: the velocity polytope TVMP (S_ov, eqs. (25), (26)) and its volume TVMM (eq. (30)),
// metric/spec.md section 5.
//
// S_ov is the projection onto the twist space of the lifted polyhedron of eq. (25): one shared
// joint motion and shared torque bounds, one force vector per REFS vertex, S-points with their
// fixed slip direction, D-points, and A_rvd rdot <= 0 when the instance has `rvds_cone`. It
// contains rdot = 0 whenever every REFS vertex can be held, so its affine hull is a linear
// subspace.
//
// Method: an LP-oracle outer approximation in twist space (vertex enumeration of the lifted
// polyhedron does not finish at these sizes; an inner iterative hull drowns qhull in the
// facets of thousands of nearly coplanar 6-D points):
//   1. Feasibility: one LP. If infeasible, one LP per REFS vertex alone names the one that fails.
//   2. Bounding box: support LPs along +-e_m (2 D). Any ray of S_ov shows up here, so they
//      decide boundedness (a recession-cone LP then gives the ray) and fix the scale.
//   3. Affine hull: the span of the box points, then support LPs along directions orthogonal to
//      what is known; each finds a point off the span or proves the direction flat (S_ov
//      thinner than flat_tolerance x radius along it).
//   4. Rounding (PolytopeOptions::rounded; otherwise z = y, L = I, and the tolerance and the
//      flatness are tolerance x radius): an affine map y = centre + L z from rounded coordinates z to the k affine
//      coordinates y, from support LPs along the axes of z: each pass maps the second moment of
//      its 2 k support points to the identity, until the widths along the axes agree within a
//      factor of 2 (at most 6 passes). S_ov is about as wide in every direction of z, so a
//      tolerance measured in z means the same in a thin direction as in a long one (twists mix
//      m/s and rad/s: S_ov can be a thousand times longer than it is thick).
//   5. In z: P_out = {z : a.z <= b} over verified planes, starting with the rounding's box of
//      support planes, kept as a simple polytope (every vertex on exactly k planes; a degenerate
//      vertex is several coincident ones) and cut in place by the double description method: a
//      cut removes the vertices beyond it, walking P_out's edges, and puts a new vertex where
//      each edge from a removed vertex to a kept one crosses the plane. The vertices are tested
//      in a queue, breadth first (a cut's new vertices at its end, nearest first). A vertex
//      within tol of the convex hull of points already known to lie in S_ov (the ends of
//      earlier gauge LPs within 80 tol, by Wolfe's minimum-norm-point
//      algorithm) is confirmed without an LP. Otherwise a gauge LP, max t with
//      c + t (v - c) in S_ov: reaching v within the tolerance confirms it; stopping short at p
//      gives, from the LP's duals, a hyperplane a . y <= a . p supporting S_ov at p (LP
//      duality) that cuts v off; the cut is made at once. Gauge LPs start from the last gauge
//      LP's basis with the dual simplex (the ray's column changes, so that basis is rarely
//      primal feasible); the support LPs of steps 2-4 from the last support LP's basis with the
//      primal simplex (only the objective changes). A cut that round-off makes inconsistent (vertices
//      nearly on it) is tried with those vertices counted as removed, then with margins of
//      1e-5 tol either way (a vertex within 1e-6 tol, and at least 1e-11 of the radius, of a
//      cut counts as on it); if all fail, the plane waits, and when the queue runs out P_out
//      starts again from every plane (qhull's joggled dual hull; `rebuilds`: one for all the
//      cuts that failed in that pass). There the coincident copies of a degenerate vertex are
//      put at one point, the least-squares point of all their planes.
//   6. Vertices: P_out's extreme points, once each: the copies of a degenerate vertex (within
//      10 x the cut margin of one another) become one, and a vertex whose planes span fewer than
//      k directions (it lies inside an edge or a face) is dropped (stats merged_vertices,
//      dropped_vertices). Facets: the planes through k - 1 dimensions of those points, so the
//      reported facets bound the reported polytope. Volume: the pyramid decomposition over the face
//      lattice of the simple polytope P_out (each face's centroid and directions from its own
//      vertices, once per face; the height of a face over its facet from the facet's plane),
//      times |det L|.
//
// Guarantee (in z; tol = tolerance x the largest support value in z about c when rounded,
// tolerance x radius otherwise): S_ov is inside
// the reported polytope (every facet's offset is a support LP's value or a gauge LP's dual
// bound, attained at the LP's optimum), and every reported
// vertex is within tol of S_ov (its gauge LP reached that close, or it is within tol of the hull
// of points of S_ov; the `grazing_vertices` of the stats, whose best cut missed them by less than
// 1e-3 tol, are the exception). So the reported
// polytope lies between S_ov and S_ov + tol (ball in z), and its volume over-estimates TVMM by
// at most volume_error_bound = (rho / (rho - tol))^k - 1, rho the reported polytope's inradius
// about c in z. Directions thinner than flat_tolerance x radius are flat (not resolved).
// Every loop is bounded (`max_lps`, `max_rounds`); a result that hit a bound says so (kLimit).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/lifted_program.h"

namespace tvmmp {

enum class PolytopeStatus {
  kOk,          ///< bounded; vertices, facets and volumes describe S_ov
  kInfeasible,  ///< S_ov is empty: some REFS vertex cannot be held (failed_refs says which)
  kUnbounded,   ///< S_ov is unbounded (unbounded_direction is one of its rays)
  kLimit,       ///< max_lps or max_rounds reached; the result is the outer approximation so far
  kFailed       ///< GLPK or qhull failed (reason says how)
};
/// "ok", "infeasible", "unbounded", "limit", "failed".
const char* ToString(PolytopeStatus s);

struct PolytopeOptions {
  /// Tolerance in the rounded coordinates z (see the guarantee above), relative to the
  /// polytope's extent there: every reported vertex lies within tolerance x (the largest support
  /// value in z) of S_ov, and every reported facet is a supporting hyperplane of S_ov (its
  /// offset is the support LP's value). Finer tolerances resolve the many small facets where
  /// joint torque limits trade off and cost many more LPs (see README). In [0, 1); below 1e-10
  /// (the LPs' round-off), 0 included, it is 1e-10: the exact polytope, its vertices the
  /// intersections of its facets, to round-off. Error otherwise.
  double tolerance = 1e-4;
  /// Relative to the radius (the largest |rdot| of the support points along +-e_m): S_ov
  /// thinner than this along a direction is flat there (decides the affine dimension).
  double flat_tolerance = 1e-6;
  /// Steps 4 and 5 in rounded coordinates (the guarantee above). Off (the default): z = y
  /// (L = I), the tolerance relative to the radius, and the affine dimension decided by that
  /// tolerance (not flat_tolerance): on polytopes much longer than thick it resolves the thin
  /// directions coarsely or drops them, at fewer LPs (when to turn it on: metric/README.md).
  bool rounded = false;
  int max_lps = 200000;
  int max_rounds = 2000;         ///< generations of cuts (a cut made for a vertex of generation g: g + 1)
  int iteration_limit = 100000;  ///< simplex iterations per LP attempt
  bool volume = true;            ///< compute the volumes (the face lattice of P_out)
};

struct PolytopeFacet {
  VectorXd normal;      ///< unit, in basis coordinates y = basis (rdot - origin)
  double offset = 0.0;  ///< normal . y <= offset
};

struct PolytopeStats {
  int lp_count = 0;          ///< LPs solved (feasibility, affine hull, oracle, recession)
  int rounds = 0;            ///< generations of cuts (1 + the deepest tested vertex's)
  int hull_calls = 0;        ///< qhull runs building P_out (1, plus the rebuilds)
  int joggled_hulls = 0;     ///< qhull runs that needed joggled input
  int points_kept = 0;       ///< extreme points reported (the vertices)
  int merged_vertices = 0;   ///< copies of degenerate vertices folded into one
  int dropped_vertices = 0;  ///< vertices of P_out inside an edge or face of the facets, dropped
  int gauge_iterations = 0, gauge_attempts = 0, support_iterations = 0;  ///< simplex work
  int grazing_vertices = 0;      ///< vertices accepted because the best cut missed them by < 1e-3 tol
  int hull_confirmed = 0;        ///< vertices confirmed by the hull of known points of S_ov, no LP
  int recut_attempts = 0;        ///< cut attempts that round-off made inconsistent
  int rebuilds = 0;              ///< fresh starts of P_out from every plane for the cuts that failed
  int rounding_passes = 0;       ///< support-LP passes of the rounding (step 4)
  double rounding_aspect = 1.0;  ///< condition number of L: how elongated S_ov is in y
  double oracle_seconds = 0.0, hull_seconds = 0.0, volume_seconds = 0.0, total_seconds = 0.0;
};

struct PolytopeResult {
  PolytopeStatus status = PolytopeStatus::kFailed;
  std::string reason;  ///< one sentence on a status other than kOk
  /// k; -1 when unknown (infeasible, or unbounded before the hull was found).
  int affine_dimension = -1;
  VectorXd origin;                 ///< D: centroid of the vertices (a point of the affine hull)
  MatrixXd basis;                  ///< k x D, orthonormal rows spanning the affine hull's directions
  std::vector<VectorXd> vertices;  ///< full twists (D)
  std::vector<PolytopeFacet> facets;
  double volume = std::numeric_limits<double>::quiet_NaN();  ///< D-dim; 0 when k < D
  /// k-dim volume within the affine hull (length for k = 1; 0 for k = 0, the single twist 0).
  double relative_volume = std::numeric_limits<double>::quiet_NaN();
  double tolerance = 0.0;  ///< tol, in the rounded coordinates z (0: exact, k <= 1)
  /// The rounding y = rounding_center + rounding z (k x k and k; y = basis rdot, basis
  /// coordinates): the coordinates z in which the tolerance is measured.
  MatrixXd rounding;
  VectorXd rounding_center;
  /// Relative over-estimate bound of relative_volume (and volume): vol(S_ov) <= reported <=
  /// (1 + bound) vol(S_ov). +inf when the polytope is too thin in z for a bound.
  double volume_error_bound = std::numeric_limits<double>::quiet_NaN();
  VectorXd unbounded_direction;  ///< unit ray of S_ov when unbounded, else empty
  int failed_refs = -1;          ///< REFS vertex that cannot be held alone, else -1
  PolytopeStats stats;

  /// max c . rdot over the vertices (c of size D).
  double Support(const VectorXd& c) const;
  /// max { t >= 0 : t r in S_ov } from the facets (+inf when no facet limits r; 0 when r leaves
  /// the affine hull).
  double Gauge(const VectorXd& r) const;
};

/// Keeps the GLPK problems between polytopes of grasps with the same structure. One per thread.
class PolytopeWorkspace {
 public:
  void Compute(const GraspSystem& system, const PolytopeOptions& options, PolytopeResult* result);
  PolytopeResult Compute(const GraspSystem& system, const PolytopeOptions& options = {});

 private:
  LiftedProgram program_;  // all REFS blocks
  LiftedProgram probe_;    // one block, to name the REFS vertex that cannot be held
};

/// One-shot convenience: a fresh workspace.
PolytopeResult ComputeTvmp(const GraspSystem& system, const PolytopeOptions& options = {});

}  // namespace tvmmp
