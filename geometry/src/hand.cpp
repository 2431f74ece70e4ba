// Hand trees: validation, forward kinematics, Jacobians, gravity torques and inverse kinematics.
#include "tvmmp/geometry/hand.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "tvmmp/error.h"

namespace tvmmp::geometry {

const char* ToString(JointType t) {
  switch (t) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "?";
}

int Hand::FindLink(const std::string& link_name) const {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

int Hand::LinkIndex(const std::string& link_name) const {
  const int i = FindLink(link_name);
  if (i >= 0) return i;
  std::string list;
  for (size_t k = 0; k < links.size() && k < 12; ++k) list += (k ? ", " : "") + links[k].name;
  if (links.size() > 12) list += ", ...";
  throw Error("hand '" + name + "' has no link '" + link_name + "' (links: " + list + ")");
}

int Hand::FindFinger(const std::string& finger_name) const {
  for (size_t i = 0; i < fingers.size(); ++i) {
    if (fingers[i].name == finger_name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::VectorXd Hand::LowerLimits() const {
  Eigen::VectorXd v(num_dofs());
  for (int i = 0; i < num_dofs(); ++i) v[i] = dof(i).lower;
  return v;
}

Eigen::VectorXd Hand::UpperLimits() const {
  Eigen::VectorXd v(num_dofs());
  for (int i = 0; i < num_dofs(); ++i) v[i] = dof(i).upper;
  return v;
}

Eigen::VectorXd Hand::Clamp(const Eigen::VectorXd& q) const {
  return q.cwiseMax(LowerLimits()).cwiseMin(UpperLimits());
}

double LargestTorque(const OperatingRange& range) {
  double tau = 0.0;
  for (int q = 0; q < 4; ++q) {
    for (const Vector2d& v : range.polygon(static_cast<Quadrant>(q))) tau = std::max(tau, v.x());
  }
  return tau;
}

double TorqueLimit(const OperatingRange& range, bool positive, double qdot) {
  const bool same = (qdot >= 0) == positive;
  const Quadrant q = positive ? (same ? Quadrant::kPP : Quadrant::kPM) : (same ? Quadrant::kMM : Quadrant::kMP);
  const OperatingRange::Polygon& P = range.polygon(q);
  const double w = std::abs(qdot);
  double best = 0.0;
  bool any = false;
  for (size_t i = 0; i < P.size(); ++i) {
    const Vector2d& a = P[i];
    const Vector2d& b = P[(i + 1) % P.size()];
    const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    if (w < lo || w > hi) continue;
    const double t = hi > lo ? a.x() + (b.x() - a.x()) * (w - a.y()) / (b.y() - a.y()) : std::max(a.x(), b.x());
    best = std::max(best, t);
    any = true;
  }
  return any ? best : 0.0;
}

double Hand::ServoStiffness(int i) const {
  const HandJoint& j = dof(i);
  return j.servo_stiffness > 0.0 ? j.servo_stiffness : LargestTorque(j.range) / kDefaultServoSaturation;
}

Eigen::VectorXd Hand::ServoStiffnesses() const {
  Eigen::VectorXd k(num_dofs());
  for (int i = 0; i < num_dofs(); ++i) k[i] = ServoStiffness(i);
  return k;
}

std::vector<int> Hand::LinkFingers() const {
  std::vector<int> count(links.size(), 0), owner(links.size(), -1);
  for (size_t f = 0; f < fingers.size(); ++f) {
    for (int l = fingers[f].tip_link; l >= 0;) {
      ++count[l];
      owner[l] = static_cast<int>(f);
      const int j = links[l].parent_joint;
      l = j >= 0 ? joints[j].parent_link : -1;
    }
  }
  for (size_t l = 0; l < links.size(); ++l) {
    if (count[l] != 1) owner[l] = -1;
  }
  return owner;
}

std::vector<int> Hand::ChainDofs(int link) const {
  std::vector<int> dofs;
  for (int j = links.at(link).parent_joint; j >= 0; j = links[joints[j].parent_link].parent_joint) {
    if (joints[j].dof >= 0) dofs.push_back(joints[j].dof);
  }
  std::reverse(dofs.begin(), dofs.end());
  // A coupled joint repeats its actuator: keep the first (root-most) occurrence.
  std::vector<int> unique;
  for (int d : dofs) {
    if (std::find(unique.begin(), unique.end(), d) == unique.end()) unique.push_back(d);
  }
  return unique;
}

bool Hand::coupled() const {
  return std::any_of(joints.begin(), joints.end(), [](const HandJoint& j) { return !j.mimic.empty(); });
}

Eigen::VectorXd Hand::JointValues(const Eigen::VectorXd& q) const {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<int>(joints.size()));
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].dof >= 0) v[static_cast<int>(j)] = joints[j].multiplier * q[joints[j].dof] + joints[j].offset;
  }
  return v;
}

Eigen::MatrixXd Hand::CouplingMatrix(Eigen::VectorXd* c) const {
  std::vector<int> movable;
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].dof >= 0) movable.push_back(static_cast<int>(j));
  }
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(static_cast<int>(movable.size()), num_dofs());
  if (c) c->setZero(static_cast<int>(movable.size()));
  for (size_t r = 0; r < movable.size(); ++r) {
    const HandJoint& jt = joints[movable[r]];
    M(static_cast<int>(r), jt.dof) = jt.multiplier;
    if (c) (*c)[static_cast<int>(r)] = jt.offset;
  }
  return M;
}

