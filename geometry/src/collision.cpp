#include "tvmmp/geometry/collision.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tvmmp/error.h"

namespace tvmmp::geometry {

const char* ToString(PairState s) {
  switch (s) {
    case PairState::kApart:
      return "apart";
    case PairState::kContact:
      return "contact";
    case PairState::kPenetrating:
      return "penetrating";
  }
  return "apart";
}

struct CollisionWorld::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<LinkShape> shapes;                                // primitives: for the table query
  std::vector<std::shared_ptr<const Eigen::Matrix3Xd>> points;  // meshes: vertices, else null
  std::vector<double> table;                                    // height, NaN for other bodies
  // Reused between queries: the planner asks thousands of times per second.
  fcl::DistanceRequestd distance_request;
  fcl::DistanceResultd distance_result;
  fcl::CollisionRequestd collision_request;  // Query's depth: contacts with their depths
  fcl::CollisionRequestd overlap_request;    // Collide: yes or no, so FCL stops at the first
  fcl::CollisionResultd collision_result;

  int Add(std::shared_ptr<fcl::CollisionGeometryd> geometry, const Eigen::Isometry3d& pose, const LinkShape& shape,
          std::shared_ptr<const Eigen::Matrix3Xd> vertices,
          double table_height = std::numeric_limits<double>::quiet_NaN()) {
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(geometry, pose));
    objects.back()->computeAABB();
    shapes.push_back(shape);
    points.push_back(std::move(vertices));
    table.push_back(table_height);
    return static_cast<int>(objects.size()) - 1;
  }
  // The lowest point of body id (not the table) in the world frame.
  Eigen::Vector3d Lowest(int id) {
    const fcl::CollisionObjectd& o = *objects[id];
    const Eigen::Matrix3d R = o.getRotation();
    const Eigen::Vector3d c = o.getTranslation();
    const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
    if (points[id]) {
      const Eigen::VectorXd z = (R * *points[id]).row(2).transpose();
      Eigen::Index i = 0;
      z.minCoeff(&i);
      return R * points[id]->col(i) + c;
    }
    const LinkShape& s = shapes[id];
    const Eigen::Vector3d axis = R.col(2);
    switch (s.type) {
      case LinkShape::Type::kSphere:
        return c + s.radius * down;
      case LinkShape::Type::kCapsule: {
        const Eigen::Vector3d end = c + (axis.z() > 0 ? -0.5 : 0.5) * s.length * axis;
        return end + s.radius * down;
      }
      case LinkShape::Type::kCylinder: {
        const Eigen::Vector3d end = c + (axis.z() > 0 ? -0.5 : 0.5) * s.length * axis;
        Eigen::Vector3d radial = down - down.dot(axis) * axis;  // down within the end disc
        if (radial.norm() > 1e-12) radial.normalize();
        return end + s.radius * radial;
      }
      case LinkShape::Type::kBox: {
        Eigen::Vector3d corner = c;
        for (int k = 0; k < 3; ++k) corner += (R(2, k) > 0 ? -0.5 : 0.5) * s.size[k] * R.col(k);
        return corner;
      }
      case LinkShape::Type::kMesh:
        break;
    }
    return c;
  }
  // A sphere or capsule: its axis segment in the world and radius (spheres: a point).
  bool Round(int id, Eigen::Vector3d* a, Eigen::Vector3d* b, double* r) {
    if (points[id] || !std::isnan(table[id])) return false;
    const LinkShape& sh = shapes[id];
    if (sh.type != LinkShape::Type::kSphere && sh.type != LinkShape::Type::kCapsule) return false;
    const fcl::CollisionObjectd& o = *objects[id];
    const Eigen::Vector3d c = o.getTranslation(), axis = o.getRotation().col(2);
    const double h = sh.type == LinkShape::Type::kCapsule ? 0.5 * sh.length : 0.0;
    *a = c - h * axis;
    *b = c + h * axis;
    *r = sh.radius;
    return true;
  }

  fcl::CollisionObjectd& Get(int id) {
    if (id < 0 || id >= static_cast<int>(objects.size())) {
      throw Error("collision world: no body " + std::to_string(id));
    }
    return *objects[id];
  }
};

