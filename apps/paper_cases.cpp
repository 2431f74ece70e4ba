#include "paper_cases.h"

#include <cmath>

#include "tvmmp/error.h"
#include "tvmmp/geometry/grasp_builder.h"

namespace tvmmp::paper {

using geometry::ContactSpec;
using geometry::GraspSpec;
using geometry::Hand;
using geometry::IkTarget;

namespace {

constexpr double kLink = 0.1;

VectorXd Weight(double mg) {
  VectorXd w = VectorXd::Zero(6);
  w[2] = -mg;
  return w;
}

IkTarget OnLink(const Hand& hand, const std::string& link, double s, const Eigen::Vector3d& target) {
  IkTarget t;
  t.link = hand.LinkIndex(link);
  t.point = Eigen::Vector3d(s, 0, 0);
  t.target = target;
  return t;
}

IkTarget Tangent(IkTarget t, const Eigen::Vector3d& normal) {
  t.object_normal = normal;
  t.tangent = true;
  t.tangent_axis = Eigen::Vector3d::UnitX();
  return t;
}

ContactSpec Touch(const std::string& name, const std::string& link, const Eigen::Vector3d& p,
                  const Eigen::Vector3d& center, ContactState state, double mu) {
  ContactSpec c;
  c.name = name;
  c.link = link;
  c.position = p;
  c.normal = (center - p).normalized();
  c.state = state;
  c.mu = mu;
  return c;
}

}  // namespace

Case1 BuildCase1(const Hand& hand, bool s_point) {
  const Eigen::Vector3d center(0.075, 0, 0.1);
  const Eigen::Vector3d c1(-0.022, 0, 0.074), c3a(0.075, 0, 0), c3b(0.171, 0, 0.072);
  const Eigen::Vector3d n1 = (center - c1).normalized();
  // F1's second link lies along d (perpendicular to n1, pointing up) through c1, its elbow at
  // c1 - s d one link length from F1's base: |c1 - s d - base| = L, the root with the elbow
  // above the base plane.
  const Eigen::Vector3d base(-0.1, 0, 0);
  const Eigen::Vector3d d = Eigen::Vector3d(-n1.z(), 0, n1.x()).normalized();
  const Eigen::Vector3d e = c1 - base;
  const double b = -2 * e.dot(d), cc = e.squaredNorm() - kLink * kLink;
  const double disc = b * b - 4 * cc;
  if (disc < 0) throw Error("Case 1: F1's second link cannot be tangent at the contact");
  double s = -1.0;
  for (double root : {(-b - std::sqrt(disc)) / 2, (-b + std::sqrt(disc)) / 2}) {
    if (s < 0 && root >= 0 && root <= kLink && (c1 - root * d).z() > 0) s = root;
  }
  if (s < 0) throw Error("Case 1: F1's elbow would be below the base plane");

  std::vector<IkTarget> targets = {Tangent(OnLink(hand, "f1_link2", s, c1), n1), OnLink(hand, "f3_link1", 0.025, c3a),
                                   Tangent(OnLink(hand, "f3_link2", 0.075, c3b), (center - c3b).normalized())};
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(hand.num_dofs());
  q0.segment<4>(0) << 0, 0.6, 1.2, 0;
  q0.segment<4>(8) << 0, 0, 1.2, 0;
  const geometry::IkResult ik = geometry::SolveIk(hand, hand.base_pose, targets, q0);
  if (!ik.reached) throw Error("Case 1: " + ik.reason);

  GraspSpec g;
  g.q = ik.q;
  g.base = hand.base_pose;
  g.object_pose.translation() = center;
  g.contacts = {Touch("f1", "f1_link2", c1, center, ContactState::kF, 0.3),
                Touch("f3_base_side", "f3_link1", c3a, center, s_point ? ContactState::kS : ContactState::kF, 0.3),
                Touch("f3_tip_side", "f3_link2", c3b, center, ContactState::kF, 0.3)};
  if (s_point) {
    g.contacts[1].slip = Eigen::Vector3d::UnitX();
    for (int i = 3; i < 6; ++i) {
      g.rvds_cone.push_back(VectorXd::Unit(6, i));
      g.rvds_cone.push_back(-VectorXd::Unit(6, i));
    }
  }
  g.refs = {Weight(1.0)};
  Case1 out;
  out.system = geometry::BuildGraspSystem(hand, g);
  out.q = ik.q;
  out.f1_s = s;
  return out;
}

Eigen::VectorXd Case2StartPose() {
  Eigen::VectorXd q(16);
  q << 0, 0.3, 2.0, 1.5, 0, 1.2, 1.0, 0.5, 0, 0.6, 1.8, 1.2, 0, 1.2, 1.0, 0.5;
  return q;
}

Case2 BuildCase2(const Hand& hand, const Case2Options& o, const Eigen::VectorXd& q_start) {
  const Eigen::Vector3d up(0, 0, o.lift), center = Eigen::Vector3d(0, 0, 0.1) + up;
  // F1 and F3 hold the ball (F-points): their contacts move with it. F2 and F4 slide (N or S):
  // at the start they touch at the paper's points; as the ball rises each keeps its link end
  // on the ball where it is, i.e. at the ball point nearest to where the link end was.
  Eigen::Vector3d p[4] = {Eigen::Vector3d(-0.077, 0, 0.036) + up, Eigen::Vector3d(0.033, 0.083, 0.14),
                          Eigen::Vector3d(0.097, 0, 0.074) + up, Eigen::Vector3d(0.033, -0.083, 0.14)};
  const char* links[4] = {"f1_link3", "f2_link2", "f3_link3", "f4_link2"};
  const auto on_ball = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return center + kRadius * (x - center).normalized();
  };
  Eigen::VectorXd q = q_start;
  geometry::IkResult ik;
  for (int pass = 0; pass < (o.lift == 0.0 ? 1 : 6); ++pass) {
    if (o.lift != 0.0) {
      const geometry::HandState s = geometry::ForwardKinematics(hand, q, hand.base_pose);
      for (int f : {1, 3}) p[f] = on_ball(s.link_pose[hand.LinkIndex(links[f])] * Eigen::Vector3d(kLink, 0, 0));
    }
    std::vector<IkTarget> targets;
    for (int f = 0; f < 4; ++f) targets.push_back(OnLink(hand, links[f], kLink, p[f]));
    ik = geometry::SolveIk(hand, hand.base_pose, targets, q);
    if (!ik.reached) break;
    q = ik.q;
  }
  Case2 out;
  out.q = ik.q;
  if (!ik.reached) {
    out.reason = ik.reason;
    return out;
  }
  GraspSpec g;
  g.q = ik.q;
  g.base = hand.base_pose;
  g.object_pose.translation() = center;
  for (int f = 0; f < 4; ++f) {
    const bool side = f == 1 || f == 3;
    g.contacts.push_back(
        Touch("f" + std::to_string(f + 1), links[f], p[f], center, side ? o.side : ContactState::kF, o.mu));
  }
  if (o.lift == 0.0) {
    g.contacts.push_back(geometry::EnvironmentContact("base", Eigen::Vector3d::Zero()));
  }
  g.refs = {Weight(o.mg)};
  if (o.pyramid_rvds) {
    for (auto [x, y] : {std::pair{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}) {
      VectorXd r = VectorXd::Zero(6);
      r << x, y, 1, 0, 0, 0;
      g.rvds.push_back(r);
    }
    g.rvds.push_back(VectorXd::Zero(6));
  } else {
    g.rvds = {VectorXd::Unit(6, 2)};
  }
  g.intended_twist = VectorXd::Unit(6, 2);
  out.system = geometry::BuildGraspSystem(hand, g);
  out.reachable = true;
  return out;
}

}  // namespace tvmmp::paper
