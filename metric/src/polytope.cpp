#include "tvmmp/metric/polytope.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "tvmmp/error.h"
#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/point_grid.h"

namespace tvmmp {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Absolute floor of the facet tolerance [m/s, rad/s]: below this a twist is standing still.
constexpr double kAbsoluteFloor = 1e-12;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Format(const VectorXd& v) {
  std::string s = "[";
  char buf[32];
  for (int i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%s%.6g", i ? ", " : "", std::abs(v[i]) < 1e-12 ? 0.0 : v[i]);
    s += buf;
  }
  return s + "]";
}

// A canonical orthonormal basis (columns) of the span of U's columns: Gram-Schmidt with
// pivoting over the columns of the projector U U^T, so it does not depend on the order in which
// points were found; the full space gives the identity.
MatrixXd CanonicalBasis(const MatrixXd& U) {
  const int D = static_cast<int>(U.rows()), k = static_cast<int>(U.cols());
  MatrixXd P = U * U.transpose();
  MatrixXd B(D, k);
  for (int i = 0; i < k; ++i) {
    // The first column within rounding of the largest: ties go to the lower axis.
    const VectorXd norms = P.colwise().norm();
    const double top = norms.maxCoeff();
    int best = 0;
    while (norms[best] < top * (1.0 - 1e-9)) ++best;
    const VectorXd b = P.col(best).normalized();
    B.col(i) = b;
    P -= b * (b.transpose() * P);
  }
  return B;
}

struct Plane {
  VectorXd a;  // unit, basis coordinates
  double b;    // a . y <= b, y = basis^T rdot
};


// Number of singular values of A above `threshold`.
int Rank(const MatrixXd& A, double threshold) {
  if (A.size() == 0) return 0;
  const Eigen::JacobiSVD<MatrixXd> svd(A);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i) rank += svd.singularValues()[i] > threshold;
  return rank;
}

