// The planner's collision scene (internal): one per thread. A hand's link shapes, the object
// mesh and the table in one FCL world, and the validity rules of a grasp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/rejection.h"

namespace tvmmp::planner {

/// A check's verdict: nothing (valid) or why not.
using Verdict = std::optional<Rejection>;

class Scene {
 public:
  /// `clearance` [m]: at a grasp, every body other than a touching fingertip keeps this far from
  /// the object (see Check).
  Scene(const geometry::Hand& hand, const ObjectModel& object, double table_height, const geometry::ContactBand& band,
        double clearance = 0.0);

  void SetObject(const Eigen::Isometry3d& pose);
  void SetHand(const geometry::HandState& state);

  /// Nothing when valid, else the reason (table or object penetration, finger collision, contact
  /// out of band, link clearance) with a detail naming the link.
  /// Fingers with `touching[f]` must have their tip in the contact band with the object; every
  /// body must not penetrate the object, the table or another finger beyond the tolerance; when
  /// some finger touches (a grasp), every body other than a touching tip link keeps the
  /// clearance from the object, and so does a touching capsule or cylinder tip link behind its
  /// rounded end (its shank: beyond 1.5 radii from the tip's centre).
  Verdict Check(const std::vector<bool>& touching, std::string* detail = nullptr);

  /// The same checks for the bodies of one finger against the table and the object only.
  Verdict CheckFinger(int finger, bool touching, std::string* detail = nullptr);

  /// One finger moving among the others at rest: its bodies against the table, the object
  /// (no contact band: it is approaching) and the other fingers' bodies; every body of it but
  /// the tip clear of the object (Clear).
  Verdict CheckMoving(int finger, std::string* detail = nullptr);
  /// Every body of `finger` (-1: of the hand) but the fingertips clear of the object by the
  /// penetration tolerance (0.5 mm): an approach that grazed the object with them would push it
  /// (a resting ball rolls away) before the fingertips hold it.
  Verdict Clear(int finger, std::string* detail = nullptr);

  /// Finger f's bodies against those of the fingers with `among[g]` (finger collision).
  Verdict CheckPairs(int finger, const std::vector<bool>& among, std::string* detail = nullptr);

  /// Whether some collision shape of finger f's tip link overlaps the object (after SetHand).
  bool TipOverlaps(int finger);
  /// Off: every overlap query goes to FCL, none is answered by the cheap surface tests that
  /// prove a body cannot overlap (MayOverlap). The verdicts are the same; for tests.
  void set_cheap_overlap_tests(bool on) { cheap_overlap_tests_ = on; }
  /// The link the last kObjectPenetration verdict of Check, CheckFinger or CheckMoving named.
  int penetrating_link() const { return penetrating_link_; }

  /// Finger owning each link (-1: the palm or links shared by fingers).
  const std::vector<int>& link_finger() const { return link_finger_; }

 private:
  struct Body {
    int id = -1, link = -1, finger = -1;
    bool tip = false;  // on its finger's tip link
    Eigen::Isometry3d origin;
    double bound = 0.0;  // radius of a sphere about the shape's origin that contains it [m]
    // Spheres (centre in the shape's frame, radius) that together contain the shape: where none
    // comes near the object, the body keeps its clearance without an FCL distance query.
    std::vector<std::pair<Eigen::Vector3d, double>> cover;
    // Points on the shape's surface (shape frame; a mesh's vertices, a grid of at most 2 mm on a
    // primitive tip): one of them within the gap of the surface proves a body that does not
    // overlap the object is in the contact band, without an FCL distance query.
    Eigen::Matrix3Xd vertices;
  };
  // Points on the axis of a capsule or cylinder tip link behind its rounded end (link frame),
  // with the shape's radius.
  struct Shank {
    int finger = -1, link = -1;
    std::vector<Eigen::Vector3d> points;
    double radius = 0.0;
  };
  const geometry::Hand& hand_;
  const ObjectModel& object_;
  geometry::ContactBand band_;
  double clearance_ = 0.0;
  Eigen::Isometry3d object_pose_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> link_pose_;
  std::vector<Shank> shanks_;
  Eigen::Vector3d object_lo_, object_hi_;  // the object's bounding box, object frame
  // From c (object frame) to that box [m]: at most the distance to the object.
  double BoxDistance(const Eigen::Vector3d& c) const;

  // False only where body b cannot overlap the object's collision mesh: no sphere of its cover
  // comes within a margin (0.1 mm, and the collision copy's deviation) of the surface, so FCL,
  // which collides surfaces, would find no overlapping triangle. Cheaper than that query.
  bool MayOverlap(const Body& b) const;
  // Body b's shape frame in the object's frame.
  Eigen::Isometry3d ShapeInObject(const Body& b) const;
  // Whether some sphere of b's cover (b at `shape`, object frame) comes within d of the surface.
  bool CoverWithin(const Body& b, const Eigen::Isometry3d& shape, double d) const;
  bool cheap_overlap_tests_ = true;
  // The clearance of body b (or of finger f's shank); empty when kept.
  // The body at least `clearance` [m] from the object (< 0: the link clearance).
  Verdict Clearance(const Body& b, std::string* detail, double clearance = -1.0);
  Verdict ShankClearance(int finger, std::string* detail);
  geometry::CollisionWorld world_;
  int object_id_ = -1, table_ = -1;
  std::vector<Body> bodies_;
  std::vector<int> link_finger_;

  // Bodies of different fingers that penetrate beyond the tolerance; only pairs with a body of
  // `finger` when finger >= 0, and then only with fingers g with among[g] when given.
  Verdict FingerPairs(int finger, std::string* detail, const std::vector<bool>* among = nullptr);
  // Penetration of finger f's bodies (every finger's when f < 0) into the table and the object
  // beyond the tolerance; depth[i] gets body i's signed distance where it overlaps the object
  // (NaN where it does not: its distance is then >= 0).
  Verdict Penetration(int f, std::vector<double>* depth, std::string* detail);
  // Whether finger f's tip link is in the contact band, after Penetration: some body of it
  // overlapping the object (within the tolerance, or Penetration had failed) or, not
  // overlapping, closer than the band's gap.
  Verdict TipInBand(int f, const std::vector<double>& depth, std::string* detail);
  std::vector<double> depth_;  // Penetration's, reused
  int penetrating_link_ = -1;
};

}  // namespace tvmmp::planner
