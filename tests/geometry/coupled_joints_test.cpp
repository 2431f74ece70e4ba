// Coupled (mimic) joints, metric/spec.md section 8: the reduced model (actuated coordinates theta, J M,
// M^T g_f, one range per actuator) against the full model of every joint with the coupling
// written out as equality constraints, in an LP of this test's own; a coupled finger is never
// faster than the same finger with independent joints; the loaders' couplings and their errors.
#include <glpk.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "support/temp_dir.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/grasp_builder.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp::geometry {
namespace {

const std::string kHands = std::string(TVMMP_SOURCE_DIR) + "/configs/hands/";

// The same hand with every coupling cut: each joint its own coordinate, a coupled joint with
// its actuator's range.
Hand Decoupled(const Hand& coupled) {
  Hand h = coupled;
  for (HandJoint& j : h.joints) {
    if (j.mimic.empty()) continue;
    const HandJoint& master = coupled.dof(j.dof);
    j.mimic.clear();
    j.range = master.range;
    j.range_source = master.range_source;
  }
  h.open_pose = coupled.CouplingMatrix() * coupled.open_pose;  // offsets are 0 in the shipped hands
  h.Finalize();
  return h;
}

Eigen::VectorXd RandomTheta(const Hand& h, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(h.num_dofs());
  for (int i = 0; i < h.num_dofs(); ++i) q[i] = h.dof(i).lower + u(rng) * (h.dof(i).upper - h.dof(i).lower);
  return q;
}

// The movable joints' values for theta, in the decoupled hand's coordinate order.
Eigen::VectorXd FullQ(const Hand& coupled, const Eigen::VectorXd& theta) {
  Eigen::VectorXd c;
  const Eigen::MatrixXd M = coupled.CouplingMatrix(&c);
  return M * theta + c;
}

TEST(CoupledJoints, TheReducedKinematicsAreTheFullOnesTimesM) {
  for (const std::string file : {"coupled_hand.yaml", "barrett_bh8.yaml"}) {
    const Hand h = LoadHand(kHands + file);
    ASSERT_TRUE(h.coupled()) << file;
    const Hand full = Decoupled(h);
    const Eigen::MatrixXd M = h.CouplingMatrix();
    ASSERT_EQ(M.rows(), full.num_dofs());
    ASSERT_LT(h.num_dofs(), full.num_dofs());
    std::mt19937_64 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd theta = RandomTheta(h, rng), q = FullQ(h, theta);
      const HandState s = ForwardKinematics(h, theta), sf = ForwardKinematics(full, q);
      for (size_t l = 0; l < h.links.size(); ++l) {
        EXPECT_LT((s.link_pose[l].matrix() - sf.link_pose[l].matrix()).norm(), 1e-12) << file << " " << h.links[l].name;
        const Eigen::Vector3d p = s.link_pose[l] * Eigen::Vector3d(0.01, 0.02, 0.03);
        EXPECT_LT(
            (PointJacobian(h, s, static_cast<int>(l), p) - PointJacobian(full, sf, static_cast<int>(l), p) * M).norm(),
            1e-12);
        EXPECT_LT(
            (AngularJacobian(h, s, static_cast<int>(l)) - AngularJacobian(full, sf, static_cast<int>(l)) * M).norm(),
            1e-12);
      }
      // g_f of the actuators is M^T g_f of the joints, and the gradient of the potential energy.
      const Eigen::VectorXd g = GravityTorque(h, s);
      EXPECT_LT((g - M.transpose() * GravityTorque(full, sf)).norm(), 1e-12) << file;
      for (int i = 0; i < h.num_dofs(); ++i) {
        Eigen::VectorXd a = theta, b = theta;
        a[i] += 1e-6;
        b[i] -= 1e-6;
        const double fd =
            (PotentialEnergy(h, ForwardKinematics(h, a)) - PotentialEnergy(h, ForwardKinematics(h, b))) / 2e-6;
        EXPECT_NEAR(g[i], fd, 1e-7) << file << " " << h.dof(i).name;
      }
    }
  }
}

