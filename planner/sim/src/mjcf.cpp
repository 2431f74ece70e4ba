#include "tvmmp/sim/mjcf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "tvmmp/error.h"
#include "tvmmp/geometry/convex_decomposition.h"
#include "tvmmp/metric/convex_hull.h"

namespace tvmmp::sim {

namespace {

using geometry::Hand;
using geometry::LinkShape;

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

// MuJoCo's quaternion order: w x y z.
std::string Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

std::string PoseAttr(const Eigen::Isometry3d& T) {
  return "pos=\"" + Vec(T.translation()) + "\" quat=\"" + Quat(T.linear()) + "\"";
}

std::string Vertices(const Eigen::Matrix3Xd& V) {
  std::string o;
  for (Eigen::Index i = 0; i < V.cols(); ++i) o += (i ? " " : "") + Vec(V.col(i));
  return o;
}

std::string Faces(const std::vector<Eigen::Vector3i>& F) {
  std::string o;
  for (size_t i = 0; i < F.size(); ++i) {
    o += (i ? " " : "") + std::to_string(F[i].x()) + " " + std::to_string(F[i].y()) + " " + std::to_string(F[i].z());
  }
  return o;
}

// The vertices the simulator's hulls are built from: a dense scan's collision copy (within
// 0.05 mm of it), else the mesh's own.
const Eigen::Matrix3Xd& HullVertices(const planner::ObjectModel& object) {
  return object.collision_mesh ? object.collision_mesh->vertices : object.mesh.vertices;
}

}  // namespace

ObjectGeometry MakeObjectGeometry(const planner::ObjectModel& object, const ModelOptions& o) {
  // Convex when the hull's volume is within convex_tolerance of the mesh's own. A dense scan's
  // collision copy stands in for its vertices (MuJoCo's hull of a million of them stalls it).
  ObjectGeometry g;
  const Eigen::Matrix3Xd& vertices = HullVertices(object);
  const ConvexHull hull = ComputeConvexHull(vertices, true);
  g.convex = hull.volume <= object.properties.volume * (1.0 + o.convex_tolerance);
  if (g.convex) {
    g.pieces = {vertices};
    return g;
  }
  geometry::ConvexDecompositionOptions d;
  d.tolerance = o.decomposition_tolerance;
  d.max_pieces = o.max_pieces;
  geometry::ConvexDecomposition cd = geometry::DecomposeConvex(*object.surface, d);
  g.pieces = std::move(cd.pieces);
  g.excess = cd.excess;
  return g;
}

namespace {

// The hand as MJCF bodies, one per link, nested as the kinematic tree, with their joints,
// inertials and collision geoms (each finger colliding with the object, the table and the
// other fingers; the palm with the object and the table).
class HandBodies {
 public:
  HandBodies(const Hand& hand, const ModelOptions& o, int all_fingers)
      : hand_(hand),
        o_(o),
        free_hand_(hand.mount == geometry::Mount::kFree),
        link_finger_(hand.LinkFingers()),
        all_fingers_(all_fingers),
        children_(hand.links.size()) {
    for (size_t j = 0; j < hand.joints.size(); ++j)
      children_[hand.joints[j].parent_link].push_back(static_cast<int>(j));
  }

  // Link `link` and its subtree, indented for `depth`.
  void Write(std::ostream& x, int link, int depth) const {
    const geometry::HandLink& L = hand_.links[link];
    const std::string pad(2 * depth + 4, ' ');
    const int pj = L.parent_joint;
    if (pj < 0) {
      x << pad << "<body name=\"link:" << Esc(L.name) << "\" " << PoseAttr(hand_.base_pose) << ">\n";
      if (free_hand_) x << pad << "  <freejoint name=\"wrist\"/>\n";
    } else {
      const geometry::HandJoint& J = hand_.joints[pj];
      x << pad << "<body name=\"link:" << Esc(L.name) << "\" " << PoseAttr(J.origin) << ">\n";
      if (J.type != geometry::JointType::kFixed) {
        x << pad << "  <joint name=\"joint:" << Esc(J.name) << "\" type=\""
          << (J.type == geometry::JointType::kRevolute ? "hinge" : "slide") << "\" axis=\"" << Vec(J.axis)
          << "\" limited=\"true\" range=\"" << Num(std::isfinite(J.lower) ? J.lower : -1e6) << " "
          << Num(std::isfinite(J.upper) ? std::max(J.upper, J.lower + 1e-9) : 1e6) << "\" armature=\""
          << Num(o_.armature) << "\"/>\n";
      }
    }
    Inertial(x, link, pad);
    Geoms(x, link, pad);
    for (int j : children_[link]) Write(x, hand_.joints[j].child_link, depth + 1);
    x << pad << "</body>\n";
  }

