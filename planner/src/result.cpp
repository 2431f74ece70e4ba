#include "result.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "tvmmp/metric/friction_margin.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/planner/servo.h"

namespace tvmmp::planner {

void FillGrasp(Evaluator& w, const Followed& g, PlanResult* r) {
  const GraspProblem& p = w.problem();
  const Candidate& grasp = g.grasp;
  const std::vector<ProfilePoint>& profile = g.profile;
  const geometry::Hand& hand = p.hand;
  r->status = PlanStatus::kOk;
  r->reason.clear();
  r->q = grasp.q;
  r->base = grasp.base;
  r->profile = profile;
  r->min_tvmmp = MinOf(profile);
  r->system = w.System(grasp.q, grasp.base, p.start, grasp.contacts, true);
  MeasureWorkspace ws;
  r->tvmmp = ws.Evaluate(r->system).tvmmp;
  r->required_friction = RequiredFrictionAlong(w, grasp, profile, &ws);
  r->ranked_by = SortKey(r->min_tvmmp) > 0 ? "min_tvmmp" : "required_friction";
  r->contacts.clear();
  const geometry::HandState s = geometry::ForwardKinematics(hand, grasp.q, grasp.base);
  for (const Contact& c : r->system.contacts) {
    PlannedContact pc;
    pc.finger = c.environment ? "" : c.name;
    if (!c.environment) {
      const int f = hand.FindFinger(c.name);
      pc.link = hand.links[hand.fingers[f].tip_link].name;
      pc.link_point = s.link_pose[hand.fingers[f].tip_link].inverse() * Eigen::Vector3d(c.position.head<3>());
      pc.on_tip_sphere = grasp.contacts[f].part == 0;
    }
    pc.position = c.position;
    pc.normal = c.normal;
    pc.state = c.state;
    pc.environment = c.environment;
    r->contacts.push_back(pc);
  }
  SetSqueeze(p, grasp, r);
}

void SetSqueeze(const GraspProblem& p, const Candidate& grasp, PlanResult* r) {
  const geometry::Hand& hand = p.hand;
  // The fingertips that press (not D-points), where they touch at pose T.
  auto at = [&](const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::Isometry3d& T,
                std::vector<int>* fingers) {
    std::vector<int> links;
    std::vector<Eigen::Vector3d> points, normals;
    std::vector<double> mu;
    fingers->clear();
    for (size_t f = 0; f < hand.fingers.size() && f < grasp.contacts.size(); ++f) {
      const ContactState state = p.task.StateOf(hand.fingers[f].name);
      if (state == ContactState::kD) continue;
      fingers->push_back(static_cast<int>(f));
      links.push_back(hand.fingers[f].tip_link);
      points.push_back(T * grasp.contacts[f].point);
      normals.push_back(-(T.linear() * grasp.contacts[f].outward));
      mu.push_back(state == ContactState::kN ? 0.0 : p.mu_true);
    }
    const std::vector<HoldingContact> c = FingerContacts(hand, q, base, links, points, normals, mu);
    return Squeeze(hand, q, base, c, T.translation(), T * p.object.properties.center_of_mass, p.mass, p.task.weight);
  };
  r->servo_stiffness = hand.ServoStiffnesses();
  std::vector<int> fingers;
  const SqueezeTarget start = at(r->q, r->base, r->object_pose, &fingers);
  r->squeeze = start.q;
  r->servo_scales = start.scales;
  for (size_t k = 0; k < fingers.size(); ++k) {
    for (PlannedContact& pc : r->contacts) {
      if (!pc.environment && pc.finger == hand.fingers[fingers[k]].name) pc.holding_force = start.holding.forces[k];
    }
  }
  for (const std::string& n : start.notes) r->notes.push_back("squeeze: " + n);
  for (size_t k = 0; k < r->profile.size(); ++k) {
    ProfilePoint& w = r->profile[k];
    const SqueezeTarget t = k == 0 && w.q == r->q ? start : at(w.q, w.base, w.object_pose, &fingers);
    w.squeeze = t.q;
    if (k > 0 && !t.holding.ok && start.holding.ok) {
      r->notes.push_back("squeeze: at waypoint " + std::to_string(k) + ", " + t.notes.front());
    }
  }
}

double RequiredFrictionAlong(const Evaluator& w, const Candidate& grasp, const std::vector<ProfilePoint>& profile,
                             MeasureWorkspace* ws) {
  const GraspProblem& p = w.problem();
  double most = 0.0;
  for (size_t k = 0; k < profile.size(); ++k) {
    const ProfilePoint& wp = profile[k];
    const double need = RequiredFriction(w.System(wp.q, wp.base, wp.object_pose, grasp.contacts, k == 0),
                                         100.0 * p.mu_true, 1e-4 * p.mu_true, ws);
    if (std::isnan(need)) return need;
    most = std::max(most, need);
  }
  return most;
}

PlanResult StartResult(const GraspProblem& p) {
  PlanResult r;
  r.seed = p.options.seed;
  r.object_mass = p.mass;
  r.friction = p.mu_true;
  r.friction_safety = p.safety;
  r.table_height = p.table_height;
  r.object_pose = p.start;
  r.notes = p.hand.notes;
  r.notes.insert(r.notes.end(), p.object.notes.begin(), p.object.notes.end());
  return r;
}

namespace {
std::string Seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g s", t);
  return buf;
}
}  // namespace