// Volume of P = {y : a_i . y <= b_i} around an interior point c, by the pyramid decomposition
// over its faces: vol_j(F) = sum over the facets G of F of dist_F(c_F, G) vol_{j-1}(G) / j,
// with c_F the centroid of F's vertices and vol_0 = 1. The face lattice comes from one qhull
// run on the dual points a_i / (b_i - a_i . c) with joggled input: its facets are simplices,
// so P is taken as simple (every vertex on exactly k planes; a degenerate vertex is split into
// coincident ones) and a face is a set of planes. Cheap where qhull's own volume of thousands
// of 6-D vertices lying by hundreds on each facet is not.
class SimpleVolume {
 public:
  SimpleVolume(const std::vector<Plane>& planes, const VectorXd& c)
      : k_(static_cast<int>(c.size())) {
    const int k = k_;
    if (k > kMaxDim || planes.size() >= 0xffff) {
      throw Error("face volume: " + std::to_string(planes.size()) + " planes in " +
                  std::to_string(k) + "-D is beyond the face lattice's key");
    }
    MatrixXd Q(k, static_cast<Eigen::Index>(planes.size()));
    for (size_t i = 0; i < planes.size(); ++i) {
      Q.col(static_cast<Eigen::Index>(i)) = planes[i].a / (planes[i].b - planes[i].a.dot(c));
    }
    const ConvexHull dual = ComputeConvexHull(Q, false, true);
    of_plane_.resize(planes.size());
    vertices_.resize(k, static_cast<Eigen::Index>(dual.facets.size()));
    MatrixXd A(k, k);
    VectorXd residual(k);
    for (const HullFacet& f : dual.facets) {
      if (!(f.offset > 0.0)) throw Error("face volume: the facets do not bound the polytope");
      const int v = static_cast<int>(planes_of_.size());
      // The joggled hull places the vertex within its joggle (~1e-8 relative): it moves to the
      // nearest point on all its k planes, by the least-squares step of smallest norm. At a
      // degenerate vertex some of the k planes are dependent: the step then keeps to the
      // intersection of the independent ones.
      VectorXd y = c + f.normal / f.offset;
      for (int i = 0; i < k; ++i) {
        A.row(i) = planes[f.vertices[i]].a.transpose();
        residual[i] = planes[f.vertices[i]].b - A.row(i).dot(y);
      }
      Eigen::FullPivLU<MatrixXd> lu(A);
      lu.setThreshold(1e-8);
      VectorXd step;
      if (lu.rank() == k) {
        step = lu.solve(residual);
      } else {
        Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
        svd.setThreshold(1e-8);
        step = svd.solve(residual);
      }
      if (step.norm() <= 1e-6 * (1.0 + y.norm())) y += step;
      vertices_.col(v) = y;
      planes_of_.push_back(f.vertices);  // sorted
      for (int p : f.vertices) of_plane_[p].push_back(v);
    }
  }
  double Volume() {
    std::vector<int> all(planes_of_.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    scratch_.assign(k_ + 1, Scratch());
    return faces_[Face(PlaneSet(), all)].volume;
  }

 private:
  static constexpr int kMaxDim = 8;  // ComputeConvexHull's limit
  // A face: the sorted planes it lies on, packed 16 bits per plane (index + 1) into a key.
  struct PlaneSet {
    std::array<std::uint16_t, kMaxDim> p{};
    int n = 0;
    bool Has(int plane) const {
      for (int i = 0; i < n; ++i) {
        if (p[i] == plane) return true;
      }
      return false;
    }
    PlaneSet With(int plane) const {
      PlaneSet g;
      int i = 0;
      for (; i < n && p[i] < plane; ++i) g.p[i] = p[i];
      g.p[i] = static_cast<std::uint16_t>(plane);
      for (; i < n; ++i) g.p[i + 1] = p[i];
      g.n = n + 1;
      return g;
    }
    std::pair<std::uint64_t, std::uint64_t> Key() const {
      std::uint64_t lo = 0, hi = 0;
      for (int i = 0; i < n; ++i) {
        const std::uint64_t v = static_cast<std::uint64_t>(p[i]) + 1;
        (i < 4 ? lo : hi) |= v << (16 * (i % 4));
      }
      return {lo, hi};
    }
  };
  // Face index by key: open addressing with linear probing in a power-of-two table of at most
  // half load, one cache line per lookup (the memo's lookups were 40 % of the face recursion
  // with a node-based map).
  class FaceTable {
   public:
    int Find(const std::pair<std::uint64_t, std::uint64_t>& key) const {
      if (slots_.empty()) return -1;
      for (size_t i = Hash(key) & mask_;; i = (i + 1) & mask_) {
        const Slot& s = slots_[i];
        if (s.index < 0) return -1;
        if (s.lo == key.first && s.hi == key.second) return s.index;
      }
    }
    void Insert(const std::pair<std::uint64_t, std::uint64_t>& key, int index) {
      if (2 * (size_ + 1) > slots_.size()) Grow();
      size_t i = Hash(key) & mask_;
      while (slots_[i].index >= 0) i = (i + 1) & mask_;
      slots_[i] = {key.first, key.second, index};
      ++size_;
    }

   private:
    struct Slot {
      std::uint64_t lo = 0, hi = 0;
      int index = -1;
    };
    static size_t Hash(const std::pair<std::uint64_t, std::uint64_t>& k) {
      std::uint64_t h = k.first * 0x9E3779B97F4A7C15ull ^ k.second * 0xC2B2AE3D27D4EB4Full;
      return static_cast<size_t>(h ^ (h >> 29));
    }
    void Grow() {
      std::vector<Slot> old;
      old.swap(slots_);
      slots_.assign(std::max<size_t>(1024, 2 * old.size()), Slot());
      mask_ = slots_.size() - 1;
      size_ = 0;
      for (const Slot& s : old) {
        if (s.index >= 0) Insert({s.lo, s.hi}, s.index);
      }
    }
    std::vector<Slot> slots_;
    size_t mask_ = 0, size_ = 0;
  };
  // A face of dimension j: its volume, and where its centroid (k numbers) and an orthonormal
  // basis of its directions (k x j, column-major) start in pool_; its parents need both for
  // their distance to it.
  struct FaceData {
    double volume = 0.0;
    size_t data = 0;
    int dim = 0;
  };
  Eigen::Map<const VectorXd> Centre(const FaceData& f) const { return {pool_.data() + f.data, k_}; }
  Eigen::Map<const MatrixXd> Directions(const FaceData& f) const {
    return {pool_.data() + f.data + k_, k_, f.dim};
  }

  // The face on the planes S with vertices `verts` (sorted), computed once; its index in faces_.
  int Face(const PlaneSet& S, const std::vector<int>& verts) {
    const auto key = S.Key();
    if (const int known = memo_.Find(key); known >= 0) return known;
    const int j = k_ - S.n;
    Scratch& w = scratch_[S.n];  // sized once in Volume(), so the parents' stay in place
    w.centre = VectorXd::Zero(k_);
    for (int v : verts) w.centre += vertices_.col(v);
    w.centre /= static_cast<double>(verts.size());
    // Its directions from the vertex positions themselves: at a degenerate vertex the planes of
    // a face of the joggled hull can be dependent, its vertices are not. Gram-Schmidt on the
    // vertex farthest from the span found so far, j times (a face too small for its directions
    // to be resolved has a volume too small to matter).
    int found = 0;
    if (j < k_) {
      w.directions.resize(k_, j);
      for (; found < j; ++found) {
        double best = 0.0;
        for (int v : verts) {
          w.e = vertices_.col(v) - w.centre;
          for (int i = 0; i < found; ++i) w.e -= w.directions.col(i).dot(w.e) * w.directions.col(i);
          const double n2 = w.e.squaredNorm();
          if (n2 > best) {
            best = n2;
            w.best = w.e;
          }
        }
        if (!(best > 0.0)) break;
        w.directions.col(found) = w.best / std::sqrt(best);
      }
    }
    double volume = 1.0;
    if (j > 0) {
      // The facets of this face: one per plane through some of its vertices and not in S,
      // with those vertices (one pass and a sort).
      w.incidence.clear();
      for (int v : verts) {
        for (int p : planes_of_[v]) {
          if (!S.Has(p)) w.incidence.emplace_back(p, v);
        }
      }
      std::sort(w.incidence.begin(), w.incidence.end());
      double sum = 0.0;
      for (size_t i = 0; i < w.incidence.size();) {
        const int p = w.incidence[i].first;
        w.sub.clear();
        for (; i < w.incidence.size() && w.incidence[i].first == p; ++i) {
          w.sub.push_back(w.incidence[i].second);
        }
        const FaceData& g = faces_[Face(S.With(p), w.sub)];
        // Distance from this face's centroid to the affine hull of g.
        w.e = w.centre - Centre(g);
        w.e -= Directions(g) * (Directions(g).transpose() * w.e);
        sum += w.e.norm() * g.volume;
      }
      volume = sum / j;
    }
    FaceData face;
    face.volume = volume;
    face.data = pool_.size();
    face.dim = found;
    pool_.insert(pool_.end(), w.centre.data(), w.centre.data() + k_);
    pool_.insert(pool_.end(), w.directions.data(),
                 w.directions.data() + static_cast<size_t>(k_) * found);
    const int index = static_cast<int>(faces_.size());
    faces_.push_back(face);
    memo_.Insert(key, index);
    return index;
  }

  // Per recursion depth, reused from face to face.
  struct Scratch {
    VectorXd centre, e, best;
    MatrixXd directions;
    std::vector<std::pair<int, int>> incidence;  // (plane, vertex)
    std::vector<int> sub;
  };
  int k_ = 0;
  MatrixXd vertices_;  // k x n
  std::vector<std::vector<int>> planes_of_, of_plane_;
  std::vector<FaceData> faces_;
  std::vector<double> pool_;
  FaceTable memo_;
  std::vector<Scratch> scratch_;
};

}  // namespace

