#include "tvmmp/geometry/grasp_builder.h"

#include <algorithm>
#include <map>
#include <set>

#include "tvmmp/error.h"

namespace tvmmp::geometry {

ContactSpec EnvironmentContact(const std::string& name, const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                               ContactState state) {
  ContactSpec c;
  c.name = name;
  c.environment = true;
  c.position = position;
  c.normal = normal;
  c.state = state;
  return c;
}

GraspSystem BuildGraspSystem(const Hand& hand, const GraspSpec& spec) {
  const HandState state = ForwardKinematics(hand, spec.q, spec.base);
  std::vector<int> links(spec.contacts.size(), -1);
  std::set<int> dofs;
  for (size_t i = 0; i < spec.contacts.size(); ++i) {
    const ContactSpec& c = spec.contacts[i];
    const std::string where = "contacts[" + std::to_string(i) + "] (" + c.name + ")";
    if (c.environment) {
      if (!c.link.empty()) throw Error(where + ": an environment contact has no link ('" + c.link + "' given)");
      continue;
    }
    links[i] = hand.FindLink(c.link);
    if (links[i] < 0) {
      throw Error(where + ": link '" + c.link + "' does not exist in hand '" + hand.name + "'");
    }
    for (int d : hand.ChainDofs(links[i])) dofs.insert(d);
  }
  std::vector<int> selected;
  if (spec.all_joints) {
    for (int d = 0; d < hand.num_dofs(); ++d) selected.push_back(d);
  } else {
    selected.assign(dofs.begin(), dofs.end());
  }
  const Eigen::VectorXd g = GravityTorque(hand, state);

  GraspSystem s;
  s.dimension = 3;
  s.object_origin = spec.object_pose.translation();
  s.friction_cone_sides = spec.friction_cone_sides;
  s.friction_cone = spec.friction_cone;
  std::map<std::string, int> range_of;  // by source, so equal actuators share one range
  for (int d : selected) {
    const HandJoint& j = hand.dof(d);
    auto it = range_of.find(j.range_source);
    if (it == range_of.end()) {
      it = range_of.emplace(j.range_source, static_cast<int>(s.ranges.size())).first;
      s.ranges.push_back(j.range);
      s.range_names.push_back(j.actuator.empty() ? j.name + "_box" : j.actuator);
    }
    s.joints.push_back({j.name, it->second, g[d]});
  }
  bool needs_rule = false;
  for (size_t i = 0; i < spec.contacts.size(); ++i) {
    const ContactSpec& cs = spec.contacts[i];
    Contact c;
    c.name = cs.name;
    c.state = cs.state;
    c.position = cs.position;
    c.normal = cs.normal;
    c.mu = cs.mu;
    c.environment = cs.environment;
    if (!cs.environment) {
      const MatrixXd J = PointJacobian(hand, state, links[i], cs.position);
      c.jacobian.resize(3, static_cast<int>(selected.size()));
      for (size_t k = 0; k < selected.size(); ++k) c.jacobian.col(static_cast<int>(k)) = J.col(selected[k]);
    }
    if (cs.state == ContactState::kS) {
      if (cs.slip.squaredNorm() > 0.0) {
        c.slip = cs.slip;
      } else {
        needs_rule = true;
      }
    }
    s.contacts.push_back(std::move(c));
  }
  s.refs = spec.refs;
  s.rvds = spec.rvds;
  s.rvds_cone = spec.rvds_cone;
  if (needs_rule) {
    if (spec.intended_twist.size() != 6) {
      throw Error("an S-point has no slip direction: give its slip or an intended object twist (6 numbers)");
    }
    // The rule fills every S-point; keep the explicitly given slips.
    std::vector<VectorXd> given;
    for (const Contact& c : s.contacts) given.push_back(c.slip);
    SetSlipFromIntendedTwist(&s, spec.intended_twist);
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      if (given[i].size() == 3) s.contacts[i].slip = given[i];
    }
  }
  s.Finalize();
  return s;
}

}  // namespace tvmmp::geometry