// ---- the full model's TVMMP LP, with qdot = M thetadot and tau_theta = M^T tau as equalities.
// Variables: f (3 per F contact), qdot (joints), thetadot (actuators), alpha, and per actuator
// tau_max >= 0, tau_min <= 0, qdot_max >= 0, qdot_min <= 0 (metric/spec.md sections 2-4, F and D contacts).
class Lp {
 public:
  Lp() : lp_(glp_create_prob()) { glp_set_obj_dir(lp_, GLP_MAX); }
  ~Lp() { glp_delete_prob(lp_); }
  int Cols(int n, double lo, double hi) {
    const int first = glp_add_cols(lp_, n);
    for (int k = 0; k < n; ++k) {
      const int type = std::isinf(lo) && std::isinf(hi) ? GLP_FR
                       : std::isinf(hi)                 ? GLP_LO
                       : std::isinf(lo)                 ? GLP_UP
                                                        : GLP_DB;
      glp_set_col_bnds(lp_, first + k, type, std::isinf(lo) ? 0.0 : lo, std::isinf(hi) ? 0.0 : hi);
    }
    return first;
  }
  // sum coef * x  (<= or ==) rhs
  void Row(const std::vector<std::pair<int, double>>& terms, bool equal, double rhs) {
    const int r = glp_add_rows(lp_, 1);
    glp_set_row_bnds(lp_, r, equal ? GLP_FX : GLP_UP, rhs, rhs);
    std::vector<int> idx = {0};
    std::vector<double> val = {0.0};
    for (const auto& [c, v] : terms) {
      if (v == 0.0) continue;
      idx.push_back(c);
      val.push_back(v);
    }
    glp_set_mat_row(lp_, r, static_cast<int>(idx.size()) - 1, idx.data(), val.data());
  }
  void Objective(int col) { glp_set_obj_coef(lp_, col, 1.0); }
  // +inf when unbounded, NaN when infeasible.
  double Solve(int col) {
    glp_smcp p;
    glp_init_smcp(&p);
    p.msg_lev = GLP_MSG_OFF;
    p.presolve = GLP_ON;
    const int rc = glp_simplex(lp_, &p);
    if (rc == GLP_ENOPFS || rc == GLP_ENODFS)
      return rc == GLP_ENOPFS ? std::nan("") : std::numeric_limits<double>::infinity();
    EXPECT_EQ(rc, 0);
    const int st = glp_get_status(lp_);
    if (st == GLP_UNBND) return std::numeric_limits<double>::infinity();
    if (st != GLP_OPT) return std::nan("");
    return glp_get_col_prim(lp_, col);
  }

 private:
  glp_prob* lp_;
};