namespace {

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> BuildBvh(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) throw Error("collision world: a mesh without triangles");
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(mesh.vertices.cols());
  for (int i = 0; i < mesh.vertices.cols(); ++i) points[i] = mesh.vertices.col(i);
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  model->addSubModel(points, triangles);
  model->endModel();
  return model;
}

}  // namespace

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {
  impl_->distance_request.enable_nearest_points = true;
  // No signed distances from FCL: with a mesh, FCL's own fallback asserts that its collision
  // query agrees with a negative distance, which fails for nearly touching pairs; for two
  // primitives, libccd's EPA asserts on nearly degenerate simplices (fcl issue #322; seen for
  // two of the Shadow hand's cylinders). Either aborts the process (Debian builds FCL with
  // assertions). Query() takes the depth of an overlap from a collision query instead.
  impl_->distance_request.enable_signed_distance = false;
  impl_->collision_request.num_max_contacts = 64;
  impl_->collision_request.enable_contact = true;
  // Signed distances and penetration depths through FCL's own GJK/EPA: libccd's EPA (the
  // default) asserts, and so aborts the process, on some nearly degenerate simplices (fcl issue
  // #322; Debian builds FCL with assertions), seen with the Shadow hand's links.
  impl_->collision_request.gjk_solver_type = fcl::GST_INDEP;
  // Collide() asks only whether the bodies overlap: no contact points (no EPA per triangle)
  // and one overlapping triangle ends the traversal. It was 60 % of a fixed hand's placement
  // library on the ball (the reach checks' motion validation), with 64 contacts and EPA.
  impl_->overlap_request.num_max_contacts = 1;
  impl_->overlap_request.enable_contact = false;
  impl_->overlap_request.gjk_solver_type = fcl::GST_INDEP;
}
CollisionWorld::~CollisionWorld() = default;

int CollisionWorld::size() const { return static_cast<int>(impl_->objects.size()); }

MeshModel::MeshModel(const TriangleMesh& mesh)
    : bvh_(BuildBvh(mesh)), vertices_(std::make_shared<const Eigen::Matrix3Xd>(mesh.vertices)) {}

int CollisionWorld::AddMesh(const MeshModel& model, const Eigen::Isometry3d& pose) {
  return impl_->Add(std::static_pointer_cast<fcl::BVHModel<fcl::OBBRSSd>>(model.bvh_), pose, LinkShape(),
                    model.vertices_);
}

int CollisionWorld::AddMesh(const TriangleMesh& mesh, const Eigen::Isometry3d& pose) {
  return impl_->Add(BuildBvh(mesh), pose, LinkShape(), std::make_shared<const Eigen::Matrix3Xd>(mesh.vertices));
}

int CollisionWorld::AddLink(const LinkShape& s, const Eigen::Isometry3d& pose) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw Error(std::string("collision world: link ") + what + " " + std::to_string(v) + " must be positive");
    }
  };
  switch (s.type) {
    case LinkShape::Type::kSphere:
      positive(s.radius, "radius");
      return impl_->Add(std::make_shared<fcl::Sphered>(s.radius), pose, s, nullptr);
    case LinkShape::Type::kCapsule:
      positive(s.radius, "radius");
      positive(s.length, "length");
      return impl_->Add(std::make_shared<fcl::Capsuled>(s.radius, s.length), pose, s, nullptr);
    case LinkShape::Type::kCylinder:
      positive(s.radius, "radius");
      positive(s.length, "length");
      return impl_->Add(std::make_shared<fcl::Cylinderd>(s.radius, s.length), pose, s, nullptr);
    case LinkShape::Type::kBox:
      for (int k = 0; k < 3; ++k) positive(s.size[k], "box size");
      return impl_->Add(std::make_shared<fcl::Boxd>(s.size), pose, s, nullptr);
    case LinkShape::Type::kMesh:
      return impl_->Add(BuildBvh(s.mesh), pose, LinkShape(), std::make_shared<const Eigen::Matrix3Xd>(s.mesh.vertices));
  }
  throw Error("collision world: unknown link shape");
}

int CollisionWorld::AddTable(double height) {
  if (!std::isfinite(height)) throw Error("collision world: table height must be finite");
  // FCL's distance has no half-space entries for every shape: the table's queries are
  // computed here exactly from each body's lowest point.
  return impl_->Add(std::make_shared<fcl::Halfspaced>(fcl::Vector3d::UnitZ(), height), Eigen::Isometry3d::Identity(),
                    LinkShape(), nullptr, height);
}

void CollisionWorld::SetPose(int id, const Eigen::Isometry3d& pose) {
  fcl::CollisionObjectd& o = impl_->Get(id);
  o.setTransform(pose);
  o.computeAABB();
}

bool CollisionWorld::Collide(int a, int b) {
  Impl& w = *impl_;
  w.Get(a);
  w.Get(b);
  if (!std::isnan(w.table[a]) || !std::isnan(w.table[b])) return Query(a, b).distance < 0.0;
  Eigen::Vector3d a0, a1, b0, b1;
  double ra, rb;
  if (w.Round(a, &a0, &a1, &ra) && w.Round(b, &b0, &b1, &rb)) return Query(a, b).distance < 0.0;
  w.collision_result.clear();
  fcl::collide(&w.Get(a), &w.Get(b), w.overlap_request, w.collision_result);
  return w.collision_result.isCollision();
}

