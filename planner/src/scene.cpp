#include "scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tvmmp/geometry/simplify.h"

namespace tvmmp::planner {

using geometry::Hand;

namespace {

// A link mesh of more than this many triangles is queried through a clustered copy (the LEAP
// hand's fingertip is 12,524 triangles over 30 mm): FCL's tree over it and every query against
// an object scan cost in proportion to its triangles.
constexpr size_t kLinkMeshTriangles = 2000;
// How far the link's vertices may lie from the copy's surface [m]: half of
// the penetration tolerance (0.5 mm).
constexpr double kLinkCopyDeviation = 0.25e-3;

// The coarsest clustering (cells of 2 mm down to 0.5 mm) whose vertices stay within
// kLinkCopyDeviation of the link's surface, or the mesh itself.
geometry::TriangleMesh CollisionMesh(const geometry::TriangleMesh& mesh) {
  if (mesh.triangles.size() <= kLinkMeshTriangles) return mesh;
  for (double cell : {2e-3, 1.5e-3, 1e-3, 0.7e-3, 0.5e-3}) {
    const geometry::ClusteredMesh c = geometry::ClusterVertices(mesh, cell);
    if (c.mesh.triangles.size() >= 4 && c.vertex_to_copy <= kLinkCopyDeviation) return c.mesh;
  }
  return mesh;
}

// Points on the surface of a primitive shape (its own frame), no farther than kSurfaceStep
// from their neighbours: a box's faces as grids, a sphere's parallels, a capsule's or cylinder's
// rings (and a cylinder's end discs, a capsule's hemispheres).
constexpr double kSurfaceStep = 2e-3;  // [m]

int Steps(double length) { return std::max(1, static_cast<int>(std::ceil(length / kSurfaceStep))); }

Eigen::Matrix3Xd SurfacePoints(const geometry::LinkShape& sh) {
  using T = geometry::LinkShape::Type;
  std::vector<Eigen::Vector3d> pts;
  auto sphere_cap = [&](const Eigen::Vector3d& centre, double r, double z_sign) {  // z_sign 0: whole sphere
    const int n = Steps(M_PI * r);
    for (int i = 0; i <= n; ++i) {
      const double theta = M_PI * i / n, z = r * std::cos(theta), rho = r * std::sin(theta);
      if (z_sign * z < 0) continue;
      const int m = Steps(2 * M_PI * rho);
      for (int j = 0; j < m; ++j)
        pts.push_back(centre + Eigen::Vector3d(rho * std::cos(2 * M_PI * j / m), rho * std::sin(2 * M_PI * j / m), z));
    }
  };
  switch (sh.type) {
    case T::kBox:
      for (int axis = 0; axis < 3; ++axis) {
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        const int na = Steps(sh.size[a]), nb = Steps(sh.size[b]);
        for (int side = -1; side <= 1; side += 2) {
          for (int i = 0; i <= na; ++i) {
            for (int j = 0; j <= nb; ++j) {
              Eigen::Vector3d x;
              x[axis] = 0.5 * side * sh.size[axis];
              x[a] = sh.size[a] * (static_cast<double>(i) / na - 0.5);
              x[b] = sh.size[b] * (static_cast<double>(j) / nb - 0.5);
              pts.push_back(x);
            }
          }
        }
      }
      break;
    case T::kSphere:
      sphere_cap(Eigen::Vector3d::Zero(), sh.radius, 0.0);
      break;
    case T::kCapsule:
    case T::kCylinder: {
      const double L = sh.length, R = sh.radius;
      const int nz = Steps(L), m = Steps(2 * M_PI * R);
      for (int i = 0; i <= nz; ++i) {
        for (int j = 0; j < m; ++j)
          pts.emplace_back(R * std::cos(2 * M_PI * j / m), R * std::sin(2 * M_PI * j / m),
                           L * (static_cast<double>(i) / nz - 0.5));
      }
      if (sh.type == T::kCapsule) {
        sphere_cap(Eigen::Vector3d(0, 0, 0.5 * L), R, 1.0);
        sphere_cap(Eigen::Vector3d(0, 0, -0.5 * L), R, -1.0);
      } else {
        for (int k = 1; k < Steps(R); ++k) {
          const double rho = R * k / Steps(R);
          const int mk = Steps(2 * M_PI * rho);
          for (int j = 0; j < mk; ++j) {
            for (double z : {-0.5 * L, 0.5 * L})
              pts.emplace_back(rho * std::cos(2 * M_PI * j / mk), rho * std::sin(2 * M_PI * j / mk), z);
          }
        }
      }
      break;
    }
    case T::kMesh:
      return sh.mesh.vertices;
  }
  Eigen::Matrix3Xd out(3, static_cast<int>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) out.col(static_cast<int>(i)) = pts[i];
  return out;
}

}  // namespace

Scene::Scene(const Hand& hand, const ObjectModel& object, double table_height, const geometry::ContactBand& band,
             double clearance)
    : hand_(hand), object_(object), band_(band), clearance_(clearance) {
  object_id_ = object.collision ? world_.AddMesh(*object.collision) : world_.AddMesh(object.mesh);
  table_ = world_.AddTable(table_height);
  link_finger_ = hand.LinkFingers();
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (const geometry::LinkCollision& link_shape : hand.links[l].collision) {
      geometry::LinkCollision c = link_shape;
      if (c.shape.type == geometry::LinkShape::Type::kMesh) c.shape.mesh = CollisionMesh(c.shape.mesh);
      Body b;
      b.id = world_.AddLink(c.shape);
      b.link = static_cast<int>(l);
      b.finger = link_finger_[l];
      b.tip = b.finger >= 0 && hand.fingers[b.finger].tip_link == static_cast<int>(l);
      b.origin = c.origin;
      switch (c.shape.type) {
        case geometry::LinkShape::Type::kSphere:
          b.bound = c.shape.radius;
          break;
        case geometry::LinkShape::Type::kCapsule:
          b.bound = c.shape.radius + 0.5 * c.shape.length;
          break;
        case geometry::LinkShape::Type::kCylinder:
          b.bound = std::hypot(c.shape.radius, 0.5 * c.shape.length);
          break;
        case geometry::LinkShape::Type::kBox:
          b.bound = 0.5 * c.shape.size.norm();
          break;
        case geometry::LinkShape::Type::kMesh:
          b.bound = c.shape.mesh.vertices.colwise().norm().maxCoeff();
          break;
      }
      if (c.shape.type == geometry::LinkShape::Type::kCapsule || c.shape.type == geometry::LinkShape::Type::kCylinder) {
        // Spheres along the axis, one radius apart: each contains its slice of the shape.
        const double L = c.shape.length, R = c.shape.radius;
        const int n = std::max(1, static_cast<int>(std::ceil(L / R)));
        const double half = 0.5 * L / n;
        for (int i = 0; i < n; ++i) {
          b.cover.push_back({Eigen::Vector3d(0, 0, -0.5 * L + (i + 0.5) * 2 * half), std::hypot(R, half)});
        }
        if (c.shape.type == geometry::LinkShape::Type::kCapsule) {  // the end caps
          b.cover.push_back({Eigen::Vector3d(0, 0, -0.5 * L), R});
          b.cover.push_back({Eigen::Vector3d(0, 0, 0.5 * L), R});
        }
      } else {
        b.cover.push_back({Eigen::Vector3d::Zero(), b.bound});
      }
      if (c.shape.type == geometry::LinkShape::Type::kMesh || b.tip) b.vertices = SurfacePoints(c.shape);
      bodies_.push_back(b);
      const geometry::LinkShape& sh = c.shape;
      if (b.tip &&
          (sh.type == geometry::LinkShape::Type::kCapsule || sh.type == geometry::LinkShape::Type::kCylinder)) {
        Shank k;
        k.finger = b.finger;
        k.link = b.link;
        k.radius = sh.radius;
        const Eigen::Vector3d tip = hand.fingers[b.finger].tip_point;
        const int n = std::max(2, static_cast<int>(std::ceil(sh.length / (0.5 * sh.radius))));
        for (int i = 0; i <= n; ++i) {
          const Eigen::Vector3d x = c.origin * Eigen::Vector3d(0, 0, sh.length * (static_cast<double>(i) / n - 0.5));
          if ((x - tip).norm() >= 1.5 * sh.radius) k.points.push_back(x);
        }
        if (!k.points.empty()) shanks_.push_back(k);
      }
    }
  }
  link_pose_.assign(hand.links.size(), Eigen::Isometry3d::Identity());
  object_lo_ = object.mesh.vertices.rowwise().minCoeff();
  object_hi_ = object.mesh.vertices.rowwise().maxCoeff();
}