// Why the first kLooked candidates that touched with every fingertip cannot hold: the least
// friction any of them would need at the start pose (RequiredFriction, up to 100 x the object's
// mu), or that none holds at any friction (the operating ranges are the limit). Empty when no
// candidate was rejected as kCannotHold.
std::string WhyNoneHolds(const GraspProblem& p, const std::vector<Candidate>& sampled) {
  constexpr int kLooked = 16;
  Evaluator ev(p);
  MeasureWorkspace ws;
  int looked = 0;
  double least = std::numeric_limits<double>::quiet_NaN();
  for (const Candidate& c : sampled) {
    if (c.reject != Rejection::kCannotHold) continue;
    const double need =
        RequiredFriction(ev.System(c.q, c.base, p.start, c.contacts, true), 100.0 * p.mu_true, 1e-3 * p.mu_true, &ws);
    if (!std::isnan(need) && !(need >= least)) least = need;
    if (++looked == kLooked) break;
  }
  if (looked == 0) return "";
  char buf[320];
  if (std::isnan(least)) {
    std::snprintf(buf, sizeof(buf),
                  "; the first %d that touch with every fingertip cannot hold the object's %g kg at any friction up to "
                  "100 x mu %g: "
                  "the joints' operating ranges are the limit",
                  looked, p.mass, p.mu_true);
  } else {
    std::snprintf(buf, sizeof(buf),
                  "; of the first %d that touch with every fingertip, the best would need friction %.3g to hold the "
                  "object's %g kg "
                  "(planned with mu %g / safety %g = %.3g)",
                  looked, least, p.mass, p.mu_true, p.safety, p.mu);
  }
  return buf;
}

void NoGrasp(const GraspProblem& p, int valid, const SelectionFailure& s, PlanResult* r,
             const std::vector<Candidate>* sampled) {
  r->status = PlanStatus::kNoGrasp;
  if (r->sampled == 0) {
    r->reason = "no candidate was sampled within the time limit";
  } else if (valid == 0) {
    Rejection top = Rejection::kNoReachableSurface;
    int most = 0;
    for (const auto& kv : r->rejected) {
      if (kv.second > most) {
        most = kv.second;
        top = kv.first;
      }
    }
    r->reason = "none of " + std::to_string(r->sampled) + " candidates was valid (most rejected: " + ToString(top) +
                ", " + std::to_string(most) + ")" + (sampled ? WhyNoneHolds(p, *sampled) : std::string());
    auto count = [&](Rejection k) { return r->rejected.count(k) ? r->rejected.at(k) : 0; };
    if (count(Rejection::kNoReachableSurface) + count(Rejection::kIkUnreachable) == r->sampled) {
      r->status = PlanStatus::kUnreachable;
      r->reason = "hand '" + p.hand.name + "' cannot reach object '" + p.object.name + "' placed by task '" +
                  p.task.name + "'" + (p.task.source.empty() ? std::string() : " (" + p.task.source + ")") +
                  ": none of " + std::to_string(r->sampled) + " candidates could touch it with every fingertip";
    }
  } else if (s.followed == 0 && s.out_of_time) {
    r->reason = "the time limit (" + Seconds(p.options.time_limit) +
                ") was reached while following the valid grasps along the trajectory: " + std::to_string(s.profiled) +
                " of " + std::to_string(valid) + " followed, none stays valid" +
                (s.best_why.empty() ? "" : " (the best: " + s.best_why + ")") + "; give --time-limit more";
  } else if (s.followed == 0) {
    r->reason = "none of the " + std::to_string(s.profiled) +
                " valid grasps stays valid along the trajectory (the best: " + s.best_why + ")";
  } else if (!r->checks.empty()) {
    r->reason = "none of the " + std::to_string(r->checks.size()) +
                " best grasps passed the check (the best: " + r->checks.front().verdict.summary + ")";
  } else if (s.out_of_time) {
    r->reason = "the time limit (" + Seconds(p.options.time_limit) +
                ") was reached while planning the approaches to the " + std::to_string(s.followed) +
                " grasps that stay valid along the trajectory, none found yet; give --time-limit more";
  } else {
    r->reason = "no collision-free approach from the open pose to any of the " + std::to_string(s.followed) +
                " grasps that stay valid along the trajectory";
  }
}

}  // namespace tvmmp::planner