int Hand::PalmLink() const {
  if (fingers.empty()) return 0;
  // Chains root first; the palm is the last link they all share.
  std::vector<std::vector<int>> chains;
  for (const Finger& f : fingers) {
    std::vector<int> chain;
    for (int l = f.tip_link; l >= 0;) {
      chain.push_back(l);
      const int j = links[l].parent_joint;
      l = j >= 0 ? joints[j].parent_link : -1;
    }
    std::reverse(chain.begin(), chain.end());
    chains.push_back(chain);
  }
  int palm = 0;
  for (size_t k = 0;; ++k) {
    for (const auto& ch : chains) {
      if (k >= ch.size() || ch[k] != chains[0][k]) return palm;
    }
    palm = chains[0][k];
  }
}

namespace {

// Hand::Finalize's passes, in order; each throws Error naming the hand (`where`) and the part.

void AddNote(Hand* h, const std::string& n) {
  if (std::find(h->notes.begin(), h->notes.end(), n) == h->notes.end()) h->notes.push_back(n);
}

// Names, masses and inertials of the links.
void CheckLinks(const Hand& h, const std::string& where) {
  if (h.links.empty()) throw Error(where + ": no links");
  std::set<std::string> names;
  for (const HandLink& l : h.links) {
    if (l.name.empty()) throw Error(where + ": a link has no name");
    if (!names.insert(l.name).second) throw Error(where + ": link '" + l.name + "' is defined twice");
    if (!std::isfinite(l.mass) || l.mass < 0.0) {
      throw Error(where + ": link '" + l.name + "': mass " + std::to_string(l.mass) + " must be >= 0");
    }
    if (!l.com.allFinite() || !l.inertia.allFinite())
      throw Error(where + ": link '" + l.name + "': non-finite inertial");
  }
}

// Each joint's links, origin, unit axis and limits; every link's parent joint.
void ConnectJoints(Hand* h, const std::string& where) {
  std::set<std::string> names;
  for (HandLink& l : h->links) l.parent_joint = -1;
  for (size_t j = 0; j < h->joints.size(); ++j) {
    HandJoint& jt = h->joints[j];
    const std::string w = where + ": joint '" + jt.name + "'";
    if (!names.insert(jt.name).second) throw Error(w + " is defined twice");
    if (jt.parent_link < 0 || jt.child_link < 0) throw Error(w + ": parent or child link missing");
    if (h->links[jt.child_link].parent_joint >= 0) {
      throw Error(w + ": link '" + h->links[jt.child_link].name + "' already has a parent joint");
    }
    h->links[jt.child_link].parent_joint = static_cast<int>(j);
    if (!jt.origin.matrix().allFinite()) throw Error(w + ": non-finite origin");
    if (jt.type != JointType::kFixed) {
      const double n = jt.axis.norm();
      if (!std::isfinite(n) || n < 1e-9) throw Error(w + ": axis must be a non-zero vector");
      jt.axis /= n;
      // A coupled joint may come without limits (its master's apply): infinite ones.
      const bool open =
          !jt.mimic.empty() && std::isinf(jt.lower) && std::isinf(jt.upper) && jt.lower < 0 && jt.upper > 0;
      if (!open && (!std::isfinite(jt.lower) || !std::isfinite(jt.upper) || jt.lower > jt.upper)) {
        std::ostringstream s;
        s << w << ": limits [" << jt.lower << ", " << jt.upper << "] must be finite with lower <= upper";
        throw Error(s.str());
      }
    }
  }
}

// One tree from the root (links[0]), joints parents first: the file's order where it already
// is (so that the dof order is the file's), else the order of a walk from the root.
void OrderJoints(Hand* h, const std::string& where) {
  std::vector<HandLink>& links = h->links;
  std::vector<HandJoint>& joints = h->joints;
  for (size_t i = 1; i < links.size(); ++i) {
    if (links[i].parent_joint < 0) {
      throw Error(where + ": link '" + links[i].name + "' has no parent joint (the root must be the first link, '" +
                  links[0].name + "')");
    }
  }
  if (links[0].parent_joint >= 0) throw Error(where + ": the root link '" + links[0].name + "' has a parent joint");
  std::vector<int> order;
  std::vector<int> frontier = {0};
  std::vector<bool> seen(links.size(), false);
  seen[0] = true;
  while (!frontier.empty()) {
    const int l = frontier.back();
    frontier.pop_back();
    for (size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].parent_link != l) continue;
      if (seen[joints[j].child_link]) throw Error(where + ": joint '" + joints[j].name + "' closes a loop");
      seen[joints[j].child_link] = true;
      order.push_back(static_cast<int>(j));
      frontier.push_back(joints[j].child_link);
    }
  }
  if (order.size() != joints.size())
    throw Error(where + ": the joints do not form one tree from '" + links[0].name + "'");
  bool file_order_ok = true;
  std::vector<bool> placed(links.size(), false);
  placed[0] = true;
  for (const HandJoint& jt : joints) {
    if (!placed[jt.parent_link]) file_order_ok = false;
    placed[jt.child_link] = true;
  }
  if (file_order_ok) return;
  std::vector<HandJoint> sorted;
  for (int j : order) sorted.push_back(joints[j]);
  joints = sorted;
  for (size_t j = 0; j < joints.size(); ++j) links[joints[j].child_link].parent_joint = static_cast<int>(j);
}