void Scene::SetObject(const Eigen::Isometry3d& pose) {
  world_.SetPose(object_id_, pose);
  object_pose_ = pose;
}

void Scene::SetHand(const geometry::HandState& state) {
  for (const Body& b : bodies_) world_.SetPose(b.id, state.link_pose[b.link] * b.origin);
  link_pose_ = state.link_pose;
}

double Scene::BoxDistance(const Eigen::Vector3d& c) const {
  return (c - c.cwiseMax(object_lo_).cwiseMin(object_hi_)).norm();
}

Verdict Scene::Clearance(const Body& b, std::string* detail, double clearance) {
  if (clearance < 0.0) clearance = clearance_;
  if (clearance <= 0.0) return std::nullopt;
  // Cheap first: the body's bounding sphere against the object's bounding box, then its cover
  // of spheres against the surface.
  const Eigen::Isometry3d shape = ShapeInObject(b);
  if (BoxDistance(shape.translation()) - b.bound >= clearance) return std::nullopt;
  // No sphere near the surface: the body is clear, or wholly inside the object (FCL, which
  // collides surfaces, does not see that).
  if (!CoverWithin(b, shape, clearance) && !object_.surface->Inside(shape * b.cover.front().first)) return std::nullopt;
  const double d = world_.Query(b.id, object_id_, band_).distance;
  if (d >= clearance) return std::nullopt;
  if (detail)
    *detail = "link '" + hand_.links[b.link].name + "' is " + std::to_string(d) + " m from the object (clearance " +
              std::to_string(clearance) + " m)";
  return Rejection::kLinkClearance;
}

