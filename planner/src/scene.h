// The planner's collision scene (internal): one per thread. A hand's link shapes, the object
// mesh and the table in one FCL world, and the validity rules of a grasp.
#pragma once

#include <string>
#include <vector>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/object.h"

namespace tvmmp::planner {

class Scene {
 public:
  Scene(const geometry::Hand& hand, const ObjectModel& object, double table_height, const geometry::ContactBand& band);

  void SetObject(const Eigen::Isometry3d& pose);
  void SetHand(const geometry::HandState& state);

  /// Empty when valid, else the reason key ("table_penetration", "object_penetration",
  /// "finger_collision", "contact_out_of_band") with a detail naming the link. Fingers with
  /// `touching[f]` must have their tip in the contact band with the object; every other body
  /// must not penetrate the object, the table or another finger beyond the tolerance.
  std::string Check(const std::vector<bool>& touching, std::string* detail = nullptr);

  /// The same checks for the bodies of one finger against the table and the object only.
  std::string CheckFinger(int finger, bool touching, std::string* detail = nullptr);

  /// One finger moving among the others at rest: its bodies against the table, the object
  /// (no contact band: it is approaching) and the other fingers' bodies.
  std::string CheckMoving(int finger, std::string* detail = nullptr);

  /// Smallest signed distance of any body of `link` to the object [m] (+inf: no bodies).
  double ObjectDistance(int link);
  /// Finger owning each link (-1: the palm or links shared by fingers).
  const std::vector<int>& link_finger() const { return link_finger_; }

 private:
  struct Body {
    int id = -1, link = -1, finger = -1;
    Eigen::Isometry3d origin;
  };
  const geometry::Hand& hand_;
  geometry::ContactBand band_;
  geometry::CollisionWorld world_;
  int object_ = -1, table_ = -1;
  std::vector<Body> bodies_;
  std::vector<int> link_finger_;

  // Bodies of different fingers that penetrate beyond the tolerance; only pairs with a body of
  // `finger` when finger >= 0.
  std::string FingerPairs(int finger, std::string* detail);
};

}  // namespace tvmmp::planner
