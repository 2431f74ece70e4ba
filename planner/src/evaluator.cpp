#include "evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tvmmp/error.h"
#include "tvmmp/geometry/grasp_builder.h"

namespace tvmmp::planner {

using geometry::HandState;

Evaluator::Evaluator(const GraspProblem& p)
    : p_(p),
      scene_(p.hand, p.object, p.table_height, p.options.contact.band, p.options.contact.link_clearance),
      touching_(p.hand.fingers.size(), true) {
  scene_.SetObject(p.start);
}

// IK putting every finger's touching part on its contact (world), from q0.
geometry::IkResult Evaluator::Touch(const Eigen::Isometry3d& base, const std::vector<Eigen::Vector3d>& points,
                                    const std::vector<Eigen::Vector3d>& inward, const std::vector<int>& parts,
                                    const Eigen::VectorXd& q0, double tolerance) const {
  std::vector<geometry::IkTarget> targets;
  for (size_t f = 0; f < p_.hand.fingers.size(); ++f) {
    const TipPart& part = p_.tips[f].parts[f < parts.size() ? parts[f] : 0];
    geometry::IkTarget t;
    t.link = p_.hand.fingers[f].tip_link;
    t.point = part.centre;
    t.target = points[f];
    t.object_normal = inward[f];
    t.offset = part.radius;
    targets.push_back(t);
  }
  geometry::IkOptions o = IkOpts();
  if (tolerance > 0) o.position_tolerance = tolerance;
  return geometry::SolveIk(p_.hand, base, targets, q0, o);
}

// IK of one part of a fingertip onto a contact (world), from q0.
geometry::IkResult Evaluator::TouchOne(const Eigen::Isometry3d& base, int f, const Eigen::Vector3d& point,
                                       const Eigen::Vector3d& inward, const Eigen::VectorXd& q0, int part) const {
  const TipPart& tp = p_.tips[f].parts[part];
  geometry::IkTarget t;
  t.link = p_.hand.fingers[f].tip_link;
  t.point = tp.centre;
  t.target = point;
  t.object_normal = inward;
  t.offset = tp.radius;
  geometry::IkOptions o = IkOpts();
  o.locked = p_.locked[f];  // the finger's own joints move; shared ones (a wrist) stay
  return geometry::SolveIk(p_.hand, base, {t}, q0, o);
}

PartContact Evaluator::Nearest(int f, const HandState& s, std::vector<int>* active, double margin) {
  // Looked for inside as well as outside (overlaps = true) without FCL's overlap query of the
  // tip link first: the answer is the same (no part is inside a tip that does not overlap),
  // and the query cost more than the inside search it would have saved.
  return NearestPart(p_.tips[f], *p_.object.surface, p_.start.inverse() * s.link_pose[p_.hand.fingers[f].tip_link],
                     true, active, margin);
}

// Finger f's own joints moved from q0 until the part of its tip nearest the object touches it
// at the start pose: Gauss-Newton on the residuals "gap between a part and the surface" (each
// gradient is its contact normal through the part's Jacobian), within the joint limits. The
// parts that were nearest in the last iterations are kept together in the step: a pad lying
// flat on a face has two nearly equally deep parts, and pushing out one alone pushes in the
// other.
bool Evaluator::CloseOnto(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q0, Eigen::VectorXd* q_out,
                          int* part) {
  const geometry::Finger& fi = p_.hand.fingers[f];
  const TipModel& tip_model = p_.tips[f];
  const Eigen::Isometry3d to_object = p_.start.inverse();
  const int m = static_cast<int>(fi.own_dofs.size());
  Eigen::VectorXd q = q0;
  // The clusters of the tip near the surface, chosen with a margin of 2 mm and twice the
  // nearest part's distance then, and looked at again while the tip has moved less than half
  // that margin.
  double margin = 0.0;  // [m]
  // Done when the nearest part is within [-kInside, kOutside] of the surface [m].
  constexpr double kInside = 2e-5, kOutside = 1e-6;
  constexpr size_t kRecent = 4;
  std::vector<int> active, recent;
  Eigen::Vector3d at_scan = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (int it = 0; it < 40; ++it) {
    const HandState s = geometry::ForwardKinematics(p_.hand, q, base);
    const Eigen::Vector3d tip = s.link_pose[fi.tip_link] * fi.tip_point;
    if ((tip - at_scan).norm() > 0.5 * margin) {
      active.clear();
      at_scan = tip;
      // The sphere's distance stands in for the nearest part's (which this scan finds).
      margin = 2e-3 + 2.0 * std::abs(p_.object.surface->Touch(to_object * tip, fi.tip_radius).distance);
    }
    const PartContact pc = Nearest(f, s, &active, margin);
    if (pc.contact.distance >= -kInside && pc.contact.distance <= kOutside) {
      *q_out = q;
      if (part) *part = pc.part;
      return true;
    }
    if (std::find(recent.begin(), recent.end(), pc.part) == recent.end()) recent.push_back(pc.part);
    if (recent.size() > kRecent) recent.erase(recent.begin());
    // One row per recent part: its gap and the gap's gradient over the finger's own joints.
    Eigen::MatrixXd A(static_cast<int>(recent.size()), m);
    Eigen::VectorXd b(static_cast<int>(recent.size()));
    for (size_t r = 0; r < recent.size(); ++r) {
      const TipPart& tp = tip_model.parts[recent[r]];
      const Eigen::Vector3d centre = s.link_pose[fi.tip_link] * tp.centre;
      const geometry::SphereContact sc =
          recent[r] == pc.part ? pc.contact : p_.object.surface->Touch(to_object * centre, tp.radius);
      const Eigen::Vector3d n = p_.start.linear() * sc.normal;  // d(gap)/d(centre), world
      const auto J = geometry::PointJacobian(p_.hand, s, fi.tip_link, centre);
      for (int k = 0; k < m; ++k) A(static_cast<int>(r), k) = n.dot(J.col(fi.own_dofs[k]));
      b[static_cast<int>(r)] = -sc.distance;
    }
    // Joints at a limit that the step would push past are left out of it (an active set, as
    // the IK does): the others then carry the whole step, instead of creeping.
    Eigen::VectorXd step;
    for (int pass = 0; pass <= m; ++pass) {
      if (A.squaredNorm() < 1e-12) return false;  // the finger cannot move towards the surface
      const Eigen::MatrixXd G = A * A.transpose() + 1e-10 * Eigen::MatrixXd::Identity(A.rows(), A.rows());
      step = A.transpose() * G.ldlt().solve(b);
      bool changed = false;
      for (int k = 0; k < m; ++k) {
        const geometry::HandJoint& dof = p_.hand.dof(fi.own_dofs[k]);
        const double v = q[fi.own_dofs[k]];
        if (A.col(k).squaredNorm() > 0.0 &&
            ((v >= dof.upper - 1e-12 && step[k] > 0.0) || (v <= dof.lower + 1e-12 && step[k] < 0.0))) {
          A.col(k).setZero();
          changed = true;
        }
      }
      if (!changed) break;
    }
    if (step.norm() > 0.2) step *= 0.2 / step.norm();
    bool moved = false;
    for (int k = 0; k < m; ++k) {
      const int d = fi.own_dofs[k];
      const double v = std::clamp(q[d] + step[k], p_.hand.dof(d).lower, p_.hand.dof(d).upper);
      moved = moved || std::abs(v - q[d]) > 1e-12;
      q[d] = v;
    }
    if (!moved) return false;  // held by the limits
  }
  return false;
}

geometry::IkOptions Evaluator::IkOpts() const {
  geometry::IkOptions o;
  o.position_tolerance = 2e-6;
  o.max_iterations = 100;
  o.floor = p_.floor;
  o.floor_height = p_.table_height;
  return o;
}

// The metric's system for the hand at (q, base) touching the object (pose T) at its contacts.
GraspSystem Evaluator::System(const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::Isometry3d& T,
                              const std::vector<LocalContact>& contacts, bool with_table) const {
  geometry::GraspSpec g;
  g.q = q;
  g.base = base;
  g.object_pose = T;
  for (size_t f = 0; f < contacts.size(); ++f) {
    geometry::ContactSpec c;
    c.name = p_.hand.fingers[f].name;
    c.link = p_.hand.links[p_.hand.fingers[f].tip_link].name;
    c.position = T * contacts[f].point;
    c.normal = -(T.linear() * contacts[f].outward);
    c.state = p_.task.StateOf(c.name);
    c.mu = p_.mu;
    g.contacts.push_back(c);
  }
  if (with_table && p_.task.table_contact) {
    for (size_t k = 0; k < p_.table_points.size(); ++k) {
      g.contacts.push_back(geometry::EnvironmentContact("table_" + std::to_string(k), p_.table_points[k]));
    }
  }
  g.refs = p_.task.Refs(p_.mass, T.linear() * p_.object.properties.center_of_mass);
  g.rvds = p_.task.rvds;
  g.friction_cone_sides = p_.task.friction_cone_sides;
  g.intended_twist = p_.task.IntendedTwist();
  return geometry::BuildGraspSystem(p_.hand, g);
}

Verdict Evaluator::Score(const GraspSystem& s, double* tvmmp) {
  measure_.Evaluate(s, {}, &result_);
  if (result_.status == LpStatus::kOptimal) {
    *tvmmp = result_.tvmmp;
    return std::nullopt;
  }
  return result_.status == LpStatus::kInfeasible  ? Rejection::kCannotHold
         : result_.status == LpStatus::kUnbounded ? Rejection::kUnbounded
                                                  : Rejection::kLpFailed;
}

// The physical contact of finger f's tip sphere at hand state `s` with the object at the start
// pose (metric/spec.md section 9): the closest surface point to the tip's centre, the normal from it to
// the centre. Empty reason when it is usable: not within the sharp-edge margin.
Verdict Evaluator::Physical(int f, const HandState& s, LocalContact* out) const {
  const TipPart& part = p_.tips[f].parts[out->part];
  const Eigen::Vector3d centre = p_.start.inverse() * (s.link_pose[p_.hand.fingers[f].tip_link] * part.centre);
  const geometry::SphereContact sc = p_.object.surface->Touch(centre, part.radius);
  out->point = sc.point;
  out->outward = sc.normal;
  const double margin = p_.options.contact.sharp_edge_margin;
  if (margin > 0 && std::isfinite(p_.object.surface->SharpEdgeDistance(sc.point, margin)))
    return Rejection::kNearSharpEdge;
  return std::nullopt;
}

// Lowest clearance of the hand's floor points above the table [m] (negative: below it).
double Evaluator::FloorClearance(const HandState& s) const {
  double m = std::numeric_limits<double>::infinity();
  for (const geometry::IkFloorPoint& fp : p_.floor)
    m = std::min(m, (s.link_pose[fp.link] * fp.point).z() - fp.radius - p_.table_height);
  return m;
}

void Evaluator::WaypointAt(const Candidate& c, const std::vector<LocalContact>& contacts, int j, Waypoint* w) const {
  const int steps = p_.task.steps;
  w->s = steps == 0 ? 0.0 : static_cast<double>(j) / steps;
  w->object = p_.task.PoseAt(p_.start, w->s);
  w->base = p_.free_hand ? Eigen::Isometry3d(w->object * p_.start.inverse() * c.base) : c.base;
  w->points.resize(contacts.size());
  w->inward.resize(contacts.size());
  w->parts.resize(contacts.size());
  for (size_t f = 0; f < contacts.size(); ++f) {
    w->parts[f] = contacts[f].part;
    w->points[f] = w->object * contacts[f].point;
    w->inward[f] = -(w->object.linear() * contacts[f].outward);
  }
}

// TVMMP along the trajectory: the contacts move with the object, a fixed hand's fingers follow
// by IK, a free hand's wrist moves with the object. Empty reason when every waypoint is valid.
Verdict Evaluator::Profile(const Candidate& c, std::vector<ProfilePoint>* profile, std::string* detail) {
  profile->clear();
  Eigen::VectorXd q = c.q;
  Waypoint w;
  // A free hand carried with the object by a translation that does not go towards the table:
  // every waypoint after the first is the first one moved rigidly (hand and object together,
  // no nearer the table), with the same checks, the same grasp system and the same TVMMP.
  const bool rigid = p_.free_hand && p_.task.rotation_z == 0.0 && p_.task.translation.z() >= 0.0;
  for (int k = 0; k <= p_.task.steps; ++k) {
    WaypointAt(c, c.contacts, k, &w);
    if (rigid && k >= 2) {
      ProfilePoint moved = profile->back();
      moved.s = w.s;
      moved.base = w.base;
      moved.object_pose = w.object;
      profile->push_back(moved);
      continue;
    }
    auto where = [&w] { return "at s = " + std::to_string(w.s) + ": "; };
    if (k > 0) {
      const geometry::IkResult ik = Touch(w.base, w.points, w.inward, w.parts, q);
      if (!ik.reached) {
        if (detail) *detail = where() + ik.reason;
        return Rejection::kTrajectoryUnreachable;
      }
      q = ik.q;
      scene_.SetObject(w.object);
      scene_.SetHand(geometry::ForwardKinematics(p_.hand, q, w.base));
      std::string what;
      const Verdict why = scene_.Check(touching_, &what);
      scene_.SetObject(p_.start);
      if (why) {
        if (detail) *detail = where() + what;
        return AlongTrajectory(*why);
      }
    }
    double t = 0.0;
    const Verdict why = Score(System(q, w.base, w.object, c.contacts, k == 0), &t);
    if (why) {
      if (detail) *detail = where() + "TVMMP " + ToString(*why);
      return AlongTrajectory(*why);
    }
    profile->push_back({w.s, t, q, w.base, w.object, {}});
  }
  return std::nullopt;
}

// Finger f's contact moved by (a, b) in its tangent plane: the tip sphere's centre moved so,
// and the physical contact of the sphere there (object frame).
LocalContact Evaluator::Moved(int f, const LocalContact& c, double a, double b) const {
  const Eigen::Vector3d n = c.outward;
  const Eigen::Vector3d e = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (e - e.dot(n) * n).normalized(), t2 = n.cross(t1);
  const double r = p_.tips[f].parts[c.part].radius;
  const geometry::SphereContact sc = p_.object.surface->Touch(c.point + r * n + a * t1 + b * t2, r);
  return {sc.point, sc.normal, c.part};
}

// The systems at waypoints ks with the hand closed on `contacts`, every waypoint's IK from the
// previous one's joints (Profile()'s chain; waypoint 0 too, since the contacts moved).
bool Evaluator::SystemsAt(const Candidate& c, const std::vector<LocalContact>& contacts, const std::vector<int>& ks,
                          double tolerance, std::vector<GraspSystem>* out) const {
  out->clear();
  Eigen::VectorXd q = c.q;
  Waypoint w;
  size_t next = 0;
  for (int j = 0; next < ks.size(); ++j) {
    WaypointAt(c, contacts, j, &w);
    const geometry::IkResult ik = Touch(w.base, w.points, w.inward, w.parts, q, tolerance);
    if (!ik.reached) return false;
    q = ik.q;
    for (; next < ks.size() && ks[next] == j; ++next) out->push_back(System(q, w.base, w.object, contacts, j == 0));
  }
  return true;
}

bool Evaluator::Gradients(const Candidate& c, const std::vector<ProfilePoint>& profile, double band,
                          std::vector<Eigen::VectorXd>* pieces) {
  if (profile.empty()) throw Error("TVMMP gradient: the grasp has no profile");
  size_t lowest = 0;
  for (size_t k = 1; k < profile.size(); ++k) {
    if (profile[k].tvmmp < profile[lowest].tvmmp) lowest = k;
  }
  const double cut = profile[lowest].tvmmp * (1.0 + band);
  // The pieces: (waypoint, sensitivity of an optimal pair within the band), the binding pair of
  // the lowest waypoint first.
  std::vector<int> waypoints;  // ascending, distinct
  std::vector<std::pair<int, MeasureSensitivity>> at;
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t w = 0; w < profile.size(); ++w) {
      if ((pass == 0) != (w == lowest) || profile[w].tvmmp > cut) continue;
      const ProfilePoint& pt = profile[w];
      const GraspSystem central = System(pt.q, pt.base, pt.object_pose, c.contacts, w == 0);
      measure_.Evaluate(central, {}, &result_);
      if (result_.status != LpStatus::kOptimal) {
        throw Error("TVMMP gradient: waypoint " + std::to_string(w) + " is not optimal: " + result_.reason);
      }
      const int binding = result_.binding_refs * 100000 + result_.binding_rvds;
      at.emplace_back(static_cast<int>(w), measure_.Sensitivity(central, {}, result_));
      const std::vector<PairResult> pairs = result_.pairs;
      for (const PairResult& pr : pairs) {
        if (pr.status != LpStatus::kOptimal || pr.alpha > cut || pr.refs * 100000 + pr.rvds == binding) continue;
        at.emplace_back(static_cast<int>(w), measure_.Sensitivity(central, {}, pr.refs, pr.rvds));
      }
      waypoints.push_back(static_cast<int>(w));
    }
  }
  std::sort(waypoints.begin(), waypoints.end());
  // Central differences of the Lagrangians over the data: h well inside a mesh face or an edge's
  // rounding, the IK 1e6 times tighter than h so its residual is below the differences' noise.
  constexpr double kStep = 1e-5, kTolerance = 1e-11;
  const int F = static_cast<int>(c.contacts.size());
  pieces->assign(at.size(), Eigen::VectorXd::Zero(2 * F));
  std::vector<GraspSystem> systems;
  for (int i = 0; i < 2 * F; ++i) {
    for (int k = 0; k < 2; ++k) {
      const double h = k == 0 ? kStep : -kStep;
      std::vector<LocalContact> contacts = c.contacts;
      contacts[i / 2] = Moved(i / 2, c.contacts[i / 2], i % 2 == 0 ? h : 0.0, i % 2 == 1 ? h : 0.0);
      if (!SystemsAt(c, contacts, waypoints, kTolerance, &systems)) return false;
      for (size_t n = 0; n < at.size(); ++n) {
        const size_t slot = std::lower_bound(waypoints.begin(), waypoints.end(), at[n].first) - waypoints.begin();
        (*pieces)[n][i] += measure_.Lagrangian(systems[slot], at[n].second) * (h > 0 ? 1.0 : -1.0) / (2 * kStep);
      }
    }
  }
  return true;
}

}  // namespace tvmmp::planner