Verdict Scene::ShankClearance(int finger, std::string* detail) {
  if (clearance_ <= 0.0) return std::nullopt;
  const Eigen::Isometry3d to_object = object_pose_.inverse();
  for (const Shank& k : shanks_) {
    if (k.finger != finger) continue;
    for (const Eigen::Vector3d& x : k.points) {
      const Eigen::Vector3d q = to_object * (link_pose_[k.link] * x);
      if (!object_.surface->Within(q, k.radius + clearance_)) continue;
      const geometry::SphereContact sc = object_.surface->Touch(q, k.radius);
      if (sc.distance < clearance_) {
        if (detail) {
          *detail = "finger '" + hand_.fingers[finger].name + "' touches the object with the side of its tip link '" +
                    hand_.links[k.link].name + "' (" + std::to_string(sc.distance) + " m), not only with its tip";
        }
        return Rejection::kLinkClearance;
      }
    }
  }
  return std::nullopt;
}

Verdict Scene::Penetration(int f, std::vector<double>* depth, std::string* detail) {
  const double tol = band_.penetration_tol;
  depth->assign(bodies_.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    if (f >= 0 && b.finger != f) continue;
    const std::string& name = hand_.links[b.link].name;
    if (world_.Query(b.id, table_, band_).distance < -tol) {
      if (detail) *detail = "link '" + name + "' goes through the table";
      return Rejection::kTablePenetration;
    }
    // Cheap first: a body whose cover keeps off the surface cannot overlap it.
    if (!MayOverlap(b) || !world_.Collide(b.id, object_id_)) continue;
    (*depth)[i] = world_.OverlapDistance(b.id, object_id_);
    if ((*depth)[i] < -tol) {
      penetrating_link_ = b.link;
      if (detail) *detail = "link '" + name + "' penetrates the object";
      return Rejection::kObjectPenetration;
    }
  }
  return std::nullopt;
}

Verdict Scene::TipInBand(int f, const std::vector<double>& depth, std::string* detail) {
  const int tip = hand_.fingers[f].tip_link;
  const Eigen::Isometry3d to_object = object_pose_.inverse();
  // Cheap first, over all of the tip's bodies: one overlapping (not beyond the tolerance, or
  // Penetration would have said so), or a point of one's surface within the gap. Then the FCL
  // distance of those near enough to be within it.
  std::vector<size_t> near;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    if (b.link != tip) continue;
    if (!std::isnan(depth[i])) return std::nullopt;
    const Eigen::Isometry3d shape = to_object * link_pose_[b.link] * b.origin;
    if (BoxDistance(shape.translation()) - b.bound >= band_.gap_tol) continue;  // farther than the gap
    for (Eigen::Index k = 0; k < b.vertices.cols(); ++k) {
      if (object_.surface->Within(shape * b.vertices.col(k), band_.gap_tol)) return std::nullopt;
    }
    near.push_back(i);
  }
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i : near) {
    nearest = std::min(nearest, world_.Query(bodies_[i].id, object_id_, band_).distance);
    if (nearest <= band_.gap_tol) return std::nullopt;
  }
  if (detail) {
    *detail = "finger '" + hand_.fingers[f].name + "' tip is " +
              (std::isinf(nearest) ? "more than " + std::to_string(band_.gap_tol) : std::to_string(nearest)) +
              " m from the object";
  }
  return Rejection::kContactOutOfBand;
}

