#include "tvmmp/metric/convex_hull.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>
#include <libqhullcpp/QhullFacet.h>
#include <libqhullcpp/QhullFacetList.h>
#include <libqhullcpp/QhullVertexSet.h>

#include "tvmmp/error.h"

namespace tvmmp {

namespace {

// One qhull run; throws orgQhull::QhullError on qhull's errors.
ConvexHull RunQhull(const MatrixXd& points, const char* command, bool volume) {
  const int k = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  orgQhull::Qhull q;
  std::ostringstream sink;  // qhull's warnings and traces never reach the terminal
  q.setOutputStream(&sink);
  q.setErrorStream(&sink);
  q.runQhull("", k, n, points.data(), command);
  ConvexHull hull;
  std::vector<char> is_vertex(n, 0);
  for (const orgQhull::QhullFacet& f : q.facetList()) {
    if (!f.isGood()) continue;
    HullFacet hf;
    const orgQhull::QhullHyperplane h = f.hyperplane();
    hf.normal = Eigen::Map<const VectorXd>(h.coordinates(), k);
    hf.offset = -h.offset();  // qhull: normal . x + offset <= 0 inside
    for (const orgQhull::QhullVertex& v : f.vertices()) {
      const int id = static_cast<int>(v.point().id());
      hf.vertices.push_back(id);
      is_vertex[id] = 1;
    }
    std::sort(hf.vertices.begin(), hf.vertices.end());
    hull.facets.push_back(std::move(hf));
  }
  for (int i = 0; i < n; ++i) {
    if (is_vertex[i]) hull.vertices.push_back(i);
  }
  if (volume) hull.volume = q.volume();
  return hull;
}

}  // namespace

ConvexHull ComputeConvexHull(const MatrixXd& points, bool volume, bool joggle) {
  const int k = static_cast<int>(points.rows());
  if (k < 2 || k > 8) throw Error("convex hull: dimension " + std::to_string(k) + " not in 2..8");
  if (points.cols() < k + 1) {
    throw Error("convex hull: " + std::to_string(points.cols()) + " points cannot span " +
                std::to_string(k) + " dimensions");
  }
  if (!points.allFinite()) throw Error("convex hull: a point has a NaN or infinite coordinate");
  try {
    if (!joggle) return RunQhull(points, "", volume);
  } catch (const orgQhull::QhullError&) {
    // A precision error on a nearly degenerate set: joggle (qhull's 'QJ'), which always succeeds
    // for a full-dimensional set, with simplicial facets.
  }
  try {
    ConvexHull hull = RunQhull(points, "QJ", volume);
    hull.joggled = true;
    return hull;
  } catch (const orgQhull::QhullError& e) {
    std::string what = e.what();
    while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
    const size_t nl = what.find('\n');
    throw Error("convex hull of " + std::to_string(points.cols()) + " points in " +
                std::to_string(k) + "-D failed: " + what.substr(0, nl));
  }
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
  throw Error(std::string("hull mesh: the points span only a ") +
              (rank == 1 ? "segment" : "single point") + " (rank " + std::to_string(rank) +
              "), nothing to mesh");
}

}  // namespace tvmmp