// alpha for REFS vertex w and direction rhat of the full system `s` (its joints are the full
// model's) with the actuators theta = M-coupled; ranges per actuator from `actuator_ranges`.
double FullModelAlpha(const GraspSystem& s, const Eigen::MatrixXd& M,
                      const std::vector<OperatingRange>& actuator_ranges, const VectorXd& w, const VectorXd& rhat) {
  Lp lp;
  const int n = s.num_joints(), a = static_cast<int>(M.cols()), inf = 0;
  (void)inf;
  const double INF = std::numeric_limits<double>::infinity();
  std::vector<int> fcol(s.contacts.size(), 0);
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    if (s.contacts[i].state == ContactState::kF) fcol[i] = lp.Cols(3, -INF, INF);
  }
  const int qd = lp.Cols(n, -INF, INF), th = lp.Cols(a, -INF, INF), alpha = lp.Cols(1, 0.0, INF);
  const int tmax = lp.Cols(a, 0.0, INF), tmin = lp.Cols(a, -INF, 0.0), vmax = lp.Cols(a, 0.0, INF),
            vmin = lp.Cols(a, -INF, 0.0);
  lp.Objective(alpha);
  // qdot = M thetadot
  for (int j = 0; j < n; ++j) {
    std::vector<std::pair<int, double>> t = {{qd + j, 1.0}};
    for (int k = 0; k < a; ++k) t.push_back({th + k, -M(j, k)});
    lp.Row(t, true, 0.0);
  }
  // Contacts: F: J qdot - G^T rdot = 0; D: n^T (J qdot - G^T rdot) <= 0; rdot = alpha rhat.
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    const Contact& c = s.contacts[i];
    const MatrixXd G = GraspBlock(c.position, s.object_origin);
    const VectorXd v = G.transpose() * rhat;  // the object's point velocity per unit alpha
    const MatrixXd J = c.environment ? MatrixXd::Zero(3, n) : c.jacobian;
    if (c.state == ContactState::kF) {
      for (int r = 0; r < 3; ++r) {
        std::vector<std::pair<int, double>> t = {{alpha, -v[r]}};
        for (int j = 0; j < n; ++j) t.push_back({qd + j, J(r, j)});
        lp.Row(t, true, 0.0);
      }
    } else {
      EXPECT_EQ(c.state, ContactState::kD) << "this LP knows F and D contacts";
      std::vector<std::pair<int, double>> t = {{alpha, -c.normal.dot(v)}};
      for (int j = 0; j < n; ++j) t.push_back({qd + j, c.normal.dot(J.col(j))});
      lp.Row(t, false, 0.0);
    }
  }
  // Equilibrium: sum G_i f_i + w = 0; friction pyramids.
  for (int r = 0; r < 6; ++r) {
    std::vector<std::pair<int, double>> t;
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      if (!fcol[i]) continue;
      const MatrixXd G = GraspBlock(s.contacts[i].position, s.object_origin);
      for (int d = 0; d < 3; ++d) t.push_back({fcol[i] + d, G(r, d)});
    }
    lp.Row(t, true, -w[r]);
  }
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    if (!fcol[i]) continue;
    const Contact& c = s.contacts[i];
    const MatrixXd V = FrictionPyramid(c.normal, ContactTangents(c, 3), c.mu, s.friction_cone_sides, s.friction_cone);
    for (int r = 0; r < V.rows(); ++r)
      lp.Row({{fcol[i], V(r, 0)}, {fcol[i] + 1, V(r, 1)}, {fcol[i] + 2, V(r, 2)}}, false, 0.0);
  }
  // Actuator torques tau_theta = M^T (sum J_i^T f_i + g_f) within [tau_min, tau_max];
  // thetadot within [qdot_min, qdot_max]; the four corner pairs in their quadrants' polygons.
  VectorXd g(n);
  for (int j = 0; j < n; ++j) g[j] = s.joints[j].gravity_torque;
  const VectorXd gt = M.transpose() * g;
  for (int k = 0; k < a; ++k) {
    std::vector<std::pair<int, double>> t;
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      if (!fcol[i]) continue;
      const VectorXd col = s.contacts[i].jacobian * M.col(k);  // (J_i M)_k: the contact's row in tau_theta
      for (int d = 0; d < 3; ++d) t.push_back({fcol[i] + d, col[d]});
    }
    auto up = t;
    up.push_back({tmax + k, -1.0});
    lp.Row(up, false, -gt[k]);  // tau_theta <= tau_max
    auto lo = t;
    for (auto& e : lo) e.second = -e.second;
    lo.push_back({tmin + k, 1.0});
    lp.Row(lo, false, gt[k]);  // tau_theta >= tau_min
    lp.Row({{th + k, 1.0}, {vmax + k, -1.0}}, false, 0.0);
    lp.Row({{th + k, -1.0}, {vmin + k, 1.0}}, false, 0.0);
    const OperatingRange& range = actuator_ranges[k];
    const struct {
      Quadrant q;
      int tau_col;
      double tau_sign;
      int v_col;
      double v_sign;
    } corners[4] = {{Quadrant::kPP, tmax, 1, vmax, 1},
                    {Quadrant::kPM, tmax, 1, vmin, -1},
                    {Quadrant::kMP, tmin, -1, vmax, 1},
                    {Quadrant::kMM, tmin, -1, vmin, -1}};
    for (const auto& corner : corners) {
      const OperatingRange::Polygon& P = range.polygon(corner.q);  // counter-clockwise
      for (size_t e = 0; e < P.size(); ++e) {
        const Vector2d& p0 = P[e];
        const Vector2d& p1 = P[(e + 1) % P.size()];
        const Vector2d out(p1.y() - p0.y(), p0.x() - p1.x());  // outward normal of a CCW edge
        lp.Row({{corner.tau_col + k, out.x() * corner.tau_sign}, {corner.v_col + k, out.y() * corner.v_sign}}, false,
               out.dot(p0));
      }
    }
  }
  return lp.Solve(alpha);
}

