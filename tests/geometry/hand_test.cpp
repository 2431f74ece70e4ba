// Hands: loading (YAML, URDF), forward kinematics against hand-written chains, Jacobians and
// gravity torques against finite differences, inverse kinematics, and one-line errors.
#include "tvmmp/geometry/hand.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "support/paper_hand.h"
#include "tvmmp/error.h"

namespace tvmmp::geometry {
namespace {

const std::string kHands = std::string(TVMMP_SOURCE_DIR) + "/configs/hands/";

Eigen::VectorXd RandomQ(const Hand& h, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(h.num_dofs());
  for (int i = 0; i < h.num_dofs(); ++i) q[i] = h.dof(i).lower + u(rng) * (h.dof(i).upper - h.dof(i).lower);
  return q;
}

// The folders WriteTemp made, removed when the test program ends.
class TempFolders : public ::testing::Environment {
 public:
  static void Add(const std::string& dir) { dirs().push_back(dir); }
  void TearDown() override {
    std::error_code ec;
    for (const std::string& d : dirs()) std::filesystem::remove_all(d, ec);
  }

 private:
  static std::vector<std::string>& dirs() {
    static std::vector<std::string> d;
    return d;
  }
};
::testing::Environment* const kTempFolders = ::testing::AddGlobalTestEnvironment(new TempFolders);

std::string WriteTemp(const std::string& name, const std::string& text) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir =
      ::testing::TempDir() + "/hand_test_" + t->test_suite_name() + "_" + t->name() + "_" + std::to_string(::getpid());
  if (!std::filesystem::exists(dir)) TempFolders::Add(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    LoadHand(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Hand, PaperHandYamlMatchesTheSpecReading) {
  const Hand h = LoadHand(kHands + "paper_hand.yaml");
  ASSERT_EQ(h.num_dofs(), 16);
  ASSERT_EQ(h.fingers.size(), 4u);
  EXPECT_EQ(h.mount, Mount::kFixed);
  EXPECT_TRUE(h.notes.empty());
  double mass = 0.0;
  for (const HandLink& l : h.links) mass += l.mass;
  EXPECT_NEAR(mass, 12 * 0.051, 1e-15);
  // RE 25 + 1:40 continuous range at every joint (metric/spec.md section 3).
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(h.dof(i).actuator, "re25_g40");
    const auto& p = h.dof(i).range.polygon(Quadrant::kPP);
    ASSERT_EQ(p.size(), 4u);
    EXPECT_NEAR(p[1].x(), 1.052, 1e-12);
    EXPECT_NEAR(p[2].y(), 22.25, 5e-3);
    EXPECT_NEAR(p[3].y(), 25.03, 5e-3);
  }
  // Forward kinematics and g_f agree with the test suite's independent finger model.
  const auto paper = testing::PaperHand();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomQ(h, rng);
    const HandState s = ForwardKinematics(h, q);
    const Eigen::VectorXd g = GravityTorque(h, s);
    for (int f = 0; f < 4; ++f) {
      const Finger& fi = h.fingers[f];
      const Eigen::Vector4d qf = q.segment<4>(4 * f);
      EXPECT_LT((s.link_pose[fi.tip_link] * fi.tip_point - paper[f].Point(qf, 2, 0.1)).norm(), 1e-14);
      EXPECT_LT((PointJacobian(h, s, fi.tip_link, paper[f].Point(qf, 2, 0.1)).middleCols<4>(4 * f) -
                 paper[f].Jacobian(qf, 2, 0.1))
                    .norm(),
                1e-14);
      EXPECT_LT((g.segment<4>(4 * f) - paper[f].GravityTorque(qf)).norm(), 1e-14);
    }
  }
}

TEST(Hand, UrdfAndYamlPaperHandsHaveTheSameKinematics) {
  const Hand y = LoadHand(kHands + "paper_hand.yaml");
  const Hand u = LoadHand(kHands + "paper_hand_urdf.yaml");
  ASSERT_EQ(u.num_dofs(), y.num_dofs());
  ASSERT_EQ(u.fingers.size(), y.fingers.size());
  EXPECT_TRUE(u.notes.empty());
  for (int i = 0; i < y.num_dofs(); ++i) {
    EXPECT_EQ(u.dof(i).name, y.dof(i).name);
    EXPECT_EQ(u.dof(i).lower, y.dof(i).lower);
    EXPECT_EQ(u.dof(i).upper, y.dof(i).upper);
    EXPECT_EQ(u.dof(i).range_source, y.dof(i).range_source);
  }
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomQ(y, rng);
    const HandState sy = ForwardKinematics(y, q), su = ForwardKinematics(u, q);
    for (const HandLink& l : y.links) {
      const int a = y.FindLink(l.name), b = u.FindLink(l.name);
      ASSERT_GE(b, 0) << l.name;
      EXPECT_LT((sy.link_pose[a].matrix() - su.link_pose[b].matrix()).norm(), 1e-12) << l.name;
      EXPECT_EQ(y.links[a].mass, u.links[b].mass);
      const Eigen::Vector3d p = sy.link_pose[a] * Eigen::Vector3d(0.03, 0.0, 0.0);
      EXPECT_LT((PointJacobian(y, sy, a, p) - PointJacobian(u, su, b, p)).norm(), 1e-12);
    }
    EXPECT_LT((GravityTorque(y, sy) - GravityTorque(u, su)).norm(), 1e-12);
  }
  // The bare URDF names no actuators: box ranges from effort and velocity, and it says so.
  const Hand bare = LoadHand(kHands + "paper_hand.urdf");
  const auto count = [&](const std::string& what) {
    return std::count_if(bare.notes.begin(), bare.notes.end(),
                         [&](const std::string& n) { return n.find(what) != std::string::npos; });
  };
  EXPECT_EQ(count("box range |tau| <= 1.052, |qdot| <= 25.03"), 16);
  // A bare URDF is free-mounted and its fingertips are inferred (one per leaf, said so).
  EXPECT_EQ(bare.mount, Mount::kFree);
  EXPECT_EQ(count("mounted free"), 1);
  ASSERT_EQ(bare.fingers.size(), 4u);
  EXPECT_EQ(count("tip on link"), 4);
  for (const Finger& f : bare.fingers) {
    // The capsule's end cap (a sphere of radius 0.005 m at x = 0.1 on the cylinder's end).
    EXPECT_LT((f.tip_point - Eigen::Vector3d(0.1, 0, 0)).norm(), 1e-9) << f.name;
    EXPECT_NEAR(f.tip_radius, 0.005, 1e-9) << f.name;
    EXPECT_EQ(f.own_dofs.size(), 4u);
  }
}

