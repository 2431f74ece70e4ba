#include "servo_targets.h"

#include <algorithm>
#include <cmath>

#include "tvmmp/planner/servo.h"

namespace tvmmp::sim {

namespace {

using geometry::Hand;
using planner::PlanResult;

// A fingertip touching the object: the finger, the contact point and the normal into the
// object (world frame).
struct TipContact {
  int finger = -1;
  Eigen::Vector3d point, normal;
  double depth = 0.0;  // [m] how far the servo reference puts the tip inside the object
};

// The physical contacts (metric/spec.md section 9) of the fingertips that touch the object (within
// `gap` [m]) with the hand at (q, base) and the object at T: each where the nearest part of its
// TipModel touches.
std::vector<TipContact> TipContacts(const Hand& hand, const std::vector<geometry::TipModel>& tips,
                                    const planner::ObjectModel& object, const Eigen::VectorXd& q,
                                    const Eigen::Isometry3d& base, const Eigen::Isometry3d& T, double gap) {
  const geometry::HandState s = geometry::ForwardKinematics(hand, q, base);
  std::vector<TipContact> out;
  for (size_t f = 0; f < hand.fingers.size(); ++f) {
    const geometry::SphereContact sc =
        geometry::NearestPart(tips[f], *object.surface, T.inverse() * s.link_pose[hand.fingers[f].tip_link]).contact;
    if (sc.distance > gap) continue;
    out.push_back({static_cast<int>(f), T * sc.point, -(T.linear() * sc.normal), 0.0});
  }
  return out;
}

// The holding problem's contacts (planner/servo.h) of the fingertips in `contacts`, the hand at
// (q, base), each with friction mu.
std::vector<planner::HoldingContact> Holding(const Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                                             const std::vector<TipContact>& contacts, double mu) {
  std::vector<int> links;
  std::vector<Eigen::Vector3d> points, normals;
  for (const TipContact& c : contacts) {
    links.push_back(hand.fingers[c.finger].tip_link);
    points.push_back(c.point);
    normals.push_back(c.normal);
  }
  return planner::FingerContacts(hand, q, base, links, points, normals, std::vector<double>(links.size(), mu));
}

// Holding torques (kForce): J^T f of the contact forces f_i on the object that balance its
// weight `weight` (a wrench about p_O) deepest inside their friction pyramids (8 sides inscribed
// in the cone of `mu`), with every joint's J^T f + g within budget x its torque limit
// (planner::SolveHoldingForces); zeros when no such forces exist (*ok = false).
Eigen::VectorXd HoldingTorques(const Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                               const std::vector<TipContact>& contacts, const Eigen::Vector3d& p_O,
                               const Eigen::Matrix<double, 6, 1>& weight, double mu, const std::vector<double>& tau_max,
                               const Eigen::VectorXd& g, double budget, bool* ok) {
  const Eigen::VectorXd lim =
      budget * Eigen::Map<const Eigen::VectorXd>(tau_max.data(), static_cast<Eigen::Index>(tau_max.size()));
  const planner::HoldingForces h =
      planner::SolveHoldingForces(Holding(hand, q, base, contacts, mu), p_O, weight, g, -lim, lim);
  *ok = h.ok;
  return h.ok ? Eigen::VectorXd(h.torque - g) : Eigen::VectorXd(Eigen::VectorXd::Zero(hand.num_dofs()));
}

// The servo reference at a waypoint: the joints moved so that every touching fingertip would
// sit its contact's `depth` inside the object along its normal (damped least squares over all
// of them).
Eigen::VectorXd Squeezed(const Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                         const std::vector<TipContact>& contacts) {
  if (contacts.empty()) return q;
  const geometry::HandState s = geometry::ForwardKinematics(hand, q, base);
  const int n = hand.num_dofs(), rows = 3 * static_cast<int>(contacts.size());
  Eigen::MatrixXd J(rows, n);
  Eigen::VectorXd dx(rows);
  for (size_t k = 0; k < contacts.size(); ++k) {
    J.middleRows(3 * static_cast<int>(k), 3) =
        geometry::PointJacobian(hand, s, hand.fingers[contacts[k].finger].tip_link, contacts[k].point);
    dx.segment<3>(3 * static_cast<int>(k)) = contacts[k].depth * contacts[k].normal;
  }
  const double lambda2 = 1e-6;  // [m^2]: damping where a finger is at a singularity
  const Eigen::VectorXd dq =
      J.transpose() * (J * J.transpose() + lambda2 * Eigen::MatrixXd::Identity(rows, rows)).ldlt().solve(dx);
  return hand.Clamp(q + dq);
}

}  // namespace

// The targets from the fingertips that touch the object at the start (within the planner's
// contact band): kForce, references pressing 0.2 mm past MuJoCo's gap with the holding torques
// of the planned friction; kPosition, the plan's squeeze targets (computed the same way for a
// plan without them). Notes go to *notes.
ServoTargets Targets(const Hand& hand, const planner::ObjectModel& object, const planner::Task& task,
                     const PlanResult& plan, const SimOptions& o, const std::vector<geometry::TipModel>& tips,
                     const std::vector<double>& mj_gap, const std::vector<double>& tau_max, const Eigen::VectorXd& g0,
                     std::vector<std::string>* notes) {
  const bool force = o.controller == Controller::kForce;
  const int n = hand.num_dofs();
  ServoTargets out;
  std::vector<planner::ProfilePoint>& wp = out.waypoints;
  wp = plan.profile;
  if (wp.empty()) wp.push_back({0.0, plan.tvmmp, plan.q, plan.base, plan.object_pose, plan.squeeze});
  wp.front().q = plan.q;
  wp.front().base = plan.base;
  wp.front().object_pose = plan.object_pose;
  const double gap = 1e-3;  // [m]: the planner's contact band
  std::vector<int> touching;
  for (const TipContact& c : TipContacts(hand, tips, object, plan.q, plan.base, plan.object_pose, gap))
    touching.push_back(c.finger);
  const Eigen::Vector3d com_local = object.properties.center_of_mass;
  bool held = true, computed_targets = false;
  for (const planner::ProfilePoint& p : wp) {
    std::vector<TipContact> c;
    for (TipContact k : TipContacts(hand, tips, object, p.q, p.base, p.object_pose, 1e9)) {
      if (std::find(touching.begin(), touching.end(), k.finger) == touching.end()) continue;
      // kForce: the reference closes MuJoCo's gap and presses 0.2 mm further, for the holding
      // torques to act through a contact.
      const double open = std::isfinite(mj_gap[k.finger]) ? std::max(0.0, mj_gap[k.finger]) : 0.0;
      k.depth = open + 2e-4;
      c.push_back(k);
    }
    if (!force) {
      const Eigen::VectorXd& planned = out.q.empty() ? plan.squeeze : wp[out.q.size()].squeeze;
      if (planned.size() == n) {
        out.q.push_back(planned);
      } else {
        out.q.push_back(planner::Squeeze(hand, p.q, p.base, Holding(hand, p.q, p.base, c, plan.friction),
                                         p.object_pose.translation(), p.object_pose * com_local, plan.object_mass,
                                         task.weight)
                            .q);
        computed_targets = true;
      }
      out.tau.push_back(Eigen::VectorXd::Zero(n));
      continue;
    }
    const Eigen::Matrix<double, 6, 1> weight =
        planner::WeightWrench(plan.object_mass, p.object_pose.linear() * com_local);
    // Within the budget if possible, else within the full torque limits. The controller knows
    // the planned friction, not the simulated one.
    bool ok = false;
    Eigen::VectorXd tau = HoldingTorques(hand, p.q, p.base, c, p.object_pose.translation(), weight, plan.friction,
                                         tau_max, g0, o.force_budget, &ok);
    if (!ok)
      tau = HoldingTorques(hand, p.q, p.base, c, p.object_pose.translation(), weight, plan.friction, tau_max, g0, 1.0,
                           &ok);
    out.tau.push_back(tau);
    held = held && ok;
    out.q.push_back(Squeezed(hand, p.q, p.base, c));
  }
  if (computed_targets)
    notes->push_back(
        "the plan has no squeeze targets (an older result): computed from the fingertips touching at the start");
  if (force && !held)
    notes->push_back("the controller found no contact forces that hold the object within the torque limits");
  return out;
}

}  // namespace tvmmp::sim