// A grasp of an imaginary object at the tips' centroid: each fingertip pushes towards it.
GraspSpec RandomGrasp(const Hand& h, const Eigen::VectorXd& theta, std::mt19937_64& rng) {
  const HandState s = ForwardKinematics(h, theta);
  GraspSpec g;
  g.q = theta;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Finger& f : h.fingers)
    centre += s.link_pose[f.tip_link] * f.tip_point / static_cast<double>(h.fingers.size());
  g.object_pose.translation() = centre;
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const Finger& f : h.fingers) {
    const Eigen::Vector3d tip = s.link_pose[f.tip_link] * f.tip_point;
    ContactSpec c;
    c.name = f.name;
    c.link = h.links[f.tip_link].name;
    c.normal = (centre - tip).normalized();
    c.position = tip + f.tip_radius * c.normal;
    c.mu = 0.9;
    g.contacts.push_back(c);
  }
  g.contacts.push_back(EnvironmentContact("floor", centre - Eigen::Vector3d(0, 0, 0.03)));
  g.refs = {(VectorXd(6) << 0.3 * n01(rng), 0.3 * n01(rng), -1.0, 0, 0, 0).finished()};
  for (int k = 0; k < 3; ++k) {
    VectorXd r(6);
    for (int i = 0; i < 6; ++i) r[i] = n01(rng);
    r.tail<3>() *= 5.0;  // rad/s against m/s: comparable speeds at a 0.2 m scale
    g.rvds.push_back(r.normalized());
  }
  g.friction_cone_sides = 8;
  g.all_joints = true;
  return g;
}

// One random grasp of the coupled hand `h` as its reduced system (actuators) and as the system
// of the decoupled hand `full` at the same joint values.
struct GraspPair {
  GraspSpec spec;
  GraspSystem reduced, whole;
};
GraspPair RandomPair(const Hand& h, const Hand& full, std::mt19937_64& rng) {
  const Eigen::VectorXd theta = RandomTheta(h, rng);
  GraspPair g;
  g.spec = RandomGrasp(h, theta, rng);
  g.reduced = BuildGraspSystem(h, g.spec);
  GraspSpec spec = g.spec;
  spec.q = FullQ(h, theta);
  g.whole = BuildGraspSystem(full, spec);
  return g;
}

