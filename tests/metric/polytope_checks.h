// Independent checks of a velocity polytope (tests and the randomized polytope benchmark):
// supports in random directions against fresh support LPs, and the volume of the reported
// facets by halfspace intersection and qhull's triangulation (not the face lattice).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/lifted_program.h"
#include "tvmmp/metric/polytope.h"

namespace tvmmp::testing {

struct SupportCheck {
  /// Worst (reported support - true support) / (tol x |the direction in z|): the guarantee
  /// says at most 1 (vertices within tol of S_ov in the rounded coordinates).
  double excess = 0.0;
  /// Worst (true support - reported support) / (tol x |the direction in z|): at most 1 (S_ov
  /// within tol of the hull of the vertices; the vertices of P_out closer than tol are merged).
  double shortfall = 0.0;
  /// Worst |reported - true| / |true| over the directions (for the record).
  double relative = 0.0;
};

/// Supports along `n` random unit twists: max over the reported vertices against the support LP.
inline SupportCheck CheckSupports(const GraspSystem& s, const PolytopeResult& r, std::mt19937& rng, int n) {
  SupportCheck out;
  const int D = s.twist_dim();
  LiftedProgram lp;
  lp.Load(s, LiftedProgram::Mode::kPolytope, static_cast<int>(s.refs.size()));
  std::normal_distribution<double> g(0.0, 1.0);
  double radius = 0.0;
  for (const VectorXd& v : r.vertices) radius = std::max(radius, v.norm());
  for (int i = 0; i < n; ++i) {
    VectorXd u(D);
    for (int m = 0; m < D; ++m) u[m] = g(rng);
    u.normalize();
    lp.SetTwistObjective(u);
    const LpOutcome o = lp.Solve();
    if (o.status != LpStatus::kOptimal) continue;
    const double truth = o.objective, reported = r.Support(u);
    double scale = 0.0;  // |u| as a functional on z: u . (B^T (c + L z)) = (L^T B u) . z + const
    if (r.rounding.size() > 0) scale = (r.rounding.transpose() * (r.basis * u)).norm();
    if (r.tolerance > 0 && scale > 0) {
      out.excess = std::max(out.excess, (reported - truth) / (r.tolerance * scale));
      out.shortfall = std::max(out.shortfall, (truth - reported) / (r.tolerance * scale));
    }
    out.relative = std::max(out.relative, std::abs(reported - truth) / std::max(std::abs(truth), 1e-12 * radius));
  }
  return out;
}

/// The reported facets in the rounded coordinates z (y = rounding_center + rounding z, z = 0 the
/// centre): row i of a is facet i's unit normal there and b[i] its offset, a.row(i) z <= b[i].
struct ZFacets {
  MatrixXd a;
  VectorXd b;
};
inline ZFacets FacetsInZ(const PolytopeResult& r) {
  const int k = r.affine_dimension;
  const auto m = static_cast<Eigen::Index>(r.facets.size());
  const VectorXd ybar = r.basis * r.origin;
  ZFacets out{MatrixXd(m, k), VectorXd(m)};
  for (Eigen::Index i = 0; i < m; ++i) {
    const PolytopeFacet& f = r.facets[static_cast<size_t>(i)];
    const VectorXd a = r.rounding.transpose() * f.normal;
    const double n = a.norm();
    out.a.row(i) = a.transpose() / n;
    out.b[i] = (f.offset - f.normal.dot(r.rounding_center - ybar)) / n;
  }
  return out;
}

/// How the reported vertices sit on the reported facets, in the rounded coordinates z and in
/// units of the tolerance there: the worst excess of a vertex over a facet (the vertices should
/// lie in the polytope the facets bound), and the fewest vertices within 1e-4 tol of one facet
/// (a facet of a k-polytope holds at least k).
struct FacetIncidence {
  double worst_excess = 0.0;
  int fewest_on_facet = 0;
};
inline FacetIncidence CheckFacetIncidence(const PolytopeResult& r) {
  FacetIncidence out;
  const int k = r.affine_dimension;
  if (k < 2 || r.facets.empty() || !(r.tolerance > 0)) return out;
  const Eigen::PartialPivLU<MatrixXd> lu(r.rounding);
  std::vector<VectorXd> z;
  for (const VectorXd& v : r.vertices) z.push_back(lu.solve(r.basis * v - r.rounding_center));
  const ZFacets zf = FacetsInZ(r);
  out.worst_excess = -std::numeric_limits<double>::infinity();
  out.fewest_on_facet = static_cast<int>(z.size());
  for (Eigen::Index i = 0; i < zf.a.rows(); ++i) {
    int on = 0;
    for (const VectorXd& p : z) {
      const double e = (zf.a.row(i).dot(p) - zf.b[i]) / r.tolerance;
      out.worst_excess = std::max(out.worst_excess, e);
      on += std::abs(e) <= 1e-4;
    }
    out.fewest_on_facet = std::min(out.fewest_on_facet, on);
  }
  return out;
}

/// The k-dimensional volume of {y : normal . (y - origin) <= offset} over the reported facets:
/// their intersection's vertices from the dual hull, then qhull's triangulated volume of those
/// vertices. Both in the reported rounded coordinates z (y = rounding_center + rounding z, where
/// the polytope is round and qhull well conditioned) about z = 0, times |det rounding|. The dual
/// hull gives which facets meet at each vertex; the vertex is moved from qhull's dual hyperplane
/// onto where they meet (the least-squares step of smallest norm, along directions in which the
/// facets are independent to 1e-6), as qhull averages the hyperplane over the dual facets it
/// merges: on one 4-D suite instance that cost 1.5e-5 of the volume. NaN when the facets do not
/// bound a polytope about it.
inline double FacetVolume(const PolytopeResult& r) {
  const int k = r.affine_dimension;
  if (k < 2 || r.facets.empty() || r.rounding.rows() != k) return std::nan("");
  const ZFacets zf = FacetsInZ(r);
  const MatrixXd& A = zf.a;
  const VectorXd& b = zf.b;
  MatrixXd Q(k, A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (!(b[i] > 0)) return std::nan("");
    Q.col(i) = A.row(i).transpose() / b[i];
  }
  const ConvexHull dual = ComputeConvexHull(Q);
  MatrixXd V(k, static_cast<Eigen::Index>(dual.facets.size()));
  for (size_t i = 0; i < dual.facets.size(); ++i) {
    const HullFacet& f = dual.facets[i];
    if (!(f.offset > 0)) return std::nan("");
    MatrixXd M(static_cast<Eigen::Index>(f.vertices.size()), k);
    VectorXd rhs(M.rows());
    for (Eigen::Index j = 0; j < M.rows(); ++j) {
      M.row(j) = A.row(f.vertices[static_cast<size_t>(j)]);
      rhs[j] = b[f.vertices[static_cast<size_t>(j)]];
    }
    const VectorXd y0 = f.normal / f.offset;
    Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-6);
    const VectorXd step = svd.solve(rhs - M * y0);
    V.col(static_cast<Eigen::Index>(i)) = y0 + step;
  }
  return ComputeConvexHull(V, true).volume * std::abs(r.rounding.determinant());
}

}  // namespace tvmmp::testing