const char* ToString(PolytopeStatus s) {
  switch (s) {
    case PolytopeStatus::kOk: return "ok";
    case PolytopeStatus::kInfeasible: return "infeasible";
    case PolytopeStatus::kUnbounded: return "unbounded";
    case PolytopeStatus::kLimit: return "limit";
    case PolytopeStatus::kFailed: return "failed";
  }
  return "failed";
}

double PolytopeResult::Support(const VectorXd& c) const {
  double best = -kInf;
  for (const VectorXd& v : vertices) best = std::max(best, c.dot(v));
  return best;
}

double PolytopeResult::Gauge(const VectorXd& r) const {
  if (r.norm() == 0.0) return kInf;
  const VectorXd rr = basis * r;
  if ((r - basis.transpose() * rr).norm() > 1e-9 * r.norm()) return 0.0;  // leaves the hull
  const VectorXd yo = basis * origin;
  double t = kInf;
  for (const PolytopeFacet& f : facets) {
    const double s = f.normal.dot(rr);
    if (s > 0.0) t = std::min(t, (f.offset + f.normal.dot(yo)) / s);
  }
  return std::max(t, 0.0);
}

PolytopeResult PolytopeWorkspace::Compute(const GraspSystem& system, const PolytopeOptions& options) {
  PolytopeResult r;
  Compute(system, options, &r);
  return r;
}

PolytopeResult ComputeTvmp(const GraspSystem& system, const PolytopeOptions& options) {
  PolytopeWorkspace workspace;
  return workspace.Compute(system, options);
}

