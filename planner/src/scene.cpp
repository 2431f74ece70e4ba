#include "scene.h"

#include <limits>

namespace tvmmp::planner {

using geometry::Hand;

Scene::Scene(const Hand& hand, const ObjectModel& object, double table_height, const geometry::ContactBand& band)
    : hand_(hand), band_(band) {
  object_ = object.collision ? world_.AddMesh(*object.collision) : world_.AddMesh(object.mesh);
  table_ = world_.AddTable(table_height);
  // A link belongs to a finger when that finger's chain is the only one through it.
  std::vector<int> count(hand.links.size(), 0), owner(hand.links.size(), -1);
  for (size_t f = 0; f < hand.fingers.size(); ++f) {
    for (int l = hand.fingers[f].tip_link; l >= 0;) {
      ++count[l];
      owner[l] = static_cast<int>(f);
      const int j = hand.links[l].parent_joint;
      l = j >= 0 ? hand.joints[j].parent_link : -1;
    }
  }
  link_finger_.assign(hand.links.size(), -1);
  for (size_t l = 0; l < hand.links.size(); ++l) {
    if (count[l] == 1) link_finger_[l] = owner[l];
  }
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (const geometry::LinkCollision& c : hand.links[l].collision) {
      Body b;
      b.id = world_.AddLink(c.shape);
      b.link = static_cast<int>(l);
      b.finger = link_finger_[l];
      b.origin = c.origin;
      bodies_.push_back(b);
    }
  }
}

void Scene::SetObject(const Eigen::Isometry3d& pose) { world_.SetPose(object_, pose); }

void Scene::SetHand(const geometry::HandState& state) {
  for (const Body& b : bodies_) world_.SetPose(b.id, state.link_pose[b.link] * b.origin);
}

double Scene::ObjectDistance(int link) {
  double d = std::numeric_limits<double>::infinity();
  for (const Body& b : bodies_) {
    if (b.link == link) d = std::min(d, world_.Query(b.id, object_, band_).distance);
  }
  return d;
}

std::string Scene::CheckFinger(int finger, bool touching, std::string* detail) {
  const double tol = band_.penetration_tol;
  for (const Body& b : bodies_) {
    if (b.finger != finger) continue;
    const std::string& name = hand_.links[b.link].name;
    if (world_.Query(b.id, table_, band_).distance < -tol) {
      if (detail) *detail = "link '" + name + "' goes through the table";
      return "table_penetration";
    }
    if (world_.Collide(b.id, object_) && world_.Query(b.id, object_, band_).distance < -tol) {
      if (detail) *detail = "link '" + name + "' penetrates the object";
      return "object_penetration";
    }
  }
  if (touching) {
    const double d = ObjectDistance(hand_.fingers[finger].tip_link);
    if (d > band_.gap_tol || d < -tol) {
      if (detail) *detail = "finger '" + hand_.fingers[finger].name + "' tip is " + std::to_string(d) + " m from the object";
      return "contact_out_of_band";
    }
  }
  return "";
}

std::string Scene::Check(const std::vector<bool>& touching, std::string* detail) {
  auto fail = [&](const char* reason, const std::string& what) {
    if (detail) *detail = what;
    return std::string(reason);
  };
  const double tol = band_.penetration_tol;
  for (const Body& b : bodies_) {
    const std::string& name = hand_.links[b.link].name;
    if (world_.Query(b.id, table_, band_).distance < -tol) return fail("table_penetration", "link '" + name + "' goes through the table");
    if (!world_.Collide(b.id, object_)) continue;
    const double d = world_.Query(b.id, object_, band_).distance;
    if (d < -tol) return fail("object_penetration", "link '" + name + "' penetrates the object");
  }
  // Every touching fingertip within the band (its closest body to the object).
  for (size_t f = 0; f < hand_.fingers.size(); ++f) {
    if (f >= touching.size() || !touching[f]) continue;
    const int tip = hand_.fingers[f].tip_link;
    const double d = ObjectDistance(tip);
    if (d > band_.gap_tol || d < -tol) {
      return fail("contact_out_of_band", "finger '" + hand_.fingers[f].name + "' tip is " + std::to_string(d) + " m from the object");
    }
  }
  return FingerPairs(-1, detail);
}

std::string Scene::CheckMoving(int finger, std::string* detail) {
  const std::string why = CheckFinger(finger, false, detail);
  return why.empty() ? FingerPairs(finger, detail) : why;
}

std::string Scene::FingerPairs(int finger, std::string* detail) {
  const double tol = band_.penetration_tol;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].finger < 0) continue;
    for (size_t k = i + 1; k < bodies_.size(); ++k) {
      if (bodies_[k].finger < 0 || bodies_[k].finger == bodies_[i].finger) continue;
      if (finger >= 0 && bodies_[i].finger != finger && bodies_[k].finger != finger) continue;
      if (!world_.Collide(bodies_[i].id, bodies_[k].id)) continue;
      if (world_.Query(bodies_[i].id, bodies_[k].id, band_).distance < -tol) {
        if (detail) {
          *detail = "links '" + hand_.links[bodies_[i].link].name + "' and '" + hand_.links[bodies_[k].link].name + "' collide";
        }
        return "finger_collision";
      }
    }
  }
  return "";
}

}  // namespace tvmmp::planner