Verdict Scene::CheckFinger(int finger, bool touching, std::string* detail) {
  if (const Verdict why = Penetration(finger, &depth_, detail)) return why;
  if (touching) {
    if (const Verdict why = TipInBand(finger, depth_, detail)) return why;
    for (const Body& b : bodies_) {
      if (b.finger != finger || b.tip) continue;
      const Verdict why = Clearance(b, detail);
      if (why) return why;
    }
    return ShankClearance(finger, detail);
  }
  return std::nullopt;
}

Verdict Scene::Check(const std::vector<bool>& touching, std::string* detail) {
  if (const Verdict why = Penetration(-1, &depth_, detail)) return why;
  // Every touching fingertip within the band (its closest body to the object).
  bool grasp = false;
  for (size_t f = 0; f < hand_.fingers.size(); ++f) {
    if (f >= touching.size() || !touching[f]) continue;
    grasp = true;
    if (const Verdict why = TipInBand(static_cast<int>(f), depth_, detail)) return why;
  }
  const Verdict pairs = FingerPairs(-1, detail);
  if (pairs || !grasp) return pairs;
  // At a grasp, only the touching tips touch.
  for (const Body& b : bodies_) {
    const bool touching_tip = b.tip && b.finger < static_cast<int>(touching.size()) && touching[b.finger];
    if (touching_tip) continue;
    const Verdict why = Clearance(b, detail);
    if (why) return why;
  }
  for (size_t f = 0; f < hand_.fingers.size() && f < touching.size(); ++f) {
    if (!touching[f]) continue;
    const Verdict why = ShankClearance(static_cast<int>(f), detail);
    if (why) return why;
  }
  return std::nullopt;
}

Eigen::Isometry3d Scene::ShapeInObject(const Body& b) const {
  return object_pose_.inverse() * link_pose_[b.link] * b.origin;
}

bool Scene::CoverWithin(const Body& b, const Eigen::Isometry3d& shape, double d) const {
  for (const auto& sphere : b.cover) {
    if (object_.surface->Within(shape * sphere.first, sphere.second + d)) return true;
  }
  return false;
}

bool Scene::MayOverlap(const Body& b) const {
  if (!cheap_overlap_tests_) return true;
  const double margin = 1e-4 + object_.collision_deviation;
  const Eigen::Isometry3d shape = ShapeInObject(b);
  return BoxDistance(shape.translation()) - b.bound <= margin && CoverWithin(b, shape, margin);
}

bool Scene::TipOverlaps(int finger) {
  for (const Body& b : bodies_) {
    if (b.tip && b.finger == finger && MayOverlap(b) && world_.Collide(b.id, object_id_)) return true;
  }
  return false;
}

Verdict Scene::CheckMoving(int finger, std::string* detail) {
  Verdict why = CheckFinger(finger, false, detail);
  if (!why) why = FingerPairs(finger, detail);
  return why ? why : Clear(finger, detail);
}

Verdict Scene::Clear(int finger, std::string* detail) {
  for (const Body& b : bodies_) {
    if (b.tip || (finger >= 0 && b.finger != finger)) continue;
    if (const Verdict why = Clearance(b, detail, band_.penetration_tol)) return why;
  }
  return std::nullopt;
}

Verdict Scene::CheckPairs(int finger, const std::vector<bool>& among, std::string* detail) {
  return FingerPairs(finger, detail, &among);
}

Verdict Scene::FingerPairs(int finger, std::string* detail, const std::vector<bool>* among) {
  const double tol = band_.penetration_tol;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].finger < 0) continue;
    for (size_t k = i + 1; k < bodies_.size(); ++k) {
      if (bodies_[k].finger < 0 || bodies_[k].finger == bodies_[i].finger) continue;
      if (finger >= 0 && bodies_[i].finger != finger && bodies_[k].finger != finger) continue;
      if (among) {
        const int other = bodies_[i].finger == finger ? bodies_[k].finger : bodies_[i].finger;
        if (!(*among)[other]) continue;
      }
      // Cheap first: bodies whose bounding spheres are apart cannot overlap.
      const Eigen::Vector3d ci = link_pose_[bodies_[i].link] * bodies_[i].origin.translation();
      const Eigen::Vector3d ck = link_pose_[bodies_[k].link] * bodies_[k].origin.translation();
      if ((ci - ck).norm() > bodies_[i].bound + bodies_[k].bound) continue;
      if (!world_.Collide(bodies_[i].id, bodies_[k].id)) continue;
      if (world_.Query(bodies_[i].id, bodies_[k].id, band_).distance < -tol) {
        if (detail) {
          *detail = "links '" + hand_.links[bodies_[i].link].name + "' and '" + hand_.links[bodies_[k].link].name +
                    "' collide";
        }
        return Rejection::kFingerCollision;
      }
    }
  }
  return std::nullopt;
}

}  // namespace tvmmp::planner