// Hand-composed transforms from the Allegro URDF's numbers (index finger and thumb).
Eigen::Vector3d AllegroIndexTip(const Eigen::Vector4d& q) {
  using Eigen::AngleAxisd;
  using Eigen::Translation3d;
  using Eigen::Vector3d;
  const Eigen::Isometry3d T = Translation3d(0, 0.0435, -0.001542) * AngleAxisd(-0.08726646255, Vector3d::UnitX()) *
                              AngleAxisd(q[0], Vector3d::UnitZ()) * Translation3d(0, 0, 0.0164) *
                              AngleAxisd(q[1], Vector3d::UnitY()) * Translation3d(0, 0, 0.054) *
                              AngleAxisd(q[2], Vector3d::UnitY()) * Translation3d(0, 0, 0.0384) *
                              AngleAxisd(q[3], Vector3d::UnitY()) * Translation3d(0, 0, 0.0387);
  return T.translation();
}

Eigen::Vector3d AllegroThumbTip(const Eigen::Vector4d& q) {
  using Eigen::AngleAxisd;
  using Eigen::Translation3d;
  using Eigen::Vector3d;
  const Eigen::Isometry3d T =
      Translation3d(-0.0182, 0.019333, -0.045987) * AngleAxisd(-1.5707963259, Vector3d::UnitZ()) *
      AngleAxisd(-1.65806278845, Vector3d::UnitY()) * AngleAxisd(q[0], -Vector3d::UnitX()) *
      Translation3d(-0.027, 0.005, 0.0399) * AngleAxisd(q[1], Vector3d::UnitZ()) * Translation3d(0, 0, 0.0177) *
      AngleAxisd(q[2], Vector3d::UnitY()) * Translation3d(0, 0, 0.0514) * AngleAxisd(q[3], Vector3d::UnitY()) *
      Translation3d(0, 0, 0.0543);
  return T.translation();
}