 private:
  // A link moved by a joint needs mass (a free hand's root too); a fixed hand's root, and the
  // links fixed to it, are welded to the world.
  void Inertial(std::ostream& x, int link, const std::string& pad) const {
    const geometry::HandLink& L = hand_.links[link];
    const int pj = L.parent_joint;
    const bool moving = (pj < 0 && free_hand_) || (pj >= 0 && (free_hand_ || !hand_.ChainDofs(link).empty()));
    if (!moving && !(L.mass > 0)) return;
    double mass = L.mass;
    Eigen::Matrix3d I = L.inertia;
    if (mass < o_.min_link_mass) {
      mass = o_.min_link_mass;
      I = Eigen::Matrix3d::Identity() * 0.4 * mass * 1e-4;  // a 1 cm sphere's
    }
    const double floor = 1e-12 + 1e-6 * I.trace();
    I += floor * Eigen::Matrix3d::Identity();
    x << pad << "  <inertial pos=\"" << Vec(L.com) << "\" mass=\"" << Num(mass) << "\" fullinertia=\"" << Num(I(0, 0))
      << " " << Num(I(1, 1)) << " " << Num(I(2, 2)) << " " << Num(I(0, 1)) << " " << Num(I(0, 2)) << " " << Num(I(1, 2))
      << "\"/>\n";
  }

  void Geoms(std::ostream& x, int link, const std::string& pad) const {
    const geometry::HandLink& L = hand_.links[link];
    const int f = link_finger_[link];
    const int contype = f >= 0 ? FingerBit(f) : kPalmBit;
    const int conaffinity =
        f >= 0 ? (kObjectBit | kTableBit | (all_fingers_ & ~FingerBit(f))) : (kObjectBit | kTableBit);
    for (size_t k = 0; k < L.collision.size(); ++k) {
      const geometry::LinkCollision& c = L.collision[k];
      const LinkShape& sh = c.shape;
      x << pad << "  <geom name=\"geom:" << Esc(L.name) << ":" << k << "\" " << PoseAttr(c.origin) << " contype=\""
        << contype << "\" conaffinity=\"" << conaffinity << "\" ";
      switch (sh.type) {
        case LinkShape::Type::kSphere:
          x << "type=\"sphere\" size=\"" << Num(sh.radius) << "\"";
          break;
        case LinkShape::Type::kCapsule:
          x << "type=\"capsule\" size=\"" << Num(sh.radius) << " " << Num(0.5 * sh.length) << "\"";
          break;
        case LinkShape::Type::kCylinder:
          x << "type=\"cylinder\" size=\"" << Num(sh.radius) << " " << Num(0.5 * sh.length) << "\"";
          break;
        case LinkShape::Type::kBox:
          x << "type=\"box\" size=\"" << Vec(0.5 * sh.size) << "\"";
          break;
        case LinkShape::Type::kMesh:
          x << "type=\"mesh\" mesh=\"mesh:" << Esc(L.name) << ":" << k << "\"";
          break;
      }
      x << "/>\n";
    }
  }

