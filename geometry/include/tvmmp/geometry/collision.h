// The collision world of a grasp through FCL: object meshes as BVH models built once, hand
// links as primitives (capsule and cylinder along their local z, centred; box; sphere) or
// meshes, and the table as a half-space z <= height. Queries give a signed distance (negative:
// penetration depth) with witness points, and classify a pair against the contact band.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "tvmmp/geometry/mesh.h"

namespace tvmmp::geometry {

struct LinkShape {
  enum class Type { kSphere, kCapsule, kCylinder, kBox, kMesh };
  Type type = Type::kSphere;
  double radius = 0.0;                             ///< sphere, capsule, cylinder [m]
  double length = 0.0;                             ///< capsule (between the cap centres), cylinder [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box edge lengths [m]
  TriangleMesh mesh;                               ///< kMesh, in the link frame [m]
};

/// A pair is in contact when its signed distance is in [-penetration_tol, gap_tol]; deeper is
/// penetration, farther is apart.
struct ContactBand {
  double penetration_tol = 0.5e-3;  ///< [m]
  double gap_tol = 1.0e-3;          ///< [m]
};

enum class PairState { kApart, kContact, kPenetrating };
const char* ToString(PairState s);

struct Proximity {
  double distance = 0.0;  ///< signed [m]: negative is the penetration depth
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();  ///< witnesses
  PairState state = PairState::kApart;
};

/// A mesh's bounding-volume hierarchy, built once and shared by any number of collision worlds
/// (one per thread: queries only read it).
class MeshModel {
 public:
  explicit MeshModel(const TriangleMesh& mesh);

 private:
  friend class CollisionWorld;
  std::shared_ptr<void> bvh_;  // fcl::BVHModel<fcl::OBBRSSd>
  std::shared_ptr<const Eigen::Matrix3Xd> vertices_;
};

class CollisionWorld {
 public:
  CollisionWorld();
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// Adds a body; returns its id. The mesh's BVH is built here, once.
  int AddMesh(const TriangleMesh& mesh, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  /// Adds a body sharing a prebuilt BVH.
  int AddMesh(const MeshModel& model, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  int AddLink(const LinkShape& shape, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  /// The table: the half-space z <= height; returns its id.
  int AddTable(double height = 0.0);
  void SetPose(int id, const Eigen::Isometry3d& pose);

  /// Signed distance between two bodies with witness points, classified against `band`.
  Proximity Query(int a, int b, const ContactBand& band = {});
  bool Collide(int a, int b);
  /// The signed distance of two bodies that Collide() found overlapping, as Query() gives it
  /// for an overlap (minus the deepest contact's depth of a collision query), without Query's
  /// distance query first (FCL's distance of overlapping meshes is 0: it only says they
  /// overlap, which Collide() said). 0 when the collision query finds no contact.
  double OverlapDistance(int a, int b);

  int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // The deepest contact of a collision query into *p (distance minus its depth); false when the
  // query finds none.
  bool Deepest(int a, int b, Proximity* p);
  // The pairs whose distance is exact without FCL (a body and the table, two spheres or
  // capsules), into *p without its state; false for any other pair.
  bool Exact(int a, int b, Proximity* p);
};

}  // namespace tvmmp::geometry