TEST(Hand, AllegroLoadsAndItsFingertipsMatchHandComputedKinematics) {
  const Hand h = LoadHand(kHands + "allegro_right.yaml");
  ASSERT_EQ(h.num_dofs(), 16);
  EXPECT_EQ(h.mount, Mount::kFree);
  ASSERT_EQ(h.fingers.size(), 4u);
  EXPECT_EQ(h.notes.size(), 16u);  // no actuators: 16 box ranges, each noted
  const int index = h.FindFinger("index"), thumb = h.FindFinger("thumb");
  ASSERT_GE(index, 0);
  ASSERT_GE(thumb, 0);
  ASSERT_EQ(h.fingers[index].dofs.size(), 4u);
  // Collision geometry: boxes on the links, the fingertip mesh on the tips.
  const HandLink& tip = h.links[h.fingers[index].tip_link];
  ASSERT_EQ(tip.collision.size(), 1u);
  EXPECT_EQ(tip.collision[0].shape.type, LinkShape::Type::kMesh);
  EXPECT_GT(tip.collision[0].shape.mesh.vertices.cols(), 10);
  EXPECT_EQ(h.links[h.FindLink("link_1.0")].collision[0].shape.type, LinkShape::Type::kBox);
  EXPECT_NEAR(h.links[h.FindLink("link_1.0")].mass, 0.065, 1e-15);
  const Eigen::Vector4d qs[] = {{0, 0, 0, 0}, {0.3, 0.5, 0.7, 0.2}, {-0.4, 1.2, 0.1, 1.5}};
  for (const Eigen::Vector4d& qf : qs) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
    for (int k = 0; k < 4; ++k) {
      q[h.fingers[index].dofs[k]] = qf[k];
      q[h.fingers[thumb].dofs[k]] =
          std::clamp(qf[k], h.dof(h.fingers[thumb].dofs[k]).lower, h.dof(h.fingers[thumb].dofs[k]).upper);
    }
    const HandState s = ForwardKinematics(h, q, Eigen::Isometry3d::Identity());
    EXPECT_LT((s.link_pose[h.fingers[index].tip_link].translation() - AllegroIndexTip(qf)).norm(), 1e-12);
    Eigen::Vector4d qt;
    for (int k = 0; k < 4; ++k) qt[k] = q[h.fingers[thumb].dofs[k]];
    EXPECT_LT((s.link_pose[h.fingers[thumb].tip_link].translation() - AllegroThumbTip(qt)).norm(), 1e-12);
  }
  // At q = 0 the index finger stands straight up from its base, 0.1475 m long.
  EXPECT_NEAR(AllegroIndexTip(Eigen::Vector4d::Zero()).z(), -0.001542 + std::cos(0.08726646255) * 0.1475, 1e-12);
}

class HandDerivatives : public ::testing::TestWithParam<std::string> {};