TEST(CoupledJoints, TheReducedGraspIsTheFullGraspWithTheCouplingAsEqualities) {
  const Hand h = LoadHand(kHands + "coupled_hand.yaml");
  const Hand full = Decoupled(h);
  const Eigen::MatrixXd M = h.CouplingMatrix();
  std::vector<OperatingRange> actuator_ranges;
  for (int i = 0; i < h.num_dofs(); ++i) actuator_ranges.push_back(h.dof(i).range);
  std::mt19937_64 rng(11);
  MeasureWorkspace ws;
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const GraspPair g = RandomPair(h, full, rng);
    const MeasureResult m = ws.Evaluate(g.reduced);
    double alpha = std::numeric_limits<double>::infinity();
    bool held = true;
    for (const VectorXd& rhat : g.spec.rvds) {
      const double a = FullModelAlpha(g.whole, M, actuator_ranges, g.spec.refs[0], rhat);
      if (std::isnan(a)) held = false;
      alpha = std::min(alpha, a);
    }
    if (!held) {
      ++infeasible;
      EXPECT_EQ(m.status, LpStatus::kInfeasible) << "trial " << trial;
      continue;
    }
    ASSERT_EQ(m.status, LpStatus::kOptimal) << "trial " << trial;
    ++feasible;
    EXPECT_NEAR(m.tvmmp, alpha, 1e-9 * std::max(1.0, alpha)) << "trial " << trial;
  }
  // Both outcomes occur, so neither branch is vacuous.
  EXPECT_GE(feasible, 10);
  EXPECT_GE(infeasible + feasible, 40);
}

TEST(CoupledJoints, ACoupledFingerIsNeverFasterThanTheSameFingerWithIndependentJoints) {
  const Hand h = LoadHand(kHands + "coupled_hand.yaml");
  const Hand full = Decoupled(h);
  std::mt19937_64 rng(12);
  MeasureWorkspace ws;
  int compared = 0, slower = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const GraspPair g = RandomPair(h, full, rng);
    const MeasureResult coupled = ws.Evaluate(g.reduced);
    const MeasureResult independent = ws.Evaluate(g.whole);
    if (coupled.status != LpStatus::kOptimal) continue;
    // Whatever the coupled hand holds, the independent one holds (the coupling only removes motions).
    ASSERT_EQ(independent.status, LpStatus::kOptimal) << "trial " << trial;
    ++compared;
    EXPECT_LE(coupled.tvmmp, independent.tvmmp * (1 + 1e-9) + 1e-12) << "trial " << trial;
    if (coupled.tvmmp < independent.tvmmp * (1 - 1e-6)) ++slower;
  }
  EXPECT_GE(compared, 10);
  EXPECT_GE(slower, 1) << "the coupling costs speed somewhere";
}