// Actuated coordinates: one per movable joint that follows no other (metric/spec.md section 8).
void NumberDofs(Hand* h, const std::string& where) {
  h->dof_joint.clear();
  for (size_t j = 0; j < h->joints.size(); ++j) {
    HandJoint& jt = h->joints[j];
    jt.multiplier = 1.0;
    jt.offset = 0.0;
    jt.dof = -1;
    if (jt.type == JointType::kFixed && !jt.mimic.empty()) {
      throw Error(where + ": joint '" + jt.name + "' is fixed and cannot follow joint '" + jt.mimic + "'");
    }
    if (jt.type != JointType::kFixed && jt.mimic.empty()) {
      jt.dof = static_cast<int>(h->dof_joint.size());
      h->dof_joint.push_back(static_cast<int>(j));
    }
  }
}

// Coupled joints: q_j = m q_a + c, composed along chains of mimics to the actuated joint.
void ComposeCouplings(Hand* h, const std::string& where) {
  std::vector<HandJoint>& joints = h->joints;
  std::map<std::string, int> joint_index;
  for (size_t j = 0; j < joints.size(); ++j) joint_index[joints[j].name] = static_cast<int>(j);
  for (HandJoint& jt : joints) {
    if (jt.mimic.empty()) continue;
    const std::string w = where + ": joint '" + jt.name + "'";
    if (!std::isfinite(jt.mimic_multiplier) || !std::isfinite(jt.mimic_offset))
      throw Error(w + ": non-finite mimic multiplier or offset");
    double m = 1.0, c = 0.0;
    const HandJoint* k = &jt;
    for (size_t steps = 0; !k->mimic.empty(); ++steps) {
      const auto it = joint_index.find(k->mimic);
      if (it == joint_index.end())
        throw Error(where + ": joint '" + k->name + "' follows '" + k->mimic + "', which is not a joint of the hand");
      if (steps > joints.size()) throw Error(w + ": its mimic chain closes a loop");
      c += m * k->mimic_offset;
      m *= k->mimic_multiplier;
      k = &joints[it->second];
      if (k->type == JointType::kFixed)
        throw Error(where + ": joint '" + jt.name + "' follows the fixed joint '" + k->name + "'");
    }
    jt.dof = k->dof;
    jt.multiplier = m;
    jt.offset = c;
    std::ostringstream s;
    s << "joint '" << jt.name << "' is coupled to '" << k->name << "': q = " << m << " q_" << k->name
      << (c < 0 ? " - " : " + ") << std::abs(c) << " (one actuator, spec section 8)";
    AddNote(h, s.str());
  }
}

