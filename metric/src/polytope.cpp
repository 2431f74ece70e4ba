#include "tvmmp/metric/polytope.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include "tvmmp/error.h"
#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/point_grid.h"

namespace tvmmp {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Absolute floor of the facet tolerance [m/s, rad/s]: below this a twist is standing still.
constexpr double kAbsoluteFloor = 1e-12;
// Relative floor of the tolerance: the LPs' round-off (GLPK's simplex agrees with its exact
// rational one to about 3e-10 of the support values here). A tolerance of 0 means this: the
// exact polytope, to round-off.
constexpr double kRoundOff = 1e-10;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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

constexpr int kMaxDim = 8;  // ComputeConvexHull's limit

// A set of at most kMaxDim planes (indices below 0xffff), sorted, packed 16 bits per plane
// (index + 1) into a 128-bit key: a face of a simple polytope is the set of planes it lies on.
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
  PlaneSet Without(int plane) const {
    PlaneSet g;
    for (int i = 0; i < n; ++i) {
      if (p[i] != plane) g.p[g.n++] = p[i];
    }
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
using PlaneKey = std::pair<std::uint64_t, std::uint64_t>;
struct PlaneKeyHash {
  size_t operator()(const PlaneKey& k) const {
    const std::uint64_t h = k.first * 0x9E3779B97F4A7C15ull ^ k.second * 0xC2B2AE3D27D4EB4Full;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

// A simple polytope {z : a_i . z <= b_i}: its vertices, each with the k planes it lies on.
struct SimpleVertices {
  std::vector<VectorXd> z;
  std::vector<PlaneSet> planes;
  bool joggled = false;
};

// The vertices of {z : a_i . z <= b_i} around the interior point c, from one qhull run on the
// dual points a_i / (b_i - a_i . c) with joggled input: its facets are simplices, so the
// polytope comes out simple (a degenerate vertex is split into coincident ones, each on k
// planes). Vertices within `merge` of each other whose planes all pass within `merge` of one
// point are put at that point, the same for each (see below). Throws Error.
SimpleVertices SimpleFromPlanes(const std::vector<Plane>& planes, const VectorXd& c, double merge) {
  const int k = static_cast<int>(c.size());
  if (k > kMaxDim || planes.size() >= 0xffff) {
    throw Error("outer approximation: " + std::to_string(planes.size()) + " planes in " + std::to_string(k) +
                "-D is beyond the face lattice's key");
  }
  MatrixXd Q(k, static_cast<Eigen::Index>(planes.size()));
  for (size_t i = 0; i < planes.size(); ++i) {
    const double slack = planes[i].b - planes[i].a.dot(c);
    if (!(slack > 0.0)) {
      throw Error("the interior point lies on a verified facet (slack " + std::to_string(slack) +
                  "); the hull is too thin");
    }
    Q.col(static_cast<Eigen::Index>(i)) = planes[i].a / slack;
  }
  const ConvexHull dual = ComputeConvexHull(Q, false, true);
  SimpleVertices out;
  out.joggled = dual.joggled;
  MatrixXd A(k, k);
  VectorXd residual(k);
  for (const HullFacet& f : dual.facets) {
    if (!(f.offset > 0.0) || static_cast<int>(f.vertices.size()) != k) {
      throw Error("the outer approximation is unbounded (dual facet through the interior point)");
    }
    // The joggled hull places the vertex within its joggle (~1e-8 relative): it moves to the
    // nearest point on all its k planes, by the least-squares step of smallest norm. At a
    // degenerate vertex some of the k planes are dependent: the step then keeps to the
    // intersection of the independent ones.
    VectorXd y = c + f.normal / f.offset;
    PlaneSet set;
    for (int i = 0; i < k; ++i) {
      A.row(i) = planes[f.vertices[i]].a.transpose();
      residual[i] = planes[f.vertices[i]].b - A.row(i).dot(y);
      set = set.With(f.vertices[i]);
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
    out.z.push_back(std::move(y));
    out.planes.push_back(set);
  }
  // The copies of a degenerate vertex: each was moved onto its own k planes, some of them
  // nearly dependent, so along their common direction it keeps the joggle (seen up to 4e-8 of
  // the radius). Cut by one plane, such copies could fall on both sides of it and make the cut
  // inconsistent. Each cluster of copies goes to the least-squares point of every plane
  // through any of them, bit for bit the same point for all.
  const int n = static_cast<int>(out.z.size());
  std::vector<int> root(n);
  for (int i = 0; i < n; ++i) root[i] = i;
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  {
    PointGrid grid(merge);
    std::vector<int> near;
    for (int i = 0; i < n; ++i) {
      near.clear();
      grid.FindAll(out.z[i], &near);
      for (const int j : near) root[find(j)] = find(i);
      grid.Insert(out.z[i], i);
    }
  }
  std::vector<std::vector<int>> clusters(n);
  for (int i = 0; i < n; ++i) clusters[find(i)].push_back(i);
  std::vector<int> through;
  for (const std::vector<int>& cluster : clusters) {
    if (cluster.size() < 2) continue;
    through.clear();
    for (const int i : cluster) through.insert(through.end(), out.planes[i].p.begin(), out.planes[i].p.begin() + k);
    std::sort(through.begin(), through.end());
    through.erase(std::unique(through.begin(), through.end()), through.end());
    MatrixXd M(static_cast<Eigen::Index>(through.size()), k);
    VectorXd rhs(M.rows());
    for (Eigen::Index r = 0; r < M.rows(); ++r) {
      M.row(r) = planes[through[r]].a.transpose();
      rhs[r] = planes[through[r]].b;
    }
    // From the cluster's mean, the least-squares step of smallest norm: where the planes are
    // dependent, the point stays where the copies are.
    VectorXd y = VectorXd::Zero(k);
    for (const int i : cluster) y += out.z[i] / static_cast<double>(cluster.size());
    Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-8);
    y += svd.solve(rhs - M * y);
    double spread = 0.0;
    for (const int i : cluster) spread = std::max(spread, (out.z[i] - y).norm());
    if (!(spread <= merge && (M * y - rhs).lpNorm<Eigen::Infinity>() <= merge)) continue;
    for (const int i : cluster) out.z[i] = y;
  }
  return out;
}

// Volume of a simple polytope {z : a_i . z <= b_i} given by its vertices and the planes each
// lies on, by the pyramid decomposition over its faces: vol_j(F) = sum over the facets G of F of
// h_F(G) vol_{j-1}(G) / j, with h_F(G) the signed distance within aff(F) from c_F (the centroid
// of F's vertices) to G's plane and vol_0 = 1; a face is a set of planes. Cheap where qhull's
// own volume of thousands of 6-D vertices lying by hundreds on each facet is not.
//
// The distance is taken from G's plane a . z = b: (a . c_G - a . c_F) / |P_F a|, with c_G the
// mean of G's vertices (on the plane to round-off; the mean takes a vertex's offset from it out
// to first order) and P_F the projector onto F's directions (found from F's vertices), so a
// face needs nothing of its
// facets but their volumes, and the memo keeps only those (it kept every face's centroid and
// directions: 4.4 million doubles on 4 fingers, 16 sides, and a third of the time in page
// faults). Where the plane is nearly parallel to F (|P_F a| < kTilt) the distance is taken from
// G's vertices instead: dividing by a small |P_F a| magnifies a vertex's offset from its plane
// (with 1e-6 as the threshold, the 6-D instance elongated_6d.yaml at 1e-6 came out 3.2e-6 from
// the distances taken from vertices everywhere; with 1e-2, 3.5e-10). An edge's length comes
// from its vertices, with no memo entry.
class SimpleVolume {
 public:
  static constexpr double kTilt = 1e-2;

  SimpleVolume(int k, const std::vector<const VectorXd*>& z, std::vector<PlaneSet> planes_of,
               const std::vector<Plane>& planes)
      : k_(k),
        vertices_(k, static_cast<Eigen::Index>(z.size())),
        planes_of_(std::move(planes_of)),
        normals_(k, static_cast<Eigen::Index>(planes.size())) {
    double size = 0.0;
    for (size_t i = 0; i < z.size(); ++i) {
      vertices_.col(static_cast<Eigen::Index>(i)) = *z[i];
      size = std::max(size, z[i]->norm());
    }
    for (size_t i = 0; i < planes.size(); ++i) normals_.col(static_cast<Eigen::Index>(i)) = planes[i].a;
    flat2_ = 1e-24 * size * size;
  }
  double Volume() {
    std::vector<int> all(planes_of_.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    scratch_.assign(k_ + 1, Scratch());
    for (Scratch& w : scratch_) w.bucket.resize(static_cast<size_t>(normals_.cols()));
    memo_.Reserve(4 * planes_of_.size());
    return Face(PlaneSet(), all);
  }

 private:
  // Face volume by key: open addressing with linear probing in a power-of-two table of at most
  // half load, one cache line per lookup (the memo's lookups were 40 % of the face recursion
  // with a node-based map).
  class FaceTable {
   public:
    void Reserve(size_t n) {
      size_t slots = 1024;
      while (slots < 2 * n) slots *= 2;
      if (slots > slots_.size()) Rehash(slots);
    }
    bool Find(const PlaneKey& key, double* volume) const {
      if (slots_.empty()) return false;
      for (size_t i = Hash(key) & mask_;; i = (i + 1) & mask_) {
        const Slot& s = slots_[i];
        if (!s.used) return false;
        if (s.lo == key.first && s.hi == key.second) {
          *volume = s.volume;
          return true;
        }
      }
    }
    void Insert(const PlaneKey& key, double volume) {
      if (2 * (size_ + 1) > slots_.size()) Rehash(std::max<size_t>(1024, 2 * slots_.size()));
      size_t i = Hash(key) & mask_;
      while (slots_[i].used) i = (i + 1) & mask_;
      slots_[i] = {key.first, key.second, volume, true};
      ++size_;
    }

   private:
    struct Slot {
      std::uint64_t lo = 0, hi = 0;
      double volume = 0.0;
      bool used = false;
    };
    static size_t Hash(const PlaneKey& k) { return PlaneKeyHash()(k); }
    void Rehash(size_t slots) {
      std::vector<Slot> old;
      old.swap(slots_);
      slots_.assign(slots, Slot());
      mask_ = slots_.size() - 1;
      size_ = 0;
      for (const Slot& s : old) {
        if (s.used) Insert({s.lo, s.hi}, s.volume);
      }
    }
    std::vector<Slot> slots_;
    size_t mask_ = 0, size_ = 0;
  };

  // Gram-Schmidt on the vertex of `verts` farthest from the span found so far, up to `j` times,
  // from `centre`, into w.directions: how many directions stand out by more than 1e-12 of the
  // polytope's size.
  struct Scratch;
  int Directions(const std::vector<int>& verts, const VectorXd& centre, int j, Scratch& w) const {
    w.directions.resize(k_, j);
    int found = 0;
    for (; found < j; ++found) {
      double best = 0.0;
      for (int v : verts) {
        w.e = vertices_.col(v) - centre;
        for (int i = 0; i < found; ++i) w.e -= w.directions.col(i).dot(w.e) * w.directions.col(i);
        const double n2 = w.e.squaredNorm();
        if (n2 > best) {
          best = n2;
          w.best = w.e;
        }
      }
      if (!(best > flat2_)) break;
      w.directions.col(found) = w.best / std::sqrt(best);
    }
    return found;
  }

  // The j-volume of the face on the planes S with vertices `verts` (sorted), j = k - |S|.
  double Face(const PlaneSet& S, const std::vector<int>& verts) {
    const int j = k_ - S.n;
    Scratch& w = scratch_[S.n];  // sized once in Volume(), so the parents' stay in place
    w.centre = VectorXd::Zero(k_);
    for (int v : verts) w.centre += vertices_.col(v);
    w.centre /= static_cast<double>(verts.size());
    if (j == 1) {
      // An edge: each of its (two) vertices is its facet, at its distance from the centroid.
      double length = 0.0;
      for (int v : verts) length += (vertices_.col(v) - w.centre).norm();
      return length;
    }
    const auto key = S.Key();
    double volume = 0.0;
    if (memo_.Find(key, &volume)) return volume;
    // Its directions from the vertex positions themselves: at a degenerate vertex the planes of
    // a face of the joggled hull can be dependent, its vertices are not. A face that spans fewer
    // than j directions (coincident vertices: a degenerate vertex split into simple ones) has no
    // j-volume, and is not decomposed further.
    const bool full = j == k_;
    if (!full && Directions(verts, w.centre, j, w) < j) {
      memo_.Insert(key, 0.0);
      return 0.0;
    }
    // The facets of this face: one per plane through some of its vertices and not in S, with
    // those vertices (one pass, into a bucket per plane; the vertices stay sorted).
    w.touched.clear();
    for (int v : verts) {
      const PlaneSet& on = planes_of_[v];
      for (int i = 0; i < on.n; ++i) {
        const int p = on.p[i];
        if (S.Has(p)) continue;
        std::vector<int>& bucket = w.bucket[p];
        if (bucket.empty()) w.touched.push_back(p);
        bucket.push_back(v);
      }
    }
    double sum = 0.0;
    for (int p : w.touched) {
      const double g = Face(S.With(p), w.bucket[p]);
      if (g != 0.0) {
        const auto a = normals_.col(p);
        double tilt = 1.0;  // |P_F a|
        if (!full) {
          w.e.noalias() = w.directions.transpose() * a;
          tilt = w.e.norm();
        }
        // G's plane, at the mean of G's vertices on it (a vertex of a rebuilt P_out can sit
        // off its planes by up to 1e-2 tol: the mean takes that offset out to first order).
        double on = 0.0;
        for (int v : w.bucket[p]) on += a.dot(vertices_.col(v));
        on /= static_cast<double>(w.bucket[p].size());
        if (tilt >= kTilt) {
          sum += (on - a.dot(w.centre)) / tilt * g;
        } else {
          sum += DistanceToHull(w.centre, w.bucket[p], j - 1) * g;
        }
      }
      w.bucket[p].clear();
    }
    volume = sum / j;
    memo_.Insert(key, volume);
    return volume;
  }

  // Distance from x to the affine hull of the vertices `verts`, which span `j` directions.
  double DistanceToHull(const VectorXd& x, const std::vector<int>& verts, int j) const {
    Scratch w;
    VectorXd centre = VectorXd::Zero(k_);
    for (int v : verts) centre += vertices_.col(v);
    centre /= static_cast<double>(verts.size());
    const int found = Directions(verts, centre, j, w);
    VectorXd e = x - centre;
    for (int i = 0; i < found; ++i) e -= w.directions.col(i).dot(e) * w.directions.col(i);
    return e.norm();
  }

  // Per recursion depth, reused from face to face.
  struct Scratch {
    VectorXd centre, e, best;
    MatrixXd directions;
    std::vector<std::vector<int>> bucket;  // per plane: the face's vertices on it
    std::vector<int> touched;              // the planes with a bucket
  };
  int k_ = 0;
  double flat2_ = 0.0;  // a face thinner than sqrt(flat2_) in one of its directions is flat
  MatrixXd vertices_;   // k x n
  std::vector<PlaneSet> planes_of_;
  MatrixXd normals_;  // k x planes
  FaceTable memo_;
  std::vector<Scratch> scratch_;
};

// A point of the convex hull of the columns of P nearest the origin (to within 1e-12 of the
// largest squared norm), by Wolfe's minimum-norm-point algorithm; its norm bounds the
// distance from the origin to the hull from above (it is a convex combination of columns).
// It stops as soon as the distance is known to be at most `decide` (the norm returned is) or
// more (the norm returned is then more too).
double HullDistance(const MatrixXd& P, double decide) {
  const int m = static_cast<int>(P.cols());
  const VectorXd norms = P.colwise().squaredNorm();
  Eigen::Index first = 0;
  norms.minCoeff(&first);
  const double scale = norms.maxCoeff();
  std::vector<int> corral{static_cast<int>(first)};
  std::vector<double> weight{1.0};
  VectorXd x = P.col(first);
  MatrixXd M;
  VectorXd rhs;
  for (int major = 0; major < 4 * m + 8; ++major) {
    // x is in the hull, so |x| bounds the distance from above; every point of the hull has
    // x . p >= lowest, so lowest / |x| bounds it from below.
    const double x2 = x.squaredNorm();
    if (x2 <= decide * decide) break;
    Eigen::Index j = 0;
    const double lowest = (P.transpose() * x).minCoeff(&j);
    if (lowest > decide * std::sqrt(x2)) break;
    if (x2 - lowest <= 1e-12 * scale) break;  // x is the nearest point
    if (std::find(corral.begin(), corral.end(), static_cast<int>(j)) != corral.end()) break;
    corral.push_back(static_cast<int>(j));
    weight.push_back(0.0);
    for (int minor = 0; minor <= m; ++minor) {
      // The nearest point of the corral's affine hull: [G 1; 1^T 0] (alpha, mu) = (0, 1).
      const int n = static_cast<int>(corral.size());
      M.resize(n + 1, n + 1);
      rhs = VectorXd::Zero(n + 1);
      rhs[n] = 1.0;
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b <= a; ++b) M(a, b) = M(b, a) = P.col(corral[a]).dot(P.col(corral[b]));
        M(a, n) = M(n, a) = 1.0;
      }
      M(n, n) = 0.0;
      const VectorXd alpha = M.fullPivLu().solve(rhs).head(n);
      if (!alpha.allFinite()) break;
      if ((alpha.array() > 1e-14).all()) {
        for (int a = 0; a < n; ++a) weight[a] = alpha[a];
        break;
      }
      // Step from the weights towards alpha until one weight reaches 0; drop it.
      double theta = 1.0;
      for (int a = 0; a < n; ++a) {
        if (alpha[a] <= 1e-14) theta = std::min(theta, weight[a] / (weight[a] - alpha[a]));
      }
      std::vector<int> kept;
      std::vector<double> kept_weight;
      for (int a = 0; a < n; ++a) {
        const double w = weight[a] + theta * (alpha[a] - weight[a]);
        if (w > 1e-14) {
          kept.push_back(corral[a]);
          kept_weight.push_back(w);
        }
      }
      corral.swap(kept);
      weight.swap(kept_weight);
      if (corral.empty()) return std::sqrt(norms[first]);
    }
    double total = 0.0;
    for (double w : weight) total += w;
    x.setZero();
    for (size_t a = 0; a < corral.size(); ++a) x += (weight[a] / total) * P.col(corral[a]);
  }
  return x.norm();
}

// The reported polytope from P_out's vertices (each with the k planes it lies on): its extreme
// points once each, and its facets.
//  - Points: vertices within `merge` of one another (the copies of a degenerate vertex, which
//    round-off and the cuts' margins place apart) become one, their mean.
//  - Facets: the planes whose points span k - 1 dimensions (to `flat`); a plane that meets the
//    points in a lower-dimensional face only is not one.
//  - A point whose facets' normals span fewer than k directions lies inside an edge or a face of
//    the others and is dropped (then the facets are decided again without it).
struct ExtremeSet {
  std::vector<VectorXd> points;
  std::vector<int> facets;  // indices into the planes
  int merged = 0;           // copies folded into another
  int dropped = 0;          // points inside an edge or face
};
ExtremeSet ExtremePoints(const std::vector<const VectorXd*>& z, const std::vector<PlaneSet>& on,
                         const std::vector<Plane>& planes, double merge, double flat) {
  ExtremeSet out;
  const int n = static_cast<int>(z.size());
  if (n == 0) return out;
  const int k = static_cast<int>(z[0]->size());
  // Cluster c: its point (the mean of its members, each within `merge` of the first, its
  // leader: no chains), and the planes through any of its members.
  std::vector<VectorXd> point;
  std::vector<std::vector<int>> through;
  std::vector<int> members;
  std::vector<int> cluster_of(n);
  {
    PointGrid leaders(merge);
    std::vector<int> near;
    for (int i = 0; i < n; ++i) {
      near.clear();
      leaders.FindAll(*z[i], &near);
      int c = -1;
      double best = kInf;
      for (const int j : near) {
        const double d = (*z[i] - point[j] / static_cast<double>(members[j])).squaredNorm();
        if (d < best) {
          best = d;
          c = j;
        }
      }
      if (c < 0) {
        c = static_cast<int>(point.size());
        leaders.Insert(*z[i], c);
        point.push_back(VectorXd::Zero(k));
        through.emplace_back();
        members.push_back(0);
      }
      cluster_of[i] = c;
      point[c] += *z[i];
      ++members[c];
      through[c].insert(through[c].end(), on[i].p.begin(), on[i].p.begin() + on[i].n);
    }
  }
  const int m = static_cast<int>(point.size());
  out.merged = n - m;
  for (int c = 0; c < m; ++c) {
    point[c] /= static_cast<double>(members[c]);
    std::sort(through[c].begin(), through[c].end());
    through[c].erase(std::unique(through[c].begin(), through[c].end()), through[c].end());
  }
  std::vector<char> kept(m, 1);
  std::vector<char> facet(planes.size(), 0);
  auto decide_facets = [&] {
    std::vector<std::vector<int>> holds(planes.size());
    for (int c = 0; c < m; ++c) {
      if (!kept[c]) continue;
      for (const int p : through[c]) holds[p].push_back(c);
    }
    for (size_t p = 0; p < planes.size(); ++p) {
      const std::vector<int>& h = holds[p];
      facet[p] = 0;
      if (static_cast<int>(h.size()) < k) continue;
      MatrixXd E(k, static_cast<Eigen::Index>(h.size()) - 1);
      for (size_t j = 1; j < h.size(); ++j) E.col(static_cast<Eigen::Index>(j) - 1) = point[h[j]] - point[h[0]];
      facet[p] = Rank(E, flat) >= k - 1;
    }
  };
  decide_facets();
  // A point with a member whose k planes are all facets is a vertex (P_out's, on k independent
  // planes): no rank to take (most points; the SVDs were a tenth of the 4-finger benchmark).
  std::vector<char> simple(m, 0);
  for (int i = 0; i < n; ++i) {
    bool all = true;
    for (int j = 0; j < on[i].n && all; ++j) all = facet[on[i].p[j]] != 0;
    if (all) simple[cluster_of[i]] = 1;
  }
  MatrixXd A(k, 0);
  for (int c = 0; c < m; ++c) {
    if (simple[c]) continue;
    A.resize(k, static_cast<Eigen::Index>(through[c].size()));
    Eigen::Index cols = 0;
    for (const int p : through[c]) {
      if (facet[p]) A.col(cols++) = planes[p].a;
    }
    if (cols < k || Rank(A.leftCols(cols), 1e-9) < k) {
      kept[c] = 0;
      ++out.dropped;
    }
  }
  if (out.dropped > 0) decide_facets();
  for (int c = 0; c < m; ++c) {
    if (kept[c]) out.points.push_back(point[c]);
  }
  for (size_t p = 0; p < planes.size(); ++p) {
    if (facet[p]) out.facets.push_back(static_cast<int>(p));
  }
  return out;
}

// The outer approximation P_out = {z : a_i . z <= b_i} as a simple polytope (every vertex on
// exactly k planes) under cuts, by the double description method: a cut removes the vertices
// beyond it (found by walking the edges from the one the cut was made for, a convex region),
// every edge from a removed vertex to a kept one gets a new vertex where it crosses the plane,
// and the new vertices' edges within the plane pair up by their k - 1 planes. A vertex within
// a margin (1e-6 tol) of the plane counts as kept, which keeps P_out simple (vertices may
// coincide). A cut costs in proportion to the vertices it touches, where qhull's dual hull of
// every plane, round after round, was a third of the time at 15,000 vertices. (Keeping the
// volume by subtracting each removed cap's own face lattice was tried: the caps together held
// seven times the vertices of the final P_out, so its face lattice is computed once, at the end.)
class OuterPolytope {
 public:
  struct Vertex {
    VectorXd z;
    PlaneSet planes;     // the k planes it lies on
    int generation = 0;  // cuts between it and the starting P_out
    bool alive = true;
    bool confirmed = false;
  };

  // A fresh start from every plane (qhull, joggled). Throws Error.
  void Build(const std::vector<Plane>& planes, const VectorXd& c, double merge) {
    k_ = static_cast<int>(c.size());
    SimpleVertices sv = SimpleFromPlanes(planes, c, merge);
    joggled_ = sv.joggled;
    vertices_.clear();
    edges_.clear();
    for (size_t i = 0; i < sv.z.size(); ++i) {
      vertices_.push_back({std::move(sv.z[i]), sv.planes[i], 0, true, false});
    }
    for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
      for (int i = 0; i < k_; ++i) {
        const int p = vertices_[v].planes.p[i];
        auto [it, inserted] = edges_.try_emplace(vertices_[v].planes.Without(p).Key(), std::array<int, 2>{v, -1});
        if (!inserted) it->second[1] = v;
      }
    }
  }

  // Cuts P_out with planes[h], starting at the vertex `from` beyond it; the removed vertices
  // and the new ones (generation `generation`) in *removed and *created. False, with P_out
  // unchanged, when the vertices beyond the plane (by more than eps) do not form a consistent
  // cap (round-off on vertices nearly on the plane): another eps, or Build() again.
  bool Cut(const std::vector<Plane>& planes, int h, int from, int generation, double eps, std::vector<int>* removed,
           std::vector<int>* created) {
    const Plane& H = planes[h];
    removed->clear();
    created->clear();
    ++stamp_;
    mark_.resize(vertices_.size(), 0);
    auto beyond = [&](int v) { return H.a.dot(vertices_[v].z) - H.b; };
    if (!(beyond(from) > std::abs(eps))) return false;
    mark_[from] = stamp_;
    removed->push_back(from);
    for (size_t q = 0; q < removed->size(); ++q) {
      const int u = (*removed)[q];
      for (int i = 0; i < k_; ++i) {
        const int w = Neighbour(u, vertices_[u].planes.p[i]);
        if (w < 0) return false;
        if (mark_[w] != stamp_ && beyond(w) > eps) {
          mark_[w] = stamp_;
          removed->push_back(w);
        }
      }
    }
    // Every edge from a removed vertex u to a kept one w gets a new vertex where it crosses the
    // plane; edges between two removed vertices go. Nothing changes until the cap is known to
    // be consistent.
    fresh_.clear();
    dropped_.clear();
    for (int u : *removed) {
      const double eu = beyond(u);
      for (int i = 0; i < k_; ++i) {
        const PlaneSet edge = vertices_[u].planes.Without(vertices_[u].planes.p[i]);
        const int w = Neighbour(u, vertices_[u].planes.p[i]);
        if (mark_[w] == stamp_) {
          if (u < w) dropped_.push_back(edge.Key());
          continue;
        }
        const double s = std::clamp(eu / (eu - beyond(w)), 0.0, 1.0);
        fresh_.push_back(
            {vertices_[u].z + s * (vertices_[w].z - vertices_[u].z), edge.With(h), generation, true, false});
        fresh_ends_.resize(fresh_.size());
        fresh_ends_.back() = {u, w};
      }
    }
    // Edges within the plane: the new vertices on the same k - 1 planes, two by two.
    const int base = static_cast<int>(vertices_.size());
    pairs_.clear();
    for (int x = 0; x < static_cast<int>(fresh_.size()); ++x) {
      const PlaneSet& on = fresh_[x].planes;
      for (int i = 0; i < k_; ++i) {
        if (on.p[i] == h) continue;
        auto [it, inserted] = pairs_.try_emplace(on.Without(on.p[i]).Key(), std::array<int, 2>{base + x, -1});
        if (inserted) continue;
        if (it->second[1] >= 0) return false;  // a third vertex on one edge
        it->second[1] = base + x;
      }
    }
    for (const auto& [key, ends] : pairs_) {
      if (ends[1] < 0) return false;  // an edge with one end
    }
    // Consistent: commit.
    for (const PlaneKey& key : dropped_) edges_.erase(key);
    for (size_t x = 0; x < fresh_.size(); ++x) {
      const auto [u, w] = fresh_ends_[x];
      std::array<int, 2>& ends = edges_[fresh_[x].planes.Without(h).Key()];
      ends = {w, base + static_cast<int>(x)};
      vertices_.push_back(std::move(fresh_[x]));
      created->push_back(base + static_cast<int>(x));
    }
    for (const auto& [key, ends] : pairs_) edges_[key] = ends;
    for (int u : *removed) vertices_[u].alive = false;
    return true;
  }

  // Volume of P_out = {z : a_i . z <= b_i} (its alive vertices), `planes` its planes.
  double Volume(const std::vector<Plane>& planes) const {
    std::vector<const VectorXd*> z;
    std::vector<PlaneSet> on;
    for (const Vertex& v : vertices_) {
      if (!v.alive) continue;
      z.push_back(&v.z);
      on.push_back(v.planes);
    }
    return SimpleVolume(k_, z, std::move(on), planes).Volume();
  }

  std::vector<Vertex>& vertices() { return vertices_; }

  bool joggled() const { return joggled_; }

 private:
  // The other end of the edge from v that leaves `plane`, or -1.
  int Neighbour(int v, int plane) const {
    const auto it = edges_.find(vertices_[v].planes.Without(plane).Key());
    if (it == edges_.end()) return -1;
    return it->second[0] == v ? it->second[1] : it->second[0];
  }

  int k_ = 0;
  bool joggled_ = false;
  std::vector<Vertex> vertices_;
  std::unordered_map<PlaneKey, std::array<int, 2>, PlaneKeyHash> edges_;  // k - 1 planes -> ends
  std::vector<int> mark_;
  int stamp_ = 0;
  // Cut()'s scratch: the new vertices with the edge each lies on, the edges dropped, the new
  // edges within the plane.
  std::vector<Vertex> fresh_;
  std::vector<std::pair<int, int>> fresh_ends_;
  std::vector<PlaneKey> dropped_;
  std::unordered_map<PlaneKey, std::array<int, 2>, PlaneKeyHash> pairs_;
};

}  // namespace

const char* ToString(PolytopeStatus s) {
  switch (s) {
    case PolytopeStatus::kOk:
      return "ok";
    case PolytopeStatus::kInfeasible:
      return "infeasible";
    case PolytopeStatus::kUnbounded:
      return "unbounded";
    case PolytopeStatus::kLimit:
      return "limit";
    case PolytopeStatus::kFailed:
      return "failed";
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

void PolytopeWorkspace::Compute(const GraspSystem& s, const PolytopeOptions& o, PolytopeResult* out) {
  const auto t_start = Clock::now();
  if (!(o.tolerance >= 0.0 && o.tolerance < 1.0)) {
    throw Error("polytope: tolerance " + std::to_string(o.tolerance) + " is not in [0, 1)");
  }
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
          finish(PolytopeStatus::kInfeasible, "REFS vertex " + std::to_string(k) + " " + Format(s.refs[k]) +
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
                                              "ray (" +
                                              ToString(lo.status) + ")");
          return;
        }
        r.unbounded_direction = ray.normalized();
        finish(PolytopeStatus::kUnbounded,
               "S_ov is unbounded: the joints do not limit the object twist along " + Format(r.unbounded_direction));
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
  const double tolerance = std::max(o.tolerance, kRoundOff);  // relative; 0 is round-off
  const double flat = std::max((o.rounded ? o.flat_tolerance : tolerance) * radius, kAbsoluteFloor);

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
  using ZPlane = Plane;  // a unit in z, a . z <= b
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
  const VectorXd x0 = B * centre;        // interior: the centroid of 2 k support points spanning k dims
  const VectorXd c = VectorXd::Zero(k);  // the same point in z
  // The tolerance in z: relative to the largest distance of a support point from the centre.
  double radius_z = 0.0;
  for (const ZPlane& p : planes) radius_z = std::max(radius_z, p.b);
  const double tol = std::max(tolerance * (o.rounded ? radius_z : radius), kAbsoluteFloor);
  r.tolerance = tol;
  r.rounding = L;
  r.rounding_center = centre;

  // ---- 5. Outer approximation in z. P_out = {z : a.z <= b} over the verified planes, a
  // simple polytope kept under cuts (OuterPolytope), its vertices tested one by one, breadth
  // first: a cut's new vertices join the end of the queue, nearest first, so that consecutive
  // gauge LPs mostly run along nearby rays. A vertex within tol of the hull of points already
  // known to lie in S_ov (the ends of earlier gauge LPs) is confirmed
  // without an LP. Otherwise the gauge LP along c -> v: reaching v within tol confirms it;
  // stopping short at p gives, from the LP's duals, a hyperplane supporting S_ov at p that cuts
  // v off, and the cut is made at once. Its offset is a . p: by LP duality the plane supports
  // S_ov at p. (A support LP along the normal used to set the offset: GLPK's primal simplex
  // there stopped up to 8.7 tol short of glp_exact's optimum on a 6-D instance at 1e-6, and so
  // cut into S_ov, where a . p agreed with glp_exact to 3e-10 relative; it was also 11 % of
  // the LPs.)
  OuterPolytope outer;
  const double min_cut = 1e-3 * tol;  // a cut must separate its vertex by more than this
  // A vertex this close to a cut stays (P_out stays simple). Not below 1e-11 of the radius: at
  // tolerance 1e-6 a margin of 1e-6 tol is round-off, and decisions there left a 6-D suite
  // instance's face lattice 2e-5 above the hull of its own vertices (5e-12 with this floor).
  const double on_cut = std::max(1e-6 * tol, 1e-11 * radius_z);
  auto build = [&]() -> bool {
    const auto t0 = Clock::now();
    try {
      outer.Build(planes, c, 1e-2 * tol);
    } catch (const Error& e) {
      st.hull_seconds += Seconds(t0);
      finish(PolytopeStatus::kFailed, e.what());
      return false;
    }
    ++st.hull_calls;
    st.joggled_hulls += outer.joggled();
    st.hull_seconds += Seconds(t0);
    return true;
  };
  if (!build()) return;
  std::vector<OuterPolytope::Vertex>& verts = outer.vertices();
  std::vector<int> queue;  // the vertices to test, breadth first: a cut's new vertices at the end
  auto push_all_open = [&]() {
    queue.clear();
    for (int i = 0; i < static_cast<int>(verts.size()); ++i) {
      if (verts[i].alive && !verts[i].confirmed) queue.push_back(i);
    }
  };
  push_all_open();
  // Points of S_ov, in z: a vertex within tol of their hull is within tol of S_ov. Only those
  // within kHullReach tol of the vertex are taken (the hull of far ones is rarely closer). On
  // 4 fingers at 1e-4, 8 sides, a reach of 20 / 40 / 80 / 160 tol: 7,400 / 4,800 / 3,600 /
  // 3,400 LPs, 11 / 20 / 36 / 46 points per test.
  constexpr double kHullReach = 80.0;
  PointGrid known_grid(kHullReach * tol);
  std::vector<VectorXd> known;
  auto know = [&](const VectorXd& z) {
    known_grid.Insert(z, static_cast<int>(known.size()));
    known.push_back(z);
  };
  std::vector<int> near;
  MatrixXd near_points;
  auto within_known_hull = [&](const VectorXd& z) {
    near.clear();
    known_grid.FindAll(z, &near);
    if (near.empty()) return false;
    near_points.resize(k, static_cast<Eigen::Index>(near.size()));
    for (size_t i = 0; i < near.size(); ++i) near_points.col(static_cast<Eigen::Index>(i)) = known[near[i]] - z;
    return HullDistance(near_points, tol) <= tol;
  };
  Basis gauge_basis;
  std::string limit_reason;
  std::vector<int> removed, created;
  std::vector<int> deferred;  // verified planes not yet cut into P_out (see below)
  for (size_t next = 0;; ++next) {
    if (next == queue.size()) {
      if (deferred.empty()) break;
      ++st.rebuilds;
      deferred.clear();
      if (!build()) return;
      push_all_open();
      next = 0;
      if (queue.empty()) break;
    }
    const int id = queue[next];
    if (!verts[id].alive || verts[id].confirmed) continue;
    const VectorXd z = verts[id].z;
    const int generation = verts[id].generation;
    if (generation >= o.max_rounds) {
      limit_reason = "max_rounds (" + std::to_string(o.max_rounds) + " generations of cuts) reached";
      break;
    }
    st.rounds = std::max(st.rounds, generation + 1);
    if (within_known_hull(z)) {
      verts[id].confirmed = true;
      ++st.hull_confirmed;
      continue;
    }
    if (st.lp_count + 2 > o.max_lps) {
      limit_reason = "max_lps (" + std::to_string(o.max_lps) + ") reached";
      break;
    }
    const VectorXd d = z - c;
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
    know(c + std::min(t, 1.0) * d);
    if ((1.0 - t) * d.norm() <= tol) {
      verts[id].confirmed = true;
      continue;
    }
    const VectorXd a_y = -(B.transpose() * pi);
    if (!(a_y.norm() > 0.0)) {
      finish(PolytopeStatus::kFailed,
             "a gauge LP stopped short of an outer vertex without a "
             "supporting hyperplane (zero duals)");
      return;
    }
    const VectorXd w = a_y.normalized();
    const ZPlane cut = to_z(w, w.dot(centre + L * (c + t * d)));
    // A ray nearly parallel to the facet it leaves through cuts v off by less than the
    // distance from v to b; a cut that separates v by less than 1e-3 tol would only carve
    // features below the tolerance: v counts as on S_ov's boundary.
    const double separation = cut.a.dot(z) - cut.b;
    if (separation <= min_cut) {
      ++st.grazing_vertices;
      verts[id].confirmed = true;
      continue;
    }
    if (planes.size() + 1 >= 0xffff) {
      limit_reason = "65,534 planes (the face key's limit) reached";
      break;
    }
    planes.push_back(cut);
    const auto t1 = Clock::now();
    const int h = static_cast<int>(planes.size()) - 1;
    // A cut that round-off makes inconsistent is tried again with the vertices nearly on it
    // counted as removed, then with wider margins either way (a vertex kept or made within the
    // margin of the plane is that far off it), before P_out starts again from every plane.
    bool cut_made = false;
    for (const double margin : {on_cut, -on_cut, 10.0 * on_cut, -10.0 * on_cut}) {
      if (outer.Cut(planes, h, id, generation + 1, margin, &removed, &created)) {
        cut_made = true;
        break;
      }
      ++st.recut_attempts;
    }
    st.hull_seconds += Seconds(t1);
    if (!cut_made) {
      // Round-off made the cap inconsistent: the plane waits for the next start from every
      // plane, when the queue is empty (one rebuild for all the cuts that failed in a pass,
      // not one each; v stays in P_out until then). Another vertex beyond it may find it
      // again: it is kept once.
      const bool waiting = std::any_of(deferred.begin(), deferred.end(), [&](int q) {
        return (planes[q].a - cut.a).lpNorm<Eigen::Infinity>() <= 1e-12 &&
               std::abs(planes[q].b - cut.b) <= 1e-12 * radius_z;
      });
      if (waiting) {
        planes.pop_back();
      } else {
        deferred.push_back(h);
      }
      continue;
    }
    // The new vertices in the queue, the nearest to v first.
    std::sort(created.begin(), created.end(),
              [&](int i, int j) { return (verts[i].z - z).squaredNorm() < (verts[j].z - z).squaredNorm(); });
    queue.insert(queue.end(), created.begin(), created.end());
  }
  const bool converged = limit_reason.empty();
  int open_vertices = 0;
  for (const OuterPolytope::Vertex& v : verts) open_vertices += v.alive && !v.confirmed;

  // ---- 6. Vertices, facets, volumes. The vertices are P_out's extreme points, once each, and
  // the facets the planes through k - 1 dimensions of them (ExtremePoints); the volume is
  // P_out's.
  auto to_y = [&](const VectorXd& z) { return VectorXd(centre + L * z); };
  std::vector<const VectorXd*> alive;
  std::vector<PlaneSet> alive_on;
  for (const OuterPolytope::Vertex& v : verts) {
    if (!v.alive) continue;
    alive.push_back(&v.z);
    alive_on.push_back(v.planes);
  }
  // Copies of a degenerate vertex lie up to about the largest cut margin apart (10 on_cut), more
  // where a cut meets an edge at a grazing angle or round-off moved them (seen 1.35 on_cut at
  // 1e-6, and 3e-10 of the radius at 0, on arms' zonotopes). A mean of copies is a convex
  // combination of points within tol of S_ov, so it is too; distinct vertices this close are
  // not told apart (the hull loses at most this much).
  const double merge = std::max(10.0 * on_cut, 1e-9 * radius_z);
  const ExtremeSet extreme = ExtremePoints(alive, alive_on, planes, merge, std::max(1e-9 * radius_z, kAbsoluteFloor));
  st.merged_vertices = extreme.merged;
  st.dropped_vertices = extreme.dropped;
  const std::vector<VectorXd>& kept = extreme.points;
  st.points_kept = static_cast<int>(kept.size());
  VectorXd ybar = VectorXd::Zero(k);
  for (const VectorXd& z : kept) ybar += to_y(z) / static_cast<double>(kept.size());
  r.origin = B * ybar;
  for (const VectorXd& z : kept) r.vertices.push_back(B * to_y(z));
  double inradius = kInf;  // of P_out about c, in z
  for (const int i : extreme.facets) {
    const ZPlane& p = planes[i];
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
      r.relative_volume = outer.Volume(planes) * det_L;
    } catch (const Error& e) {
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
