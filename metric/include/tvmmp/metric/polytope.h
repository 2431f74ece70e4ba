// Problem 1: the velocity polytope TVMP (S_ov, eqs. (25), (26)) and its volume TVMM (eq. (30)),
// spec section 5.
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
//      what is known; each finds a point off the span or proves the direction orthogonal.
//   4. In the k affine coordinates: P_out = {y : a.y <= b} over verified planes, starting with
//      the support box along +-basis. Its vertices come from qhull's hull of the dual points
//      a / (b - a.c) around an interior point c (a few hundred points, cheap; coplanar ones
//      merged). Each vertex v not yet confirmed gets a gauge LP, max t with c + t (v - c) in
//      S_ov: reaching v within the tolerance confirms it; stopping short gives, from the LP's
//      duals, a hyperplane supporting S_ov that cuts v off, and a support LP along its normal
//      verifies its offset. Rounds repeat until every vertex is confirmed. Gauge LPs run in a
//      nearest-neighbour tour of their rays, each from the last gauge LP's basis with the dual
//      simplex (the ray's column changes, so that basis is rarely primal feasible); support
//      LPs from the last support LP's basis with the primal simplex (only the objective
//      changes).
//   5. Facets: the planes whose vertices span k - 1 dimensions. Volume (k >= 4): the pyramid
//      decomposition over the face lattice of the facets (from one joggled qhull run on their
//      dual points; each face's centroid and directions come from its own vertices, once per
//      face); qhull's volume of the vertices for k <= 3 or when the facets found do not close
//      the polytope by themselves.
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
  /// Tolerance relative to the polytope's radius (the largest |rdot| of the support points along
  /// +-e_m; absolute floor 1e-12): every reported vertex lies within tolerance x radius of S_ov
  /// (its gauge LP reaches that close), and every reported facet is a supporting hyperplane of
  /// S_ov (its offset is the support LP's value). Finer tolerances resolve the many small facets
  /// where joint torque limits trade off and cost many more LPs (see README).
  double tolerance = 1e-4;
  int max_lps = 200000;
  int max_rounds = 2000;
  int iteration_limit = 100000;  ///< simplex iterations per LP attempt
  bool volume = true;            ///< compute the volumes (one more qhull run)
};

struct PolytopeFacet {
  VectorXd normal;  ///< unit, in basis coordinates y = basis (rdot - origin)
  double offset = 0.0;  ///< normal . y <= offset
};

struct PolytopeStats {
  int lp_count = 0;  ///< LPs solved (feasibility, affine hull, oracle, recession)
  int rounds = 0;    ///< hull rounds
  int hull_calls = 0;
  int joggled_hulls = 0;  ///< qhull runs that needed joggled input
  int points_kept = 0;    ///< vertices of the last outer approximation
  int gauge_iterations = 0, gauge_attempts = 0, support_iterations = 0;  ///< simplex work
  int grazing_vertices = 0;  ///< vertices accepted because the best cut missed them by < 1e-3 tol
  int qhull_volumes = 0;     ///< 1 when the volume fell back to qhull's (see polytope.h, step 5)
  double oracle_seconds = 0.0, hull_seconds = 0.0, volume_seconds = 0.0, total_seconds = 0.0;
};

struct PolytopeResult {
  PolytopeStatus status = PolytopeStatus::kFailed;
  std::string reason;  ///< one sentence on a status other than kOk
  /// k; -1 when unknown (infeasible, or unbounded before the hull was found).
  int affine_dimension = -1;
  VectorXd origin;   ///< D: centroid of the vertices (a point of the affine hull)
  MatrixXd basis;    ///< k x D, orthonormal rows spanning the affine hull's directions
  std::vector<VectorXd> vertices;  ///< full twists (D)
  std::vector<PolytopeFacet> facets;
  double volume = std::numeric_limits<double>::quiet_NaN();  ///< D-dim; 0 when k < D
  /// k-dim volume within the affine hull (length for k = 1; 0 for k = 0, the single twist 0).
  double relative_volume = std::numeric_limits<double>::quiet_NaN();
  double tolerance = 0.0;       ///< the absolute facet tolerance used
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