// The actuated coordinate's limits narrowed so that every joint it drives stays within its own.
void NarrowCoupledLimits(Hand* h, const std::string& where) {
  for (const HandJoint& jt : h->joints) {
    if (jt.mimic.empty() || jt.dof < 0) continue;
    HandJoint& master = h->joints[h->dof_joint[jt.dof]];
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    if (std::abs(jt.multiplier) > 1e-12) {
      lo = (jt.lower - jt.offset) / jt.multiplier;
      hi = (jt.upper - jt.offset) / jt.multiplier;
      if (lo > hi) std::swap(lo, hi);
    } else if (!(jt.offset >= jt.lower && jt.offset <= jt.upper)) {
      throw Error(where + ": joint '" + jt.name + "' is held at " + std::to_string(jt.offset) + ", outside its limits");
    }
    if (lo <= master.lower + 1e-12 && hi >= master.upper - 1e-12) continue;
    const double new_lo = std::max(master.lower, lo), new_hi = std::min(master.upper, hi);
    if (!(new_lo <= new_hi)) {
      std::ostringstream s;
      s << where << ": joint '" << jt.name << "' cannot stay within its limits [" << jt.lower << ", " << jt.upper
        << "] for any value of '" << master.name << "' within [" << master.lower << ", " << master.upper << "]";
      throw Error(s.str());
    }
    std::ostringstream s;
    s << "joint '" << master.name << "' limited to [" << new_lo << ", " << new_hi << "] (was [" << master.lower << ", "
      << master.upper << "]) so that the coupled joint '" << jt.name << "' stays within its limits";
    AddNote(h, s.str());
    master.lower = new_lo;
    master.upper = new_hi;
  }
}

// Each finger's dofs (its chain's) and own dofs (those that move no other finger).
void FingerDofs(Hand* h, const std::string& where) {
  std::vector<int> sharing(h->dof_joint.size(), 0);
  std::set<std::string> finger_names;
  for (const Finger& f : h->fingers) {
    if (f.name.empty()) throw Error(where + ": a finger has no name");
    if (!finger_names.insert(f.name).second) throw Error(where + ": finger '" + f.name + "' is defined twice");
  }
  for (Finger& f : h->fingers) {
    if (f.tip_link < 0 || f.tip_link >= static_cast<int>(h->links.size()))
      throw Error(where + ": finger '" + f.name + "' has no tip link");
    f.dofs = h->ChainDofs(f.tip_link);
    if (f.dofs.empty()) throw Error(where + ": finger '" + f.name + "' has no movable joint");
    for (int d : f.dofs) ++sharing[d];
  }
  for (Finger& f : h->fingers) {
    f.own_dofs.clear();
    for (int d : f.dofs) {
      if (sharing[d] == 1) f.own_dofs.push_back(d);
    }
    if (f.own_dofs.empty()) {
      throw Error(where + ": finger '" + f.name +
                  "' has no joint of its own (every joint on its chain moves another finger too)");
    }
  }
}

// The base pose, the open pose (default: zero, clamped to the limits) and the tip radii.
void CheckPoses(Hand* h, const std::string& where) {
  if (!h->base_pose.matrix().allFinite()) throw Error(where + ": non-finite base pose");
  if (h->open_pose.size() == 0) h->open_pose = h->Clamp(Eigen::VectorXd::Zero(h->num_dofs()));
  if (h->open_pose.size() != h->num_dofs()) {
    throw Error(where + ": open_pose has " + std::to_string(h->open_pose.size()) + " values, the hand has " +
                std::to_string(h->num_dofs()) + " joints");
  }
  for (int i = 0; i < h->num_dofs(); ++i) {
    if (!(h->open_pose[i] >= h->dof(i).lower && h->open_pose[i] <= h->dof(i).upper)) {
      throw Error(where + ": open_pose of joint '" + h->dof(i).name + "' is outside its limits");
    }
  }
  for (const Finger& f : h->fingers) {
    if (!std::isfinite(f.tip_radius) || f.tip_radius < 0.0)
      throw Error(where + ": finger '" + f.name + "': radius must be >= 0");
  }
}

}  // namespace