  const Hand& hand_;
  const ModelOptions& o_;
  const bool free_hand_;
  const std::vector<int> link_finger_;
  const int all_fingers_;
  std::vector<std::vector<int>> children_;
};

// The assets: the link meshes and the object's convex pieces (its hull or its mesh when it is
// convex), the object's model facts into *out.
void WriteAssets(std::ostream& x, const Hand& hand, const planner::ObjectModel& object, const ObjectGeometry& og,
                 MjcfModel* out) {
  x << "  <asset>\n";
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (size_t k = 0; k < hand.links[l].collision.size(); ++k) {
      const LinkShape& sh = hand.links[l].collision[k].shape;
      if (sh.type != LinkShape::Type::kMesh) continue;
      x << "    <mesh name=\"mesh:" << Esc(hand.links[l].name) << ":" << k << "\" vertex=\""
        << Vertices(sh.mesh.vertices) << "\"/>\n";
    }
  }
  const std::vector<Eigen::Matrix3Xd>& pieces = og.pieces;
  out->object_convex = og.convex;
  out->object_excess = og.excess;
  out->object_pieces = static_cast<int>(pieces.size());
  if (out->object_convex && object.collision_mesh) {
    x << "    <mesh name=\"object:0\" vertex=\"" << Vertices(HullVertices(object)) << "\"/>\n";
  } else if (out->object_convex) {
    x << "    <mesh name=\"object:0\" vertex=\"" << Vertices(object.mesh.vertices) << "\" face=\""
      << Faces(object.mesh.triangles) << "\"/>\n";
  } else {
    for (size_t k = 0; k < pieces.size(); ++k)
      x << "    <mesh name=\"object:" << k << "\" vertex=\"" << Vertices(pieces[k]) << "\"/>\n";
    x << "    <mesh name=\"object:support\" vertex=\"" << Vertices(HullVertices(object)) << "\"/>\n";
    out->notes.push_back("object '" + object.name + "' is not convex: simulated as " + std::to_string(pieces.size()) +
                         " convex pieces reaching at most " + Num(1e3 * out->object_excess) + " mm out of its mesh");
  }
  x << "  </asset>\n";
}

// The object: a free body (its pose is set through the free joint's qpos) of `object_mass`,
// its convex pieces colliding with the hand (and the table, when it is one piece; else its hull,
// invisible, stands on the table).
void WriteObject(std::ostream& x, const planner::ObjectModel& object, double object_mass, int pieces, bool convex,
                 int all_fingers) {
  const double density = object_mass / object.properties.volume;
  const Eigen::Matrix3d I = density * object.properties.inertia_per_density;
  x << "    <body name=\"object\">\n      <freejoint name=\"object\"/>\n"
    << "      <inertial pos=\"" << Vec(object.properties.center_of_mass) << "\" mass=\"" << Num(object_mass)
    << "\" fullinertia=\"" << Num(I(0, 0)) << " " << Num(I(1, 1)) << " " << Num(I(2, 2)) << " " << Num(I(0, 1)) << " "
    << Num(I(0, 2)) << " " << Num(I(1, 2)) << "\"/>\n";
  for (int k = 0; k < pieces; ++k) {
    x << "      <geom name=\"object:" << k << "\" type=\"mesh\" mesh=\"object:" << k << "\" contype=\"" << kObjectBit
      << "\" conaffinity=\"" << ((convex ? kTableBit : 0) | kPalmBit | all_fingers) << "\"/>\n";
  }
  if (!convex) {
    x << "      <geom name=\"object:support\" type=\"mesh\" mesh=\"object:support\" contype=\"" << kSupportBit
      << "\" conaffinity=\"" << kTableBit << "\" rgba=\"0 0 0 0\"/>\n";
  }
  x << "    </body>\n";
}

// A free hand's wrist weld and the coupled joints (metric/spec.md section 8): q_joint = offset +
// multiplier q_actuated, as a rigid joint equality; only the actuated joint has a motor.
void WriteEqualities(std::ostream& x, const Hand& hand, const ModelOptions& o) {
  std::ostringstream eq;
  if (hand.mount == geometry::Mount::kFree) {
    eq << "    <weld name=\"wrist\" body1=\"link:" << Esc(hand.links[0].name) << "\" body2=\"wrist_target\" solref=\""
       << Num(o.contact_timeconst) << " 1\"/>\n";
  }
  for (const geometry::HandJoint& J : hand.joints) {
    if (J.mimic.empty() || J.dof < 0) continue;
    eq << "    <joint name=\"coupling:" << Esc(J.name) << "\" joint1=\"joint:" << Esc(J.name)
       << "\" joint2=\"joint:" << Esc(hand.dof(J.dof).name) << "\" polycoef=\"" << Num(J.offset) << " "
       << Num(J.multiplier) << " 0 0 0\" solref=\"" << Num(o.contact_timeconst) << " 1\"/>\n";
  }
  if (!eq.str().empty()) x << "  <equality>\n" << eq.str() << "  </equality>\n";
}

// A torque motor per dof, limited to the largest torque of the joint's operating range.
void WriteActuators(std::ostream& x, const Hand& hand) {
  x << "  <actuator>\n";
  for (int i = 0; i < hand.num_dofs(); ++i) {
    const geometry::HandJoint& J = hand.dof(i);
    double tau = 0.0;
    for (int q = 0; q < 4; ++q) {
      for (const Vector2d& v : J.range.polygon(static_cast<Quadrant>(q))) tau = std::max(tau, v.x());
    }
    x << "    <motor name=\"motor:" << Esc(J.name) << "\" joint=\"joint:" << Esc(J.name)
      << "\" ctrllimited=\"true\" ctrlrange=\"" << Num(-tau) << " " << Num(tau) << "\"/>\n";
  }
  x << "  </actuator>\n";
}

}  // namespace