namespace {

// Closest points of segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection 5.1.9).
void ClosestOnSegments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                       const Eigen::Vector3d& q2, Eigen::Vector3d* c1, Eigen::Vector3d* c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double kEps = 1e-18;
  if (a <= kEps && e <= kEps) {
    s = t = 0.0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *c1 = p1 + s * d1;
  *c2 = p2 + t * d2;
}

PairState Classify(double distance, const ContactBand& band) {
  return distance < -band.penetration_tol ? PairState::kPenetrating
         : distance <= band.gap_tol       ? PairState::kContact
                                          : PairState::kApart;
}
}  // namespace

bool CollisionWorld::Exact(int a, int b, Proximity* out) {
  Impl& w = *impl_;
  Proximity& p = *out;
  if (!std::isnan(w.table[a]) || !std::isnan(w.table[b])) {
    const bool table_first = !std::isnan(w.table[a]);
    const int body = table_first ? b : a;
    if (!std::isnan(w.table[body])) throw Error("collision world: two tables");
    const double h = table_first ? w.table[a] : w.table[b];
    const Eigen::Vector3d low = w.Lowest(body);
    const Eigen::Vector3d on_table(low.x(), low.y(), h);
    p.distance = low.z() - h;
    p.point_a = table_first ? on_table : low;
    p.point_b = table_first ? low : on_table;
    return true;
  }
  // Spheres and capsules against each other: exact from their axis segments (FCL's GJK/EPA
  // through libccd is slow and approximate for deeply overlapping capsules).
  {
    Eigen::Vector3d a0, a1, b0, b1, ca, cb;
    double ra, rb;
    if (w.Round(a, &a0, &a1, &ra) && w.Round(b, &b0, &b1, &rb)) {
      ClosestOnSegments(a0, a1, b0, b1, &ca, &cb);
      const Eigen::Vector3d d = cb - ca;
      const double len = d.norm();
      const Eigen::Vector3d u = len > 1e-15 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitZ();
      p.distance = len - ra - rb;
      p.point_a = ca + ra * u;
      p.point_b = cb - rb * u;
      return true;
    }
  }
  return false;
}

Proximity CollisionWorld::Query(int a, int b, const ContactBand& band) {
  Impl& w = *impl_;
  Proximity p;
  w.Get(a);
  w.Get(b);
  if (Exact(a, b, &p)) {
    p.state = Classify(p.distance, band);
    return p;
  }
  w.distance_result.clear();
  fcl::distance(&w.Get(a), &w.Get(b), w.distance_request, w.distance_result);
  p.distance = w.distance_result.min_distance;
  p.point_a = w.distance_result.nearest_points[0];
  p.point_b = w.distance_result.nearest_points[1];
  // FCL 0.7 may return a mesh-shape pair's witnesses in the other order: the witness on body a
  // is the one inside a's bounding box.
  {
    fcl::AABBd box = w.Get(a).getAABB();
    box.expand(fcl::Vector3d::Constant(1e-9));
    if (!box.contain(p.point_a) && box.contain(p.point_b)) std::swap(p.point_a, p.point_b);
  }
  // FCL's signed distance is 0 (or -1) for a mesh in collision (fcl issues #221, #491): the
  // penetration depth then comes from the contacts of a collision query, the deepest one.
  // (It returns a denormal, not 0, in some cases: anything below 1 nm is treated as touching.)
  if (p.distance < 1e-9 && !Deepest(a, b, &p)) p.distance = std::max(p.distance, 0.0);
  p.state = Classify(p.distance, band);
  return p;
}

bool CollisionWorld::Deepest(int a, int b, Proximity* p) {
  Impl& w = *impl_;
  w.collision_result.clear();
  fcl::collide(&w.Get(a), &w.Get(b), w.collision_request, w.collision_result);
  if (!w.collision_result.isCollision()) return false;
  double depth = 0.0;
  for (size_t i = 0; i < w.collision_result.numContacts(); ++i) {
    // Sign conventions differ between FCL's narrow phases (sphere-triangle reports negative
    // depths): the magnitude is the depth.
    const fcl::Contactd& c = w.collision_result.getContact(i);
    if (std::abs(c.penetration_depth) > depth) {
      depth = std::abs(c.penetration_depth);
      p->point_a = c.pos;
      p->point_b = c.pos;
    }
  }
  p->distance = -depth;
  return true;
}

double CollisionWorld::OverlapDistance(int a, int b) {
  impl_->Get(a);
  impl_->Get(b);
  Proximity p;
  if (Exact(a, b, &p)) return p.distance;  // the table and round pairs, no FCL query
  return Deepest(a, b, &p) ? p.distance : 0.0;
}

}  // namespace tvmmp::geometry