void Hand::Finalize() {
  const std::string where = "hand '" + name + "'";
  CheckLinks(*this, where);
  ConnectJoints(this, where);
  OrderJoints(this, where);
  NumberDofs(this, where);
  ComposeCouplings(this, where);
  NarrowCoupledLimits(this, where);
  FingerDofs(this, where);
  CheckPoses(this, where);
}

HandState ForwardKinematics(const Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base) {
  if (q.size() != hand.num_dofs()) {
    throw Error("hand '" + hand.name + "': " + std::to_string(q.size()) + " joint values given, the hand has " +
                std::to_string(hand.num_dofs()));
  }
  if (!q.allFinite()) throw Error("hand '" + hand.name + "': joint values are not finite");
  HandState s;
  s.q = q;
  s.link_pose.assign(hand.links.size(), base);
  s.joint_origin.resize(hand.joints.size());
  s.joint_axis.resize(hand.joints.size());
  for (size_t j = 0; j < hand.joints.size(); ++j) {
    const HandJoint& jt = hand.joints[j];
    const Eigen::Isometry3d frame = s.link_pose[jt.parent_link] * jt.origin;
    s.joint_origin[j] = frame.translation();
    s.joint_axis[j] = frame.linear() * jt.axis;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const double v = jt.dof >= 0 ? jt.multiplier * q[jt.dof] + jt.offset : 0.0;
    if (jt.type == JointType::kRevolute) motion.linear() = Eigen::AngleAxisd(v, jt.axis).toRotationMatrix();
    if (jt.type == JointType::kPrismatic) motion.translation() = v * jt.axis;
    s.link_pose[jt.child_link] = frame * motion;
  }
  return s;
}

MatrixXd PointJacobian(const Hand& hand, const HandState& state, int link, const Eigen::Vector3d& point_world) {
  MatrixXd J = MatrixXd::Zero(3, hand.num_dofs());
  for (int j = hand.links.at(link).parent_joint; j >= 0; j = hand.links[hand.joints[j].parent_link].parent_joint) {
    const HandJoint& jt = hand.joints[j];
    // A coupled joint adds its motion, scaled, to its actuator's column: J M (metric/spec.md section 8).
    if (jt.type == JointType::kRevolute)
      J.col(jt.dof) += jt.multiplier * state.joint_axis[j].cross(point_world - state.joint_origin[j]);
    if (jt.type == JointType::kPrismatic) J.col(jt.dof) += jt.multiplier * state.joint_axis[j];
  }
  return J;
}

MatrixXd AngularJacobian(const Hand& hand, const HandState& state, int link) {
  MatrixXd J = MatrixXd::Zero(3, hand.num_dofs());
  for (int j = hand.links.at(link).parent_joint; j >= 0; j = hand.links[hand.joints[j].parent_link].parent_joint) {
    const HandJoint& jt = hand.joints[j];
    if (jt.type == JointType::kRevolute) J.col(jt.dof) += jt.multiplier * state.joint_axis[j];
  }
  return J;
}

double PotentialEnergy(const Hand& hand, const HandState& state) {
  double e = 0.0;
  for (size_t l = 0; l < hand.links.size(); ++l) {
    e += hand.links[l].mass * kGravity * (state.link_pose[l] * hand.links[l].com).z();
  }
  return e;
}

Eigen::VectorXd GravityTorque(const Hand& hand, const HandState& state) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(hand.num_dofs());
  for (size_t l = 0; l < hand.links.size(); ++l) {
    const double m = hand.links[l].mass;
    if (m == 0.0) continue;
    const Eigen::Vector3d c = state.link_pose[l] * hand.links[l].com;
    // dV/dq = sum m g dz_com/dq: the z row of the com Jacobian.
    g += m * kGravity * PointJacobian(hand, state, static_cast<int>(l), c).row(2).transpose();
  }
  return g;
}