MjcfModel BuildMjcf(const Hand& hand, const planner::ObjectModel& object, double object_mass, double friction,
                    double table_height, const ModelOptions& o, const ObjectGeometry* given) {
  if (static_cast<int>(hand.fingers.size()) > kMaxFingers) {
    throw Error("hand '" + hand.name + "': the simulation models at most " + std::to_string(kMaxFingers) +
                " fingers, it has " + std::to_string(hand.fingers.size()));
  }
  if (!(object_mass > 0) || !(friction > 0)) throw Error("simulation: object mass and friction must be positive");
  MjcfModel out;
  const bool free_hand = hand.mount == geometry::Mount::kFree;
  int all_fingers = 0;
  for (size_t f = 0; f < hand.fingers.size(); ++f) all_fingers |= FingerBit(static_cast<int>(f));

  std::ostringstream x;
  x << "<mujoco model=\"" << Esc(hand.name + " grasping " + object.name) << "\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"true\"/>\n"
    << "  <option timestep=\"" << Num(o.timestep) << "\" gravity=\"0 0 " << Num(-geometry::kGravity) << "\" cone=\""
    << (o.elliptic_cone ? "elliptic" : "pyramidal") << "\" noslip_iterations=\"" << o.noslip_iterations << "\"/>\n"
    << "  <size njmax=\"2000\" nconmax=\"500\"/>\n"
    << "  <default><geom condim=\"3\" friction=\"" << Num(friction) << " 0 0\" solref=\"" << Num(o.contact_timeconst)
    << " " << Num(o.contact_dampratio) << "\" solimp=\"" << Num(o.solimp_d0) << " " << Num(o.solimp_dwidth) << " "
    << Num(o.solimp_width) << "\"/></default>\n";
  ObjectGeometry computed;
  if (!given) computed = MakeObjectGeometry(object, o);
  WriteAssets(x, hand, object, given ? *given : computed, &out);
  x << "  <worldbody>\n";
  const int object_on_table = out.object_convex ? kObjectBit : kSupportBit;
  x << "    <geom name=\"table\" type=\"plane\" pos=\"0 0 " << Num(table_height) << "\" size=\"0 0 1\" contype=\""
    << kTableBit << "\" conaffinity=\"" << (object_on_table | kPalmBit | all_fingers) << "\"/>\n";
  HandBodies(hand, o, all_fingers).Write(x, 0, 0);
  WriteObject(x, object, object_mass, out.object_pieces, out.object_convex, all_fingers);
  // A free hand's wrist is driven as by an arm: its root is welded to a mocap body the
  // simulation moves (the weld gives the hand real velocities, so friction carries the object).
  if (free_hand) x << "    <body name=\"wrist_target\" mocap=\"true\" " << PoseAttr(hand.base_pose) << "/>\n";
  x << "  </worldbody>\n";
  WriteEqualities(x, hand, o);
  WriteActuators(x, hand);
  x << "</mujoco>\n";
  out.xml = x.str();
  return out;
}

}  // namespace tvmmp::sim