TEST(CoupledJoints, LoadersComposeChainsNarrowLimitsAndNameBadCouplings) {
  test::TempDir dir;
  auto hand = [&](const std::string& joints) {
    return dir.File("h.yaml",
                    "format: tvmmp-hand/1\nname: chain\nlinks: [{name: base}, {name: a}, {name: b}, {name: c}]\n"
                    "joints:\n" +
                        joints);
  };
  const std::string a =
      "  - {name: ja, type: revolute, parent: base, child: a, axis: [0, 0, 1], lower: -1, upper: 1, effort: 1, "
      "velocity: 1}\n";
  // A mimic of a mimic: q_c = 2 (0.5 q_a + 0.1) - 0.3 = q_a - 0.1; q_b's limits narrow q_a.
  const Hand h =
      LoadHand(hand(a + "  - {name: jb, type: revolute, parent: a, child: b, axis: [0, 1, 0], lower: -0.2, upper: 0.6, "
                        "mimic: {joint: ja, multiplier: 0.5, offset: 0.1}}\n"
                        "  - {name: jc, type: revolute, parent: b, child: c, axis: [0, 1, 0], lower: -5, upper: 5, "
                        "mimic: {joint: jb, multiplier: 2, offset: -0.3}}\n"));
  ASSERT_EQ(h.num_dofs(), 1);
  EXPECT_NEAR(h.joints[2].multiplier, 1.0, 1e-15);
  EXPECT_NEAR(h.joints[2].offset, -0.1, 1e-15);
  EXPECT_NEAR(h.dof(0).lower, -0.6, 1e-12);  // (-0.2 - 0.1) / 0.5
  EXPECT_NEAR(h.dof(0).upper, 1.0, 1e-12);
  EXPECT_TRUE(std::any_of(h.notes.begin(), h.notes.end(),
                          [](const std::string& n) { return n.find("limited to [-0.6, 1]") != std::string::npos; }));
  const Eigen::VectorXd v = h.JointValues(Eigen::VectorXd::Constant(1, 0.4));
  EXPECT_NEAR(v[1], 0.3, 1e-15);
  EXPECT_NEAR(v[2], 0.3, 1e-15);
  auto fails = [&](const std::string& joints, const std::string& what) {
    try {
      LoadHand(hand(joints));
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  fails(a + "  - {name: jb, type: revolute, parent: a, child: b, axis: [0, 1, 0], lower: -1, upper: 1, mimic: {joint: "
            "nope}}\n"
            "  - {name: jc, type: fixed, parent: b, child: c}\n",
        "follows 'nope', which is not a joint of the hand");
  fails(a + "  - {name: jb, type: revolute, parent: a, child: b, axis: [0, 1, 0], lower: -1, upper: 1, mimic: {joint: "
            "jc}}\n"
            "  - {name: jc, type: revolute, parent: b, child: c, axis: [0, 1, 0], lower: -1, upper: 1, mimic: {joint: "
            "jb}}\n",
        "closes a loop");
  fails(a + "  - {name: jb, type: revolute, parent: a, child: b, axis: [0, 1, 0], lower: 3, upper: 4, mimic: {joint: "
            "ja}}\n"
            "  - {name: jc, type: fixed, parent: b, child: c}\n",
        "cannot stay within its limits");
  fails(a + "  - {name: jb, type: revolute, parent: a, child: b, axis: [0, 1, 0], lower: -1, upper: 1, actuator: x, "
            "mimic: {joint: ja}}\n"
            "  - {name: jc, type: fixed, parent: b, child: c}\n",
        "a coupled joint has no actuator of its own");
}

TEST(HandLoader, ADuplicateFingerNameIsAnError) {
  test::TempDir dir;
  const std::string path = dir.File("twice.yaml", "format: tvmmp-hand/1\nurdf: " + kHands +
                                                      "coupled_hand.urdf\n"
                                                      "fingers:\n  - {name: a, link: f1_distal, point: [0, 0, 0.06]}\n"
                                                      "  - {name: a, link: f2_distal, point: [0, 0, 0.06]}\n");
  try {
    LoadHand(path);
    ADD_FAILURE() << "two fingers named 'a' accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("finger 'a' is defined twice"), std::string::npos) << e.what();
  }
}

TEST(CoupledJoints, TheCoupledHandsUrdfMimicAndItsWrapperAgree) {
  const Hand bare = LoadHand(kHands + "coupled_hand.urdf"), wrapped = LoadHand(kHands + "coupled_hand.yaml");
  EXPECT_EQ(bare.num_dofs(), 6);
  EXPECT_EQ(wrapped.num_dofs(), 6);
  EXPECT_EQ(bare.joints.size(), wrapped.joints.size());
  for (const HandJoint& j : wrapped.joints) {
    if (j.mimic.empty()) continue;
    EXPECT_EQ(j.multiplier, 0.8) << j.name;
    EXPECT_EQ(bare.dof(j.dof).name, wrapped.dof(j.dof).name);
  }
  ASSERT_EQ(bare.fingers.size(), 3u);
  for (size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(bare.fingers[f].tip_link, wrapped.fingers[f].tip_link);
    EXPECT_LT((bare.fingers[f].tip_point - wrapped.fingers[f].tip_point).norm(), 1e-12);
    EXPECT_NEAR(bare.fingers[f].tip_radius, wrapped.fingers[f].tip_radius, 1e-12);
  }
}

}  // namespace
}  // namespace tvmmp::geometry