namespace {

struct IkEval {
  VectorXd e;  // weighted residual
  MatrixXd J;  // its Jacobian
  double position_error = 0.0, angle_error = 0.0, floor_error = 0.0;
  int worst = -1;
  double worst_value = -1.0;
};

IkEval Evaluate(const Hand& hand, const Eigen::Isometry3d& base, const std::vector<IkTarget>& targets,
                const VectorXd& q, const IkOptions& o, bool with_jacobian) {
  const HandState s = ForwardKinematics(hand, q, base);
  int rows = 0;
  for (const IkTarget& t : targets) rows += 3 + (t.tangent ? 1 : 0) + (t.align ? 3 : 0);
  std::vector<std::pair<int, double>> below;  // floor points under the floor, by how much
  for (size_t k = 0; k < o.floor.size(); ++k) {
    const IkFloorPoint& f = o.floor[k];
    const double gap = (s.link_pose[f.link] * f.point).z() - f.radius - o.floor_height;
    if (gap < 0.0) below.emplace_back(static_cast<int>(k), -gap);
  }
  rows += static_cast<int>(below.size());
  IkEval ev;
  ev.e.resize(rows);
  if (with_jacobian) ev.J.resize(rows, hand.num_dofs());
  int r = 0;
  for (size_t k = 0; k < targets.size(); ++k) {
    const IkTarget& t = targets[k];
    const Eigen::Isometry3d& T = s.link_pose[t.link];
    const Eigen::Vector3d p = T * t.point;
    const Eigen::Vector3d goal = t.target - t.offset * t.object_normal;
    ev.e.segment<3>(r) = goal - p;
    const double pe = (goal - p).norm();
    ev.position_error = std::max(ev.position_error, pe);
    double score = pe;
    if (with_jacobian) ev.J.middleRows(r, 3) = PointJacobian(hand, s, t.link, p);
    r += 3;
    MatrixXd Jw;
    if (with_jacobian && (t.tangent || t.align)) Jw = AngularJacobian(hand, s, t.link);
    if (t.tangent) {
      const Eigen::Vector3d u = T.linear() * t.tangent_axis.normalized();
      const double f = u.dot(t.object_normal);
      ev.e[r] = -o.angle_weight * f;
      if (with_jacobian) ev.J.row(r) = o.angle_weight * u.cross(t.object_normal).transpose() * Jw;
      const double ae = std::asin(std::min(1.0, std::abs(f)));
      ev.angle_error = std::max(ev.angle_error, ae);
      score = std::max(score, o.angle_weight * ae);
      r += 1;
    }
    if (t.align) {
      const Eigen::Vector3d a = T.linear() * t.surface_normal.normalized();
      const Eigen::Vector3d er = a.cross(t.object_normal);
      const double ae = std::atan2(er.norm(), a.dot(t.object_normal));
      // Rotate a towards n about a x n (by the full angle when they are far apart).
      const Eigen::Vector3d step = er.norm() > 1e-12 ? Eigen::Vector3d(er.normalized() * ae) : Eigen::Vector3d::Zero();
      ev.e.segment<3>(r) = o.angle_weight * step;
      if (with_jacobian) {
        ev.J.middleRows(r, 3) = o.angle_weight * (Eigen::Matrix3d::Identity() - a * a.transpose()) * Jw;
      }
      ev.angle_error = std::max(ev.angle_error, ae);
      score = std::max(score, o.angle_weight * ae);
      r += 3;
    }
    if (score > ev.worst_value) {
      ev.worst_value = score;
      ev.worst = static_cast<int>(k);
    }
  }
  for (const auto& [k, depth] : below) {
    const IkFloorPoint& f = o.floor[k];
    ev.e[r] = depth;
    if (with_jacobian) ev.J.row(r) = PointJacobian(hand, s, f.link, s.link_pose[f.link] * f.point).row(2);
    ev.floor_error = std::max(ev.floor_error, depth);
    ++r;
  }
  return ev;
}

}  // namespace