TEST_P(HandDerivatives, JacobiansAndGravityTorqueMatchFiniteDifferences) {
  const Hand h = LoadHand(kHands + GetParam());
  std::mt19937_64 rng(3);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  base.translation() << 0.1, -0.2, 0.3;
  const double eps = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = RandomQ(h, rng);
    const HandState s = ForwardKinematics(h, q, base);
    const Eigen::VectorXd g = GravityTorque(h, s);
    for (size_t l = 0; l < h.links.size(); ++l) {
      const Eigen::Vector3d local(0.01, -0.02, 0.03);
      const MatrixXd J = PointJacobian(h, s, static_cast<int>(l), s.link_pose[l] * local);
      const MatrixXd Jw = AngularJacobian(h, s, static_cast<int>(l));
      for (int i = 0; i < h.num_dofs(); ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += eps;
        qm[i] -= eps;
        const HandState sp = ForwardKinematics(h, qp, base), sm = ForwardKinematics(h, qm, base);
        const Eigen::Vector3d fd = (sp.link_pose[l] * local - sm.link_pose[l] * local) / (2 * eps);
        EXPECT_LT((J.col(i) - fd).norm(), 1e-8) << h.links[l].name << " dof " << i;
        // Angular velocity: (R+ - R-) R^T / 2 eps is skew([w]).
        const Eigen::Matrix3d W =
            (sp.link_pose[l].linear() - sm.link_pose[l].linear()) / (2 * eps) * s.link_pose[l].linear().transpose();
        EXPECT_LT((Jw.col(i) - Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0))).norm(), 1e-8);
        if (l == 0) {
          const double dV = (PotentialEnergy(h, sp) - PotentialEnergy(h, sm)) / (2 * eps);
          EXPECT_NEAR(g[i], dV, 1e-8) << "dof " << i;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Hands, HandDerivatives, ::testing::Values("paper_hand.yaml", "allegro_right.yaml"));

TEST(Hand, PrismaticJointsMoveAlongTheirAxis) {
  // A slider carrying a revolute finger: the Jacobian column of a prismatic joint is its axis,
  // and g_f of a vertical slider is the weight it carries.
  const std::string path = WriteTemp("slider.yaml", R"(format: tvmmp-hand/1
name: slider
links: [{name: base}, {name: carriage, mass: 0.5, com: [0, 0, 0.01]}, {name: arm, mass: 0.2, com: [0.05, 0, 0]}]
joints:
  - {name: lift, type: prismatic, parent: base, child: carriage, axis: [0, 0, 2], lower: 0, upper: 0.3, effort: 20, velocity: 0.5}
  - {name: turn, type: revolute, parent: carriage, child: arm, xyz: [0, 0, 0.02], axis: [0, 1, 0], lower: -2, upper: 2, effort: 2, velocity: 5}
)");
  const Hand h = LoadHand(path);
  ASSERT_EQ(h.num_dofs(), 2);
  EXPECT_EQ(h.dof(0).type, JointType::kPrismatic);
  EXPECT_EQ(std::count_if(h.notes.begin(), h.notes.end(),
                          [](const std::string& n) { return n.find("box range") != std::string::npos; }),
            2);
  EXPECT_TRUE(h.fingers.empty());  // no collision geometry: loads for kinematics, says it cannot plan
  const Eigen::Vector2d q(0.1, 0.4);
  const HandState s = ForwardKinematics(h, q);
  EXPECT_NEAR(s.link_pose[1].translation().z(), 0.1, 1e-15);  // the axis is normalised
  const Eigen::Vector3d p = s.link_pose[2] * Eigen::Vector3d(0.1, 0, 0);
  const MatrixXd J = PointJacobian(h, s, 2, p);
  EXPECT_LT((J.col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  const Eigen::VectorXd g = GravityTorque(h, s);
  EXPECT_NEAR(g[0], 0.7 * kGravity, 1e-12);
  // The arm's com is 0.05 m out along x rotated by 0.4 about +y: moment arm 0.05 cos(0.4),
  // and a positive turn lowers it, so holding it takes a negative torque.
  EXPECT_NEAR(g[1], -0.2 * kGravity * 0.05 * std::cos(0.4), 1e-12);
}

TEST(HandIk, ReachesReachableTargetsWithinLimits) {
  const Hand h = LoadHand(kHands + "allegro_right.yaml");
  std::mt19937_64 rng(5);
  int reached = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q_true = RandomQ(h, rng);
    const HandState s = ForwardKinematics(h, q_true);
    std::vector<IkTarget> targets;
    for (const Finger& f : h.fingers) {
      IkTarget t;
      t.link = f.tip_link;
      t.point = f.tip_point;
      t.target = s.link_pose[f.tip_link] * f.tip_point;
      targets.push_back(t);
    }
    const Eigen::VectorXd q0 = 0.5 * (h.LowerLimits() + h.UpperLimits());
    const IkResult r = SolveIk(h, h.base_pose, targets, q0);
    EXPECT_TRUE(((r.q - h.LowerLimits()).array() >= 0).all() && ((h.UpperLimits() - r.q).array() >= 0).all());
    if (r.reached) {
      ++reached;
      EXPECT_LT(r.position_error, 1e-6);
      const HandState sr = ForwardKinematics(h, r.q);
      for (const IkTarget& t : targets) EXPECT_LT((sr.link_pose[t.link] * t.point - t.target).norm(), 1e-6);
    } else {
      EXPECT_FALSE(r.reason.empty());
    }
  }
  // Local minima are possible from one start; the planner restarts. Most must converge.
  EXPECT_GE(reached, 17);
}

TEST(HandIk, TangentAndOffsetTargets) {
  const Hand h = LoadHand(kHands + "paper_hand.yaml");
  // F3's second link tangent to the Case 1 ball at (0.171, 0, 0.072) (metric/spec.md section 7).
  const Eigen::Vector3d center(0.075, 0, 0.1), p(0.171, 0, 0.072);
  const Eigen::Vector3d n = (center - p).normalized();
  IkTarget t;
  t.link = h.LinkIndex("f3_link2");
  t.point = Eigen::Vector3d(0.075, 0, 0);
  t.target = p;
  t.object_normal = n;
  t.tangent = true;
  t.tangent_axis = Eigen::Vector3d::UnitX();
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(16);
  q0[9] = 0.2;
  q0[10] = 1.0;
  const IkResult r = SolveIk(h, h.base_pose, {t}, q0);
  ASSERT_TRUE(r.reached) << r.reason;
  const HandState s = ForwardKinematics(h, r.q);
  EXPECT_LT(std::abs((s.link_pose[t.link].linear() * Eigen::Vector3d::UnitX()).dot(n)), 1e-5);
  // A fingertip sphere of radius 0.01 touching the ball: the tip point 0.01 m outside.
  IkTarget tip;
  tip.link = h.fingers[0].tip_link;
  tip.point = h.fingers[0].tip_point;
  const Eigen::Vector3d ball2(0, 0, 0.1);  // Case 2's ball, F1's contact
  tip.target = Eigen::Vector3d(-0.077, 0, 0.036);
  tip.object_normal = (ball2 - tip.target).normalized();
  tip.offset = 0.01;
  Eigen::VectorXd q1 = Eigen::VectorXd::Zero(16);
  q1.segment<4>(0) << 0, 0.3, 2.0, 1.5;
  const IkResult r1 = SolveIk(h, h.base_pose, {tip}, q1);
  ASSERT_TRUE(r1.reached) << r1.reason;
  const HandState s1 = ForwardKinematics(h, r1.q);
  EXPECT_NEAR(((s1.link_pose[tip.link] * tip.point) - ball2).norm(), (tip.target - ball2).norm() + 0.01, 1e-6);
}

TEST(HandIk, UnreachableTargetIsReportedNotThrown) {
  const Hand h = LoadHand(kHands + "paper_hand.yaml");
  IkTarget t;
  t.link = h.fingers[1].tip_link;
  t.point = h.fingers[1].tip_point;
  t.target = Eigen::Vector3d(1.0, 1.0, 0.5);  // 1.3 m away, the finger is 0.3 m long
  const IkResult r = SolveIk(h, h.base_pose, {t}, Eigen::VectorXd::Zero(16));
  EXPECT_FALSE(r.reached);
  EXPECT_GT(r.position_error, 0.9);
  EXPECT_NE(r.reason.find("link 'f2_link3') out of reach"), std::string::npos) << r.reason;
  EXPECT_THROW(SolveIk(h, h.base_pose, {t}, Eigen::VectorXd::Zero(3)), Error);
}

TEST(HandErrors, OneClearLineEach) {
  // A URDF whose collision mesh is missing.
  const std::string urdf_head = R"(<?xml version="1.0"?><robot name="r"><link name="a"/>)";
  const std::string missing = WriteTemp("missing_mesh.urdf", urdf_head + R"(<link name="b"><collision><geometry>
      <mesh filename="meshes/nothere.obj"/></geometry></collision></link>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)");
  std::string e = ErrorOf(missing);
  EXPECT_NE(e.find("missing_mesh.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("nothere.obj' does not exist"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  // A revolute joint without limits.
  const std::string nolimit = WriteTemp("no_limit.urdf", urdf_head + R"(<link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>)");
  e = ErrorOf(nolimit);
  EXPECT_NE(e.find("no_limit.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("limit"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  // Limits present but lower == upper (what urdfdom reads when lower and upper are left out).
  const std::string nolu = WriteTemp("no_lower_upper.urdf", urdf_head + R"(<link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit effort="1" velocity="1"/></joint></robot>)");
  e = ErrorOf(nolu);
  EXPECT_NE(e.find("joint 'j'"), std::string::npos) << e;
  // A hand naming an unknown actuator.
  std::ifstream in(kHands + "paper_hand.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("actuator: re25_g40}");
  text.replace(at, 19, "actuator: re26_g40}");
  text.replace(text.find("../actuators/"), 13, std::string(TVMMP_SOURCE_DIR) + "/configs/actuators/");
  e = ErrorOf(WriteTemp("unknown_actuator.yaml", text));
  EXPECT_NE(e.find("unknown_actuator.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("joint 'f1_j1' names the unknown actuator 're26_g40' (known: re25_g40)"), std::string::npos) << e;
  // Malformed YAML, a joint without limits in YAML, a link that does not exist.
  e = ErrorOf(WriteTemp("bad.yaml", "format: tvmmp-hand/1\nlinks: [{name: a}\n"));
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
  e = ErrorOf(WriteTemp("nolimits.yaml",
                        "format: tvmmp-hand/1\nlinks: [{name: a}, {name: b}]\n"
                        "joints: [{name: j, type: revolute, parent: a, child: b, axis: [0, 0, 1], "
                        "effort: 1, velocity: 1}]\n"));
  EXPECT_NE(e.find("joints[0] (j): a revolute joint needs limits lower and upper"), std::string::npos) << e;
  e = ErrorOf(WriteTemp("nolink.yaml",
                        "format: tvmmp-hand/1\nlinks: [{name: a}]\n"
                        "joints: [{name: j, type: revolute, parent: a, child: c, axis: [0, 0, 1], "
                        "lower: 0, upper: 1, effort: 1, velocity: 1}]\n"));
  EXPECT_NE(e.find("joints[0] (j).child: 'c' is not in links"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(kHands + "nothere.urdf").find("cannot open"), std::string::npos);
  EXPECT_THROW(Hand().LinkIndex("x"), Error);
}

// A collision mesh scaled flat (a zero factor) or by a factor liburdfdom cannot read is refused
// with the value; a mirroring scale is a real mesh, its triangles turned to face outwards.
TEST(HandErrors, MeshScales) {
  const std::string box = std::string(TVMMP_SOURCE_DIR) + "/meshes/box.obj";
  const auto urdf = [&](const std::string& scale) {
    return R"(<?xml version="1.0"?><robot name="r"><link name="a"/><link name="b"><collision><geometry><mesh filename=")" +
           box + R"(" scale=")" + scale +
           R"("/></geometry></collision></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)";
  };
  std::string e = ErrorOf(WriteTemp("flat_scale.urdf", urdf("0 1 1")));
  EXPECT_NE(e.find("flat_scale.urdf: link 'b' collision: mesh scale [0, 1, 1] is 0 along x (a flat shape)"),
            std::string::npos)
      << e;
  e = ErrorOf(WriteTemp("nan_scale.urdf", urdf("1 nan 1")));
  EXPECT_NE(e.find("nan_scale.urdf: not a valid URDF: Mesh scale"), std::string::npos) << e;
  EXPECT_NE(e.find("[nan]"), std::string::npos) << e;
  e = ErrorOf(WriteTemp("flat_scale.yaml",
                        "format: tvmmp-hand/1\nlinks: [{name: a}, {name: b, collision: [{mesh: {file: " + box +
                            ", scale: [1, 1, 0]}}]}]\njoints: [{name: j, type: revolute, parent: a, child: b, "
                            "axis: [0, 0, 1], lower: 0, upper: 1, effort: 1, velocity: 1}]\n"));
  EXPECT_NE(e.find("mesh scale [1, 1, 0] is 0 along z"), std::string::npos) << e;
  const Hand plain = LoadHand(WriteTemp("plain_scale.urdf", urdf("1 1 1")));
  const Hand mirrored = LoadHand(WriteTemp("mirror_scale.urdf", urdf("-1 1 1")));
  const TriangleMesh& p = plain.links[1].collision[0].shape.mesh;
  const TriangleMesh& m = mirrored.links[1].collision[0].shape.mesh;
  ASSERT_EQ(p.triangles.size(), m.triangles.size());
  // The outward normals of the mirrored mesh are the plain mesh's, mirrored: the enclosed volume
  // stays positive.
  const auto volume = [](const TriangleMesh& t) {
    double v = 0;
    for (const Eigen::Vector3i& f : t.triangles)
      v += t.vertices.col(f[0]).dot(t.vertices.col(f[1]).cross(t.vertices.col(f[2]))) / 6;
    return v;
  };
  EXPECT_GT(volume(p), 0);
  EXPECT_NEAR(volume(m), volume(p), 1e-12);
}

// The position servo's stiffness: the default (largest torque at 0.1 rad), per glob by stiffness
// or by saturation (later entries win), and a line naming the entry for each mistake.
TEST(HandServo, StiffnessFromTheHandFile) {
  const std::string urdf = WriteTemp("two.urdf", R"(<?xml version="1.0"?><robot name="two"><link name="a"/>
      <link name="b"/><link name="c"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="2" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="0.5" velocity="1"/></joint></robot>)");
  const Hand bare = LoadHand(urdf);
  EXPECT_DOUBLE_EQ(bare.ServoStiffness(0), 2.0 / kDefaultServoSaturation);
  EXPECT_DOUBLE_EQ(bare.ServoStiffness(1), 0.5 / kDefaultServoSaturation);
  auto wrap = [&](const std::string& name, const std::string& servo) {
    return WriteTemp(
        name, "format: tvmmp-hand/1\nurdf: " + urdf + "\nfingers: [{name: f, link: c, point: [0.05, 0, 0]}]\n" + servo);
  };
  const Hand h = LoadHand(wrap("servo.yaml", "servo: {\"*\": {saturation: 0.05}, j2: {stiffness: 3.5}}\n"));
  EXPECT_DOUBLE_EQ(h.ServoStiffness(0), 2.0 / 0.05);
  EXPECT_DOUBLE_EQ(h.ServoStiffness(1), 3.5);
  EXPECT_EQ(h.ServoStiffnesses().size(), 2);
  struct Bad {
    std::string servo, says;
  };
  for (const Bad& b :
       std::vector<Bad>{{"servo: {j1: {stiffness: -1}}", "servo.j1.stiffness: -1 must be positive"},
                        {"servo: {j1: {stiffness: .nan}}", "servo.j1.stiffness"},
                        {"servo: {j1: {stiffness: 1, saturation: 0.1}}", "give one of stiffness and saturation"},
                        {"servo: {j1: {}}", "give one of stiffness and saturation"},
                        {"servo: {k*: {stiffness: 1}}", "servo.k*: matches no actuated joint"},
                        {"servo: {j1: {gain: 1}}", "gain"},
                        {"servo: [1, 2]", "servo: expected a map"}}) {
    const std::string e = ErrorOf(wrap("bad_servo.yaml", b.servo + "\n"));
    EXPECT_NE(e.find(b.says), std::string::npos) << b.servo << ": " << e;
    EXPECT_NE(e.find("bad_servo.yaml"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace tvmmp::geometry
