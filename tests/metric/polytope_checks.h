// Independent checks of a velocity polytope (tests and the randomized polytope benchmark):
// supports in random directions against fresh support LPs, and the volume of the reported
// facets by halfspace intersection and qhull's triangulation (not the face lattice).
#pragma once

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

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

/// Fresh support LPs of S_ov, and the length of a twist direction as a functional on the
/// rounded coordinates z of a result: u . (B^T (c + L z)) = (L^T B u) . z + const.
class SupportOracle {
 public:
  SupportOracle(const GraspSystem& s, const PolytopeResult& r) : r_(r) {
    lp_.Load(s, LiftedProgram::Mode::kPolytope, static_cast<int>(s.refs.size()));
  }
  /// max u . rdot over S_ov, or NaN when the LP is not optimal. GLPK's floating-point simplex
  /// can stop short on these elongated polytopes (seen 8.7 tol below the optimum, 1.6e-5
  /// relative, on a 6-D instance at 1e-6): where its value is above `reported` by more than
  /// 0.01 tol, or below it by more than `excess` tol, the LP is solved again with the exact
  /// rational simplex (glp_exact), and that value is the truth.
  double Support(const VectorXd& u, double reported, double excess) {
    lp_.SetTwistObjective(u);
    LpOutcome o = lp_.Solve();
    if (o.status == LpStatus::kOptimal &&
        (o.objective - reported > 0.01 * Unit(u) || reported - o.objective > excess * Unit(u))) {
      LpSolveOptions exact;
      exact.exact = true;
      o = lp_.Solve(exact);
    }
    return o.status == LpStatus::kOptimal ? o.objective : std::numeric_limits<double>::quiet_NaN();
  }
  /// tol x |u| in z: the guarantee's unit along u (0 without a rounding).
  double Unit(const VectorXd& u) const {
    if (r_.rounding.size() == 0) return 0.0;
    return r_.tolerance * (r_.rounding.transpose() * (r_.basis * u)).norm();
  }

 private:
  const PolytopeResult& r_;
  LiftedProgram lp_;
};

/// Supports along `n` random unit twists: max over the reported vertices against the support LP.
inline SupportCheck CheckSupports(const GraspSystem& s, const PolytopeResult& r, std::mt19937& rng, int n) {
  SupportCheck out;
  const int D = s.twist_dim();
  SupportOracle oracle(s, r);
  std::normal_distribution<double> g(0.0, 1.0);
  double radius = 0.0;
  for (const VectorXd& v : r.vertices) radius = std::max(radius, v.norm());
  for (int i = 0; i < n; ++i) {
    VectorXd u(D);
    for (int m = 0; m < D; ++m) u[m] = g(rng);
    u.normalize();
    const double reported = r.Support(u), truth = oracle.Support(u, reported, 0.9), unit = oracle.Unit(u);
    if (std::isnan(truth)) continue;
    if (unit > 0) {
      out.excess = std::max(out.excess, (reported - truth) / unit);
      out.shortfall = std::max(out.shortfall, (truth - reported) / unit);
    }
    out.relative = std::max(out.relative, std::abs(reported - truth) / std::max(std::abs(truth), 1e-12 * radius));
  }
  return out;
}

struct FacetSupportCheck {
  /// Worst |true support - the facet's offset| / (tol x |normal in z|) over the reported facets:
  /// the facets touch S_ov and do not cut into it, to round-off.
  double gap = 0.0;
  int failed_lps = 0;
};

/// Each reported facet against a fresh support LP along its normal.
inline FacetSupportCheck CheckFacetSupports(const GraspSystem& s, const PolytopeResult& r) {
  FacetSupportCheck out;
  SupportOracle oracle(s, r);
  for (const PolytopeFacet& f : r.facets) {
    // normal . (B rdot - origin_y) <= offset, so the support along u = B^T normal is
    // offset + normal . origin_y.
    const VectorXd u = r.basis.transpose() * f.normal;
    const double bound = f.offset + f.normal.dot(r.basis * r.origin);
    const double truth = oracle.Support(u, bound, 0.01), unit = oracle.Unit(u);
    if (std::isnan(truth)) {
      ++out.failed_lps;
      continue;
    }
    out.gap = std::max(out.gap, std::abs(truth - bound) / unit);
  }
  return out;
}

/// The reported vertices in the rounded coordinates z (columns, k x n): y = rounding_center +
/// rounding z.
inline MatrixXd VerticesInZ(const PolytopeResult& r) {
  const Eigen::PartialPivLU<MatrixXd> lu(r.rounding);
  MatrixXd z(r.affine_dimension, static_cast<Eigen::Index>(r.vertices.size()));
  for (size_t i = 0; i < r.vertices.size(); ++i) {
    z.col(static_cast<Eigen::Index>(i)) = lu.solve(r.basis * r.vertices[i] - r.rounding_center);
  }
  return z;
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
  const MatrixXd z = VerticesInZ(r);
  const ZFacets zf = FacetsInZ(r);
  out.worst_excess = -std::numeric_limits<double>::infinity();
  out.fewest_on_facet = static_cast<int>(z.cols());
  for (Eigen::Index i = 0; i < zf.a.rows(); ++i) {
    int on = 0;
    for (Eigen::Index v = 0; v < z.cols(); ++v) {
      const double e = (zf.a.row(i).dot(z.col(v)) - zf.b[i]) / r.tolerance;
      out.worst_excess = std::max(out.worst_excess, e);
      on += std::abs(e) <= 1e-4;
    }
    out.fewest_on_facet = std::min(out.fewest_on_facet, on);
  }
  return out;
}

/// The k-dimensional volume of {y : normal . (y - origin) <= offset} over the reported facets:
/// their intersection's vertices from the dual hull, then the volume of their hull as the sum
/// of simplices over qhull's triangulation of them joggled by 1e-11 (SimplicialHullVolume; qhull's
/// own volume of thousands of 6-D vertices lying by hundreds on each facet was up to 2e-4 off). Both in the reported
/// rounded coordinates z (y = rounding_center + rounding z, where the polytope is round and qhull well conditioned)
/// about z = 0, times |det rounding|. The dual hull gives which facets meet at each vertex; the vertex is moved from
/// qhull's dual hyperplane onto where they meet (the least-squares step of smallest norm, along directions in which the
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
  return SimplicialHullVolume(V) * std::abs(r.rounding.determinant());
}

/// The volume of the hull of the reported vertices (SimplicialHullVolume, in z, times
/// |det rounding|): where the vertices lie in every facet (CheckFacetIncidence) and every facet
/// holds k of them, it is the facets' volume too, without FacetVolume's dual hull, whose
/// merged facets in 5-D and 6-D misplace vertices (seen 1e-6 off on suite instances at 1e-6).
inline double VertexHullVolume(const PolytopeResult& r) {
  const int k = r.affine_dimension;
  if (k < 2 || r.rounding.rows() != k) return std::nan("");
  return SimplicialHullVolume(VerticesInZ(r)) * std::abs(r.rounding.determinant());
}

}  // namespace tvmmp::testing