void PolytopeWorkspace::Compute(const GraspSystem& s, const PolytopeOptions& o,
                                PolytopeResult* out) {
  const auto t_start = Clock::now();
  PolytopeResult& r = *out;
  r = PolytopeResult();
  PolytopeStats& st = r.stats;
  const int D = s.twist_dim();
  const int K = static_cast<int>(s.refs.size());
  r.origin = VectorXd::Zero(D);
  r.basis.resize(0, D);
  LpSolveOptions lp_options;
  lp_options.iteration_limit = o.iteration_limit;
  // A gauge LP changes the ray's column and the rows' right-hand side: the last basis is
  // rarely primal feasible, and the dual simplex with steepest-edge pricing takes a quarter of
  // the primal's pivots there (polytope_benchmark, 4 fingers, 16 sides: 17,000 instead of
  // 68,000). Support LPs only change the objective and stay with the primal.
  LpSolveOptions gauge_options = lp_options;
  gauge_options.method = LpMethod::kDual;
  gauge_options.steepest_edge = true;
  program_.Load(s, LiftedProgram::Mode::kPolytope, K);

  auto finish = [&](PolytopeStatus status, const std::string& reason) {
    r.status = status;
    r.reason = reason;
    st.total_seconds = Seconds(t_start);
  };
  struct SupportPoint {
    LpOutcome lp;
    VectorXd x;  // the twist of the LP's optimum
  };
  // Support LPs start from the last support LP's optimal basis, which stays primal feasible
  // when only the objective changes (the basis a gauge LP leaves is not): 25 % fewer oracle
  // seconds on 4 fingers.
  Basis support_basis;
  auto support = [&](const VectorXd& c) {
    const auto t0 = Clock::now();
    program_.SetTwistObjective(c);
    if (!support_basis.empty()) program_.lp().SetBasis(support_basis);
    SupportPoint sp{program_.Solve(lp_options), {}};
    ++st.lp_count;
    st.support_iterations += sp.lp.iterations;
    if (sp.lp.status == LpStatus::kOptimal) {
      program_.lp().GetBasis(&support_basis);
      sp.x = program_.Twist();
    }
    st.oracle_seconds += Seconds(t0);
    return sp;
  };
  auto glpk_failed = [&](const SupportPoint& sp, const std::string& what) {
    finish(PolytopeStatus::kFailed, "GLPK could not solve " + what + ": " + sp.lp.reason);
  };

  // ---- 1. Feasibility: rdot = 0 is in S_ov as soon as every REFS vertex can be held.
  {
    const SupportPoint sp = support(VectorXd::Zero(D));
    if (sp.lp.status == LpStatus::kInfeasible) {
      probe_.Load(s, LiftedProgram::Mode::kPolytope, 1);
      probe_.SetTwistObjective(VectorXd::Zero(D));
      for (int k = 0; k < K; ++k) {
        probe_.SetRefs(0, s.refs[k]);
        const LpOutcome lo = probe_.Solve(lp_options);
        ++st.lp_count;
        if (lo.status == LpStatus::kInfeasible) {
          r.failed_refs = k;
          finish(PolytopeStatus::kInfeasible,
                 "REFS vertex " + std::to_string(k) + " " + Format(s.refs[k]) +
                     " cannot be held within the joints' torque limits, so S_ov is empty");
          return;
        }
      }
      finish(PolytopeStatus::kInfeasible,
             "every REFS vertex can be held alone but not all with one set of joint torque and "
             "speed bounds, so S_ov is empty");
      return;
    }
    if (sp.lp.status != LpStatus::kOptimal) return glpk_failed(sp, "the feasibility LP");
  }

  // ---- 2. Bounding box: support along +-e_m. Any ray of S_ov has a non-zero coordinate, so
  // these 2 D LPs decide boundedness; they also fix the scale of the tolerance.
  std::vector<VectorXd> found;
  double radius = 0.0;
  for (int m = 0; m < D; ++m) {
    for (double sign : {1.0, -1.0}) {
      const VectorXd c = sign * VectorXd::Unit(D, m);
      SupportPoint sp = support(c);
      if (sp.lp.status == LpStatus::kUnbounded) {
        const auto t0 = Clock::now();
        program_.SetRecession(true);
        program_.SetTwistObjective(c);
        const LpOutcome lo = program_.Solve(lp_options);
        ++st.lp_count;
        VectorXd ray = lo.status == LpStatus::kOptimal ? program_.Twist() : VectorXd();
        program_.SetRecession(false);
        st.oracle_seconds += Seconds(t0);
        if (lo.status != LpStatus::kOptimal || !(lo.objective > 0.0) || ray.norm() == 0.0) {
          finish(PolytopeStatus::kFailed, "the support LP along " + Format(c) +
                                              " is unbounded but the recession-cone LP found no "
                                              "ray (" + ToString(lo.status) + ")");
          return;
        }
        r.unbounded_direction = ray.normalized();
        finish(PolytopeStatus::kUnbounded,
               "S_ov is unbounded: the joints do not limit the object twist along " +
                   Format(r.unbounded_direction));
        return;
      }
      if (sp.lp.status != LpStatus::kOptimal) {
        return glpk_failed(sp, "the support LP along " + Format(c));
      }
      radius = std::max(radius, sp.x.norm());
      found.push_back(std::move(sp.x));
    }
  }
  // Directions in which S_ov is thinner than this are flat: it decides the affine dimension.
  // Far below any tolerance, and far above the LPs' round-off.
  // Without the rounding, as before it: the vertex tolerance relative to the radius decides.
  const double flat = std::max((o.rounded ? o.flat_tolerance : o.tolerance) * radius, kAbsoluteFloor);

  // ---- 3. Affine hull (a linear subspace, since 0 is in S_ov). The span of the box points
  // first, then every direction orthogonal to what is known: a point off the span grows it,
  // two support values within `flat` of 0 prove the direction orthogonal to S_ov.
  MatrixXd U(D, 0), N(D, 0);
  auto grow = [](MatrixXd& X, const VectorXd& v) {
    X.conservativeResize(Eigen::NoChange, X.cols() + 1);
    X.col(X.cols() - 1) = v;
  };
  auto off_span = [&](const VectorXd& x) {
    VectorXd e = x - U * (U.transpose() * x);
    return VectorXd(e - N * (N.transpose() * e));
  };
  for (;;) {  // greedy: the box point farthest off the span, while one is farther than flat
    double best = flat;
    VectorXd pick;
    for (const VectorXd& x : found) {
      const VectorXd e = off_span(x);
      if (e.norm() > best) {
        best = e.norm();
        pick = e;
      }
    }
    if (pick.size() == 0) break;
    grow(U, pick.normalized());
  }
  while (U.cols() + N.cols() < D) {
    MatrixXd Q(D, U.cols() + N.cols());
    Q << U, N;
    const MatrixXd R = MatrixXd::Identity(D, D) - Q * Q.transpose();
    Eigen::Index axis = 0;
    R.colwise().norm().maxCoeff(&axis);
    const VectorXd c = R.col(axis).normalized();
    VectorXd pick;
    double best = flat;
    for (double sign : {1.0, -1.0}) {
      SupportPoint sp = support(sign * c);
      if (sp.lp.status != LpStatus::kOptimal) {
        return glpk_failed(sp, "the affine-hull LP along " + Format(sign * c));
      }
      const VectorXd e = off_span(sp.x);
      if (e.norm() > best) {
        best = e.norm();
        pick = e;
      }
      found.push_back(std::move(sp.x));
    }
    if (pick.size() > 0) {
      grow(U, pick.normalized());
    } else {
      grow(N, c);
    }
  }
  const int k = static_cast<int>(U.cols());
  const MatrixXd B = k == D ? MatrixXd::Identity(D, D) : CanonicalBasis(U);  // D x k
  r.affine_dimension = k;
  r.basis = B.transpose();

  if (k == 0) {  // only standing still
    r.vertices = {VectorXd::Zero(D)};
    r.volume = r.relative_volume = 0.0;
    r.volume_error_bound = 0.0;
    r.tolerance = 0.0;
    finish(PolytopeStatus::kOk, "");
    return;
  }
  if (k == 1) {  // a segment: its two support values are exact
    const VectorXd u = B.col(0);
    const SupportPoint hi = support(u);
    if (hi.lp.status != LpStatus::kOptimal) return glpk_failed(hi, "the support LP along the hull");
    const SupportPoint lo = support(-u);
    if (lo.lp.status != LpStatus::kOptimal) return glpk_failed(lo, "the support LP along the hull");
    const double y_max = hi.lp.objective, y_min = -lo.lp.objective;
    r.vertices = {u * y_max, u * y_min};
    r.origin = u * (0.5 * (y_max + y_min));
    const double half = 0.5 * (y_max - y_min);
    r.facets = {{VectorXd::Constant(1, 1.0), half}, {VectorXd::Constant(1, -1.0), half}};
    r.relative_volume = y_max - y_min;
    r.volume = 0.0;
    r.volume_error_bound = 0.0;
    r.rounding = MatrixXd::Constant(1, 1, half);
    r.rounding_center = VectorXd::Constant(1, 0.5 * (y_max + y_min));
    r.tolerance = 0.0;
    finish(PolytopeStatus::kOk, "");
    return;
  }

  // ---- 4. Rounding: an affine map y = centre + L z from rounded coordinates z to the basis
  // coordinates y = B^T rdot, in which S_ov is about as wide in every direction. Each pass takes
  // the support points along +-(the current axes), scales every axis to the width measured
  // along it, and turns the axes onto the principal axes of those points' second moment; it
  // stops once the widths agree within a factor of 2 (or the points are round within 1.5).
  // The tolerance is then measured in z, so that a thin direction (twists mix m/s and rad/s)
  // is resolved as finely, relative to its width, as a long one. Not rounded: one pass along
  // +-basis for the starting planes, and z = y.
  struct ZPlane {
    VectorXd a;  // unit in z
    double b;    // a . z <= b
  };
  std::vector<ZPlane> planes;
  MatrixXd L = MatrixXd::Identity(k, k);
  VectorXd centre = VectorXd::Zero(k);
  std::vector<std::pair<VectorXd, double>> y_planes;  // (w, h): w . y <= h, w unit in y
  constexpr int kRoundingPasses = 6;
  for (int pass = 0;; ++pass) {
    const MatrixXd W = L.inverse().transpose();  // column i: the normal in y of z_i's axis
    MatrixXd P(k, 2 * k);
    VectorXd width(k);
    y_planes.clear();  // P_out starts from the last pass's planes only (see below)
    for (int i = 0; i < k; ++i) {
      double h[2];
      for (int side = 0; side < 2; ++side) {
        const VectorXd w = (side == 0 ? 1.0 : -1.0) * W.col(i).normalized();
        const SupportPoint sp = support(B * w);
        if (sp.lp.status != LpStatus::kOptimal) return glpk_failed(sp, "a support LP of the rounding");
        P.col(2 * i + side) = B.transpose() * sp.x;
        y_planes.emplace_back(w, sp.lp.objective);
        h[side] = sp.lp.objective;
      }
      width[i] = (h[0] + h[1]) * W.col(i).norm();  // in z_i's units: z_i = W_i . (y - centre)
    }
    if (!o.rounded) {  // the basis coordinates themselves: one pass for the starting planes
      centre = P.rowwise().mean();
      st.rounding_passes = 1;
      break;
    }
    // Scale: every axis of z as wide as S_ov is along it (widths from support LPs, > flat).
    L = L * (0.5 * width).asDiagonal();
    centre = P.rowwise().mean();
    st.rounding_passes = pass + 1;
    const double widths = width.maxCoeff() / width.minCoeff();
    // Rotate: onto the principal axes of the support points' second moment (a rotation only: a
    // point set that misses a direction cannot stretch it), for the next pass to measure.
    const MatrixXd Zc = L.inverse() * (P.colwise() - centre);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Zc * Zc.transpose() / (2.0 * k));
    const VectorXd l = eig.eigenvalues().cwiseMax(0.0);
    const double moments = std::sqrt(l.maxCoeff() / std::max(l.minCoeff(), 1e-300));
    if ((pass > 0 && widths <= 2.0) || moments <= 1.5 || pass + 1 >= kRoundingPasses) break;
    if (st.lp_count + 4 * k > o.max_lps) break;  // leaves the LP budget to the outer approximation
    L = L * eig.eigenvectors();
  }
  st.rounding_aspect = [&] {
    const Eigen::JacobiSVD<MatrixXd> svd(L);
    return svd.singularValues().maxCoeff() / svd.singularValues().minCoeff();
  }();
  const Eigen::PartialPivLU<MatrixXd> L_lu(L);
  const MatrixXd L_inv = L_lu.inverse();
  const double det_L = std::abs(L.determinant());
  // A plane w . y <= h (w unit in y) in z: (L^T w) . z <= h - w . centre, scaled to a unit normal.
  auto to_z = [&](const VectorXd& w, double h) {
    const VectorXd a = L.transpose() * w;
    const double n = a.norm();
    return ZPlane{a / n, (h - w.dot(centre)) / n};
  };
  // The last pass's 2 k support planes: the earlier passes' are valid too, but each plane
  // that only touches S_ov at a vertex chops the corners of P_out into vertices that are
  // within tol of S_ov without being its vertices.
  for (const auto& [w, h] : y_planes) planes.push_back(to_z(w, h));
  const VectorXd x0 = B * centre;  // interior: the centroid of 2 k support points spanning k dims
  const VectorXd c = VectorXd::Zero(k);  // the same point in z
  // The tolerance in z: relative to the largest distance of a support point from the centre.
  double radius_z = 0.0;
  for (const ZPlane& p : planes) radius_z = std::max(radius_z, p.b);
  const double tol = std::max(o.tolerance * (o.rounded ? radius_z : radius), kAbsoluteFloor);
  r.tolerance = tol;
  r.rounding = L;
  r.rounding_center = centre;

  // ---- 5. Outer approximation in z. P_out = {z : a.z <= b} over the verified planes. Its
  // vertices come from qhull's hull of the dual points a / (b - a.c) around the interior point
  // c. Every vertex v is tested by the gauge LP along c -> v: reaching v confirms it as a
  // vertex of S_ov; stopping short at p gives, from the LP's duals, a hyperplane supporting
  // S_ov at p that cuts v off, and one support LP along its normal verifies its offset.
  struct OuterVertex {
    VectorXd y;               // z coordinates
    std::vector<int> planes;  // the planes through it
  };
  std::vector<OuterVertex> outer;
  std::vector<int> dual_vertices;  // the planes that are facets of the last P_out
  const double min_cut = 1e-3 * tol;  // a cut must separate its vertex by more than this
  Basis gauge_basis;
  // Vertices of S_ov reached by a gauge LP.
  PointGrid confirmed(tol);
  int n_confirmed = 0;
  auto is_confirmed = [&](const VectorXd& y) { return confirmed.Find(y) >= 0; };
  auto confirm = [&](const VectorXd& y) { confirmed.Insert(y, n_confirmed++); };
  bool converged = false;
  std::string limit_reason;
  int open_vertices = 0;
  for (int round = 0;; ++round) {
    if (round >= o.max_rounds) {
      limit_reason = "max_rounds (" + std::to_string(o.max_rounds) + ") reached";
      break;
    }
    st.rounds = round + 1;
    // Vertices of P_out: the facets of the dual hull.
    {
      MatrixXd Q(k, static_cast<Eigen::Index>(planes.size()));
      for (size_t i = 0; i < planes.size(); ++i) {
        const double slack = planes[i].b - planes[i].a.dot(c);
        if (!(slack > 0.0)) {
          finish(PolytopeStatus::kFailed, "the interior point lies on a verified facet (slack " +
                                              std::to_string(slack) + "); the hull is too thin");
          return;
        }
        Q.col(static_cast<Eigen::Index>(i)) = planes[i].a / slack;
      }
      const auto t0 = Clock::now();
      ConvexHull dual;
      try {
        dual = ComputeConvexHull(Q);
      } catch (const Error& e) {
        st.hull_seconds += Seconds(t0);
        finish(PolytopeStatus::kFailed, e.what());
        return;
      }
      st.hull_seconds += Seconds(t0);
      ++st.hull_calls;
      st.joggled_hulls += dual.joggled;
      dual_vertices = dual.vertices;
      outer.clear();
      PointGrid seen_vertices(tol);  // a joggled hull splits a degenerate vertex: merge them
      for (const HullFacet& f : dual.facets) {
        if (!(f.offset > 0.0)) {
          finish(PolytopeStatus::kFailed, "the outer approximation is unbounded (dual facet "
                                          "through the interior point)");
          return;
        }
        const VectorXd y = c + f.normal / f.offset;
        const int same = seen_vertices.Find(y);
        if (same >= 0) {
          outer[same].planes.insert(outer[same].planes.end(), f.vertices.begin(), f.vertices.end());
        } else {
          seen_vertices.Insert(y, static_cast<int>(outer.size()));
          outer.push_back({y, f.vertices});
        }
      }
      for (OuterVertex& v : outer) {
        std::sort(v.planes.begin(), v.planes.end());
        v.planes.erase(std::unique(v.planes.begin(), v.planes.end()), v.planes.end());
      }
    }
    std::vector<const OuterVertex*> open;
    for (const OuterVertex& v : outer) {
      if (!is_confirmed(v.y)) open.push_back(&v);
    }
    open_vertices = static_cast<int>(open.size());
    // Consecutive gauge LPs along nearby rays start from a nearby optimal basis: a greedy
    // nearest-neighbour tour of the ray directions. Quadratic, but a quarter of the simplex
    // pivots of a k-d tree order here, and cheap next to the LPs.
    {
      MatrixXd dirs(k, static_cast<Eigen::Index>(open.size()));
      for (size_t i = 0; i < open.size(); ++i) {
        dirs.col(static_cast<Eigen::Index>(i)) = (open[i]->y - c).normalized();
      }
      std::vector<char> used(open.size(), 0);
      std::vector<const OuterVertex*> tour;
      size_t cur = 0;
      for (size_t step = 0; step < open.size(); ++step) {
        used[cur] = 1;
        tour.push_back(open[cur]);
        double best = -2.0;
        size_t next = cur;
        for (size_t j = 0; j < open.size(); ++j) {
          if (used[j]) continue;
          const double cosine = dirs.col(static_cast<Eigen::Index>(cur)).dot(dirs.col(static_cast<Eigen::Index>(j)));
          if (cosine > best) {
            best = cosine;
            next = j;
          }
        }
        cur = next;
      }
      open.swap(tour);
    }
    if (open.empty()) {
      converged = true;
      break;
    }
    std::vector<ZPlane> cuts;
    bool out_of_lps = false;
    for (const OuterVertex* v : open) {
      // A vertex that a cut found in this round already removes: no LP for it.
      bool doomed = false;
      for (const ZPlane& p : cuts) doomed |= p.a.dot(v->y) > p.b + min_cut;
      if (doomed) continue;
      if (st.lp_count + 2 > o.max_lps) {
        out_of_lps = true;
        break;
      }
      const VectorXd d = v->y - c;
      const auto t0 = Clock::now();
      program_.SetGauge(x0, B * (L * d));
      // Gauge LPs start from the last gauge LP's basis, not from a support LP's in between.
      if (!gauge_basis.empty()) program_.lp().SetBasis(gauge_basis);
      const LpOutcome g = program_.Solve(gauge_options);
      program_.lp().GetBasis(&gauge_basis);
      ++st.lp_count;
      st.gauge_iterations += g.iterations;
      st.gauge_attempts += g.attempts;
      const VectorXd pi = g.status == LpStatus::kOptimal ? program_.RayDual() : VectorXd();
      st.oracle_seconds += Seconds(t0);
      if (g.status != LpStatus::kOptimal) {
        finish(PolytopeStatus::kFailed,
               std::string("GLPK could not solve a gauge LP (") + ToString(g.status) + "): " + g.reason);
        return;
      }
      const double t = g.objective;
      if ((1.0 - t) * d.norm() <= tol) {
        confirm(v->y);
        continue;
      }
      const VectorXd a_y = -(B.transpose() * pi);
      if (!(a_y.norm() > 0.0)) {
        finish(PolytopeStatus::kFailed, "a gauge LP stopped short of an outer vertex without a "
                                        "supporting hyperplane (zero duals)");
        return;
      }
      const VectorXd w = a_y.normalized();
      const SupportPoint sp = support(B * w);
      if (sp.lp.status != LpStatus::kOptimal) return glpk_failed(sp, "a facet's support LP");
      const ZPlane cut = to_z(w, sp.lp.objective);
      // A ray nearly parallel to the facet it leaves through cuts v off by less than the
      // distance from v to b; a cut that separates v by less than 1e-3 tol would only carve
      // features below the tolerance: v counts as on S_ov's boundary.
      const double separation = cut.a.dot(v->y) - cut.b;
      if (separation <= min_cut) {
        ++st.grazing_vertices;
        confirm(v->y);
        continue;
      }
      cuts.push_back(cut);
    }
    planes.insert(planes.end(), cuts.begin(), cuts.end());
    if (out_of_lps) {
      limit_reason = "max_lps (" + std::to_string(o.max_lps) + ") reached";
      break;
    }
    if (cuts.empty()) {  // every open vertex confirmed: P_out stands, no need for its hull again
      converged = true;
      break;
    }
  }
  st.points_kept = static_cast<int>(outer.size());

  // ---- 6. Vertices, facets, volumes. The facets are the planes of P_out that are not
  // redundant; the volume is the one of the polytope they bound.
  const int nv = static_cast<int>(outer.size());
  MatrixXd V(k, nv);
  for (int i = 0; i < nv; ++i) V.col(i) = outer[i].y;
  auto to_y = [&](const VectorXd& z) { return VectorXd(centre + L * z); };
  VectorXd ybar = VectorXd::Zero(k);
  for (int i = 0; i < nv; ++i) ybar += to_y(V.col(i)) / nv;
  r.origin = B * ybar;
  for (int i = 0; i < nv; ++i) r.vertices.push_back(B * to_y(V.col(i)));
  std::vector<ZPlane> facet_planes;
  double inradius = kInf;  // of P_out about c, in z
  std::vector<std::vector<int>> seen;
  for (int i : dual_vertices) {
    const ZPlane& p = planes[i];
    // A plane of P_out that is not redundant meets it in a facet: its vertices on it (within
    // 2 tol) span k - 1 dimensions. One that touches P_out in a lower-dimensional face only is
    // redundant; so is a second plane through the same vertices.
    std::vector<int> on;
    for (int j = 0; j < nv; ++j) {
      if (std::abs(p.a.dot(V.col(j)) - p.b) <= 2.0 * tol) on.push_back(j);
    }
    if (static_cast<int>(on.size()) < k) continue;
    if (std::find(seen.begin(), seen.end(), on) != seen.end()) continue;
    MatrixXd E(k, static_cast<Eigen::Index>(on.size()) - 1);
    for (size_t j = 1; j < on.size(); ++j) E.col(static_cast<Eigen::Index>(j) - 1) = V.col(on[j]) - V.col(on[0]);
    if (Rank(E, 10.0 * tol) < k - 1) continue;
    seen.push_back(on);
    facet_planes.push_back(p);
    inradius = std::min(inradius, p.b - p.a.dot(c));
    // a . z <= b  <=>  (L^-T a) . (y - centre) <= b, unit in y, offset about ybar.
    const VectorXd w = L_inv.transpose() * p.a;
    const double n = w.norm();
    r.facets.push_back({w / n, (p.b + w.dot(centre - ybar)) / n});
  }
  // vol(S_ov) <= vol(P_out) <= (rho / (rho - tol))^k vol(S_ov) with rho the inradius of P_out
  // about c: every vertex of P_out is within tol of S_ov, so S_ov holds the ball of radius
  // rho - tol about c, and P_out lies within tol of S_ov.
  r.volume_error_bound = inradius > tol ? std::pow(inradius / (inradius - tol), k) - 1.0 : kInf;
  if (o.volume) {
    const auto t0 = Clock::now();
    try {
      // The face decomposition over the facets; qhull's volume of P_out's vertices when it
      // cannot be formed (more planes than its key holds, or a dual facet through c).
      bool done = false;
      if (static_cast<int>(facet_planes.size()) > k) {
        try {
          std::vector<Plane> fp;
          for (const ZPlane& p : facet_planes) fp.push_back({p.a, p.b});
          SimpleVolume faces(fp, c);
          r.relative_volume = faces.Volume() * det_L;
          done = true;
        } catch (const Error&) {
          // falls back to qhull below
        }
      }
      if (!done) {
        ++st.qhull_volumes;
        r.relative_volume = ComputeConvexHull(V, true).volume * det_L;
      }
    } catch (const Error& e) {
      st.volume_seconds += Seconds(t0);
      finish(PolytopeStatus::kFailed, std::string("volume: ") + e.what());
      return;
    }
    st.volume_seconds += Seconds(t0);
    r.volume = k == D ? r.relative_volume : 0.0;
  }
  if (converged) {
    finish(PolytopeStatus::kOk, "");
  } else {
    finish(PolytopeStatus::kLimit, limit_reason + " with " + std::to_string(open_vertices) +
                                       " vertices unconfirmed; the vertices, facets and volume "
                                       "are those of the outer approximation found so far");
  }
}

}  // namespace tvmmp
