#include "tvmmp/metric/convex_hull.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "tvmmp/error.h"

namespace tvmmp {

namespace {

// qhull's C library (reentrant), not its C++ wrapper: the wrapper replaces qh_fprintf for the
// whole process, and MuJoCo's own (C) qhull calls then abort the process on their first
// message. One C library serves both.
struct QhullError {
  int code;
  std::string message;
};

// One qhull run with `options` (e.g. "QJ"); throws QhullError on qhull's errors. qhull writes
// its messages to a memory stream, never the terminal.
ConvexHull RunQhull(const MatrixXd& points, const char* options, bool volume) {
  const int k = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  char* text = nullptr;
  size_t text_size = 0;
  FILE* messages = open_memstream(&text, &text_size);
  if (!messages) throw QhullError{-1, "cannot open a memory stream for qhull's messages"};
  auto qh = std::make_unique<qhT>();
  qh_zero(qh.get(), messages);
  std::string command = std::string("qhull ") + options;
  const int code =
      qh_new_qhull(qh.get(), k, n, const_cast<coordT*>(points.data()), False, command.data(), nullptr, messages);
  ConvexHull hull;
  if (code == 0) {
    std::vector<char> is_vertex(n, 0);
    qhT* q = qh.get();
    for (facetT* f = q->facet_list; f && f->next; f = f->next) {
      if (!f->good) continue;
      HullFacet hf;
      hf.normal = Eigen::Map<const VectorXd>(f->normal, k);
      hf.offset = -f->offset;  // qhull: normal . x + offset <= 0 inside
      vertexT *vertex, **vertexp;
      FOREACHvertex_(f->vertices) {
        const int id = qh_pointid(q, vertex->point);
        hf.vertices.push_back(id);
        is_vertex[id] = 1;
      }
      std::sort(hf.vertices.begin(), hf.vertices.end());
      hull.facets.push_back(std::move(hf));
    }
    for (int i = 0; i < n; ++i) {
      if (is_vertex[i]) hull.vertices.push_back(i);
    }
    if (volume) {
      qh_getarea(q, q->facet_list);
      hull.volume = q->totvol;
    }
  }
  qh_freeqhull(qh.get(), !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh.get(), &curlong, &totlong);
  std::fclose(messages);
  std::string message = text ? std::string(text, text_size) : std::string();
  std::free(text);
  if (code != 0) throw QhullError{code, message};
  return hull;
}

// Throws Error unless the columns of `points` can span their 2 to 8 dimensions.
void CheckPoints(const MatrixXd& points) {
  const int k = static_cast<int>(points.rows());
  if (k < 2 || k > 8) throw Error("convex hull: dimension " + std::to_string(k) + " not in 2..8");
  if (points.cols() < k + 1) {
    throw Error("convex hull: " + std::to_string(points.cols()) + " points cannot span " + std::to_string(k) +
                " dimensions");
  }
  if (!points.allFinite()) throw Error("convex hull: a point has a NaN or infinite coordinate");
}

// The one-line Error for qhull's failure on `points`: the first line of its message.
Error QhullFailure(const MatrixXd& points, const QhullError& e) {
  std::string what = e.message;
  while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
  return Error("convex hull of " + std::to_string(points.cols()) + " points in " + std::to_string(points.rows()) +
               "-D failed: " + what.substr(0, what.find('\n')));
}

}  // namespace

ConvexHull ComputeConvexHull(const MatrixXd& points, bool volume, bool joggle) {
  CheckPoints(points);
  try {
    if (!joggle) return RunQhull(points, "", volume);
  } catch (const QhullError&) {
    // A precision error on a nearly degenerate set: joggle (qhull's 'QJ'), which always succeeds
    // for a full-dimensional set, with simplicial facets.
  }
  try {
    ConvexHull hull = RunQhull(points, "QJ", volume);
    hull.joggled = true;
    return hull;
  } catch (const QhullError& e) {
    throw QhullFailure(points, e);
  }
}

double SimplicialHullVolume(const MatrixXd& points, double joggle) {
  CheckPoints(points);
  const int k = static_cast<int>(points.rows());
  if (!(joggle > 0.0)) throw Error("convex hull: joggle " + std::to_string(joggle) + " is not positive");
  // In coordinates where the points' second moment is the identity (volume is affine
  // invariant: divided by |det W| after): the joggle is relative to the largest coordinate, so
  // on a set 300 times longer than thick a 1e-11 joggle had moved the sum by 9e-9 (2e-13 here).
  const VectorXd mean = points.rowwise().mean();
  const MatrixXd centred = points.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> moment(centred * centred.transpose() /
                                                       static_cast<double>(points.cols()));
  const VectorXd& spread = moment.eigenvalues();
  if (!(spread.minCoeff() > 1e-28 * spread.maxCoeff())) {
    throw Error("convex hull: the points do not span " + std::to_string(k) + " dimensions");
  }
  const MatrixXd W = spread.cwiseSqrt().cwiseInverse().asDiagonal() * moment.eigenvectors().transpose();
  const MatrixXd white = W * centred;
  char option[32];
  std::snprintf(option, sizeof(option), "QJ%.3g", joggle);
  ConvexHull hull;
  try {
    hull = RunQhull(white, option, false);
  } catch (const QhullError& e) {
    throw QhullFailure(points, e);
  }
  double factorial = 1.0;
  for (int i = 2; i <= k; ++i) factorial *= i;
  MatrixXd M(k, k);
  double volume = 0.0;
  for (const HullFacet& f : hull.facets) {
    if (static_cast<int>(f.vertices.size()) != k) {
      throw Error("convex hull: a joggled facet has " + std::to_string(f.vertices.size()) + " vertices, not " +
                  std::to_string(k));
    }
    for (int j = 0; j < k; ++j) M.col(j) = white.col(f.vertices[static_cast<size_t>(j)]);
    volume += std::abs(M.determinant()) / factorial;
  }
  return volume / std::abs(W.determinant());
}

TriangleMesh3 HullMesh(const Matrix3Xd& points, double rank_tolerance) {
  const int n = static_cast<int>(points.cols());
  if (n == 0) throw Error("hull mesh: no points");
  const Vector3d mean = points.rowwise().mean();
  const Matrix3Xd centred = points.colwise() - mean;
  const Eigen::JacobiSVD<MatrixXd> svd(centred, Eigen::ComputeFullU);
  Vector3d sv = Vector3d::Zero();  // fewer than 3 points have fewer singular values
  sv.head(svd.singularValues().size()) = svd.singularValues();
  const double scale = std::max(sv[0], 1e-300);
  int rank = 0;
  for (int i = 0; i < 3; ++i) rank += sv[i] > rank_tolerance * scale && sv[i] > 0.0;
  TriangleMesh3 mesh;
  if (rank == 3) {
    const ConvexHull hull = ComputeConvexHull(points);
    std::vector<int> index(n, -1);
    mesh.vertices.resize(3, static_cast<Eigen::Index>(hull.vertices.size()));
    for (size_t i = 0; i < hull.vertices.size(); ++i) {
      index[hull.vertices[i]] = static_cast<int>(i);
      mesh.vertices.col(static_cast<Eigen::Index>(i)) = points.col(hull.vertices[i]);
    }
    for (const HullFacet& f : hull.facets) {
      // Order the facet's vertices around its centre, counter-clockwise seen from outside.
      const Vector3d nrm = f.normal;
      Vector3d c = Vector3d::Zero();
      for (int v : f.vertices) c += points.col(v);
      c /= static_cast<double>(f.vertices.size());
      Vector3d e1 = points.col(f.vertices[0]) - c;
      e1 = (e1 - e1.dot(nrm) * nrm).normalized();
      const Vector3d e2 = nrm.cross(e1);
      std::vector<std::pair<double, int>> ring;
      for (int v : f.vertices) {
        const Vector3d r = points.col(v) - c;
        ring.push_back({std::atan2(r.dot(e2), r.dot(e1)), index[v]});
      }
      std::sort(ring.begin(), ring.end());
      for (size_t i = 1; i + 1 < ring.size(); ++i) {
        mesh.triangles.push_back(Vector3i(ring[0].second, ring[i].second, ring[i + 1].second));
      }
    }
    return mesh;
  }
  if (rank == 2) {
    const Eigen::Matrix<double, 3, 2> plane = svd.matrixU().leftCols<2>();
    const MatrixXd flat = plane.transpose() * centred;
    const ConvexHull hull = ComputeConvexHull(flat);
    std::vector<std::pair<double, int>> ring;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int v : hull.vertices) c += flat.col(v);
    c /= static_cast<double>(hull.vertices.size());
    for (int v : hull.vertices) {
      const Eigen::Vector2d r = flat.col(v) - c;
      ring.push_back({std::atan2(r.y(), r.x()), v});
    }
    std::sort(ring.begin(), ring.end());
    mesh.vertices.resize(3, static_cast<Eigen::Index>(ring.size()));
    for (size_t i = 0; i < ring.size(); ++i) {
      mesh.vertices.col(static_cast<Eigen::Index>(i)) = points.col(ring[i].second);
    }
    for (int i = 1; i + 1 < static_cast<int>(ring.size()); ++i) {
      mesh.triangles.push_back(Vector3i(0, i, i + 1));
    }
    return mesh;
  }
  throw Error(std::string("hull mesh: the points span only a ") + (rank == 1 ? "segment" : "single point") + " (rank " +
              std::to_string(rank) + "), nothing to mesh");
}

}  // namespace tvmmp
