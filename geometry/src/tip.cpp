#include "tvmmp/geometry/tip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "tvmmp/geometry/shape_mesh.h"
#include "tvmmp/metric/point_grid.h"

namespace tvmmp::geometry {

namespace {

// Points on the surface of `mesh` (posed by `origin`) no farther than `spacing` from one another
// along each triangle: a barycentric grid per triangle.
void SampleTriangles(const TriangleMesh& mesh, const Eigen::Isometry3d& origin, double spacing,
                     std::vector<Eigen::Vector3d>* out) {
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = origin * mesh.vertices.col(t[0]), b = origin * mesh.vertices.col(t[1]),
                          c = origin * mesh.vertices.col(t[2]);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        out->push_back(a + (static_cast<double>(i) / n) * (b - a) + (static_cast<double>(j) / n) * (c - a));
      }
    }
  }
}

// The integer coordinates of the cube of side h that holds x: the cube itself, not a hash of
// it, so two cubes never share a key.
using Cell = std::array<long long, 3>;
Cell CellOf(const Eigen::Vector3d& x, double h) {
  const Eigen::Vector3d k = (x / h).array().floor();
  return {static_cast<long long>(k.x()), static_cast<long long>(k.y()), static_cast<long long>(k.z())};
}

}  // namespace

std::vector<TipModel> TipModels(const Hand& hand) {
  std::vector<TipModel> out;
  for (const Finger& f : hand.fingers) {
    std::vector<Eigen::Vector3d> points;
    for (const LinkCollision& c : hand.links[f.tip_link].collision) {
      SampleTriangles(ShapeMesh(c.shape, 24), c.origin, kTipSpacing, &points);
    }
    // Only points that are outermost in some direction (within kTipOutside of the geometry's
    // support there, over 256 directions spread evenly) can be the deepest against a surface
    // that is flat or convex at the tip's scale: the inner faces of overlapping shapes and the
    // bottoms of hollows cannot.
    std::vector<char> outer(points.size(), 0);
    constexpr int kDirections = 256;
    for (int d = 0; d < kDirections; ++d) {
      const double z = 1.0 - (2.0 * d + 1.0) / kDirections, r = std::sqrt(1.0 - z * z), phi = 2.399963229728653 * d;
      const Eigen::Vector3d u(r * std::cos(phi), r * std::sin(phi), z);
      double support = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& x : points) support = std::max(support, x.dot(u));
      for (size_t i = 0; i < points.size(); ++i) {
        if (points[i].dot(u) >= support - kTipOutside) outer[i] = 1;
      }
    }
    // One point per cube of side kTipSpacing, the first in sampling order (deterministic), then
    // grouped by the cube of side kTipCluster they fall in, clusters in order of first sight.
    std::unordered_set<Cell, CellKeyHash> taken;
    std::unordered_map<Cell, int, CellKeyHash> cluster_of;
    std::vector<std::vector<Eigen::Vector3d>> groups;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d& x = points[i];
      if (!outer[i] || (x - f.tip_point).norm() <= f.tip_radius + kTipOutside) continue;
      if (!taken.insert(CellOf(x, kTipSpacing)).second) continue;
      const auto it = cluster_of.emplace(CellOf(x, kTipCluster), static_cast<int>(groups.size())).first;
      if (it->second == static_cast<int>(groups.size())) groups.emplace_back();
      groups[it->second].push_back(x);
    }
    TipModel m;
    m.parts.push_back({f.tip_point, f.tip_radius});
    for (const std::vector<Eigen::Vector3d>& g : groups) {
      TipModel::Cluster k;
      k.first = static_cast<int>(m.parts.size());
      for (const Eigen::Vector3d& x : g) {
        k.centre += x / static_cast<double>(g.size());
        m.parts.push_back({x, 0.0});
      }
      k.end = static_cast<int>(m.parts.size());
      for (const Eigen::Vector3d& x : g) k.radius = std::max(k.radius, (x - k.centre).norm());
      m.clusters.push_back(k);
    }
    out.push_back(std::move(m));
  }
  return out;
}

PartContact NearestPart(const TipModel& model, const Surface& surface, const Eigen::Isometry3d& link_in_object,
                        bool overlaps, std::vector<int>* active, double margin) {
  PartContact best;
  best.contact = surface.Touch(link_in_object * model.parts[0].centre, model.parts[0].radius);
  if (!overlaps) active = nullptr;  // only parts inside the object need the bounds
  const bool restricted = active != nullptr && !active->empty();
  std::vector<std::pair<int, double>> bounds;  // clusters looked at, with their bounds
  const int n = restricted ? static_cast<int>(active->size()) : static_cast<int>(model.clusters.size());
  for (int j = 0; j < n; ++j) {
    const int ki = restricted ? (*active)[j] : j;
    if (ki < 0) continue;
    const TipModel::Cluster& k = model.clusters[ki];
    const Eigen::Vector3d c = link_in_object * k.centre;
    if (overlaps) {
      const double reach = std::max(best.contact.distance, 0.0) + (active ? margin : 0.0);
      if (!surface.Within(c, k.radius + reach + kTipDeep)) continue;
      // The signed distance is 1-Lipschitz: no part of the cluster is nearer than the distance
      // of a sphere of the cluster's radius about its centre.
      const double bound = surface.Touch(c, k.radius).distance;
      if (active && !restricted) bounds.emplace_back(ki, bound);
      if (bound >= best.contact.distance) continue;
    } else {
      // Outside the object, a part is nearer only where the surface is within the best distance.
      if (best.contact.distance <= 0.0 || !surface.Within(c, best.contact.distance + k.radius)) continue;
    }
    for (int i = k.first; i < k.end; ++i) {
      const Eigen::Vector3d x = link_in_object * model.parts[i].centre;
      if (!overlaps && !surface.Within(x, best.contact.distance)) continue;
      const SphereContact sc = surface.Touch(x, model.parts[i].radius);
      if (sc.distance < best.contact.distance) {
        best.part = i;
        best.contact = sc;
      }
    }
  }
  if (active && !restricted) {
    for (const auto& b : bounds) {
      if (b.second < best.contact.distance + margin) active->push_back(b.first);
    }
    if (active->empty()) active->push_back(-1);  // none near: only the sphere is
  }
  return best;
}

}  // namespace tvmmp::geometry