IkResult SolveIk(const Hand& hand, const Eigen::Isometry3d& base, const std::vector<IkTarget>& targets,
                 const VectorXd& q0, const IkOptions& options) {
  if (q0.size() != hand.num_dofs()) {
    throw Error("IK: " + std::to_string(q0.size()) + " start values for hand '" + hand.name + "' with " +
                std::to_string(hand.num_dofs()) + " joints");
  }
  for (size_t k = 0; k < targets.size(); ++k) {
    const IkTarget& t = targets[k];
    if (t.link < 0 || t.link >= static_cast<int>(hand.links.size())) {
      throw Error("IK target " + std::to_string(k) + ": link index " + std::to_string(t.link) +
                  " is not a link of hand '" + hand.name + "'");
    }
    if (!t.target.allFinite() || !t.point.allFinite() || !t.object_normal.allFinite() || !std::isfinite(t.offset)) {
      throw Error("IK target " + std::to_string(k) + " (link '" + hand.links[t.link].name + "'): non-finite value");
    }
    if ((t.tangent || t.align || t.offset != 0.0) && std::abs(t.object_normal.norm() - 1.0) > 1e-6) {
      throw Error("IK target " + std::to_string(k) + " (link '" + hand.links[t.link].name +
                  "'): the object normal must be a unit vector");
    }
  }
  if (!options.locked.empty() && static_cast<int>(options.locked.size()) != hand.num_dofs()) {
    throw Error("IK: " + std::to_string(options.locked.size()) + " locked flags for hand '" + hand.name + "' with " +
                std::to_string(hand.num_dofs()) + " joints");
  }
  const VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  const int M = hand.num_dofs();
  IkResult res;
  res.q = hand.Clamp(q0);
  IkEval ev = Evaluate(hand, base, targets, res.q, options, true);
  double cost = ev.e.squaredNorm();
  double lambda = options.initial_damping;
  auto done = [&](const IkEval& x) {
    return x.position_error <= options.position_tolerance && x.angle_error <= options.angle_tolerance &&
           x.floor_error <= options.position_tolerance;
  };
  int it = 0;
  for (; it < options.max_iterations && !done(ev); ++it) {
    // Active set: joints at a limit whose step points outward are frozen for this step.
    std::vector<bool> frozen = options.locked.empty() ? std::vector<bool>(M, false) : options.locked;
    VectorXd dq;
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      for (int pass = 0; pass < 3; ++pass) {
        MatrixXd J = ev.J;
        for (int i = 0; i < M; ++i) {
          if (frozen[i]) J.col(i).setZero();
        }
        MatrixXd H = J.transpose() * J;
        H.diagonal().array() += lambda;
        dq = H.ldlt().solve(J.transpose() * ev.e);
        bool changed = false;
        for (int i = 0; i < M; ++i) {
          if (frozen[i]) continue;
          if ((res.q[i] >= hi[i] - 1e-12 && dq[i] > 0.0) || (res.q[i] <= lo[i] + 1e-12 && dq[i] < 0.0)) {
            frozen[i] = true;
            changed = true;
          }
        }
        if (!changed) break;
      }
      const VectorXd q_new = (res.q + dq).cwiseMax(lo).cwiseMin(hi);
      IkEval next = Evaluate(hand, base, targets, q_new, options, true);
      const double c = next.e.squaredNorm();
      if (c < cost) {
        res.q = q_new;
        ev = std::move(next);
        cost = c;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
      } else {
        lambda *= 5.0;
      }
    }
    if (!improved) break;  // stalled: a local minimum, or blocked by the limits
  }
  res.iterations = it;
  res.position_error = ev.position_error;
  res.angle_error = ev.angle_error;
  res.worst_target = ev.worst;
  res.reached = done(ev);
  if (!res.reached && ev.worst >= 0) {
    const IkTarget& t = targets[ev.worst];
    std::ostringstream s;
    s << "target " << ev.worst << " (link '" << hand.links[t.link].name << "') out of reach: " << ev.position_error
      << " m from the target";
    if (t.tangent || t.align) s << ", " << ev.angle_error << " rad off the normal";
    std::string at_limit;
    for (int i : hand.ChainDofs(t.link)) {
      if (res.q[i] <= lo[i] + 1e-9 || res.q[i] >= hi[i] - 1e-9)
        at_limit += (at_limit.empty() ? "" : ", ") + hand.dof(i).name;
    }
    if (!at_limit.empty()) s << " (at a joint limit: " << at_limit << ")";
    if (ev.floor_error > options.position_tolerance) s << "; a link " << ev.floor_error << " m below the floor";
    res.reason = s.str();
  }
  return res;
}

}  // namespace tvmmp::geometry
