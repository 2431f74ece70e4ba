// plan-grasp's engine on the shipped hands, objects and tasks: the ball lifts with the paper's
// hand, the Allegro hand lifts the box, and the results hold up against checks the planner does
// not use itself (the analytic sphere, a fresh FCL world, the metric on the exported system).
#include "tvmmp/planner/planner.h"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <thread>

#include "support/temp_dir.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/planner/scoped_setting.h"
#include "tvmmp/planner/servo.h"

namespace tvmmp::planner {
namespace {

const std::string kData = TVMMP_SOURCE_DIR;

geometry::Hand Hand(const std::string& name) { return geometry::LoadHand(kData + "/configs/hands/" + name + ".yaml"); }
ObjectModel Object(const std::string& name) {
  return LoadObject(kData + "/configs/objects/" + name + ".yaml", kData + "/configs/objects");
}
Task TaskNamed(const std::string& name) { return LoadTask(kData + "/configs/tasks/" + name + ".yaml"); }

// Small budgets: the tests run in the sanitizer build too.
PlannerOptions Small(std::uint64_t seed, int candidates) {
  PlannerOptions o;
  o.seed = seed;
  o.search.max_candidates = candidates;
  o.refine.evaluations = 12;
  o.search.library_target = 20;  // a smaller placement library: quicker, the same stages
  o.threads = 2;
  // The outcome must not depend on the machine's speed: a sanitizer build runs these several
  // times slower than the default 60 s budget assumes.
  o.time_limit = 1e4;
  return o;
}

// Signed distance of every collision body of the hand at (q, base) to the object and the table,
// in a collision world built here (not the planner's scene); the smallest of each.
struct Clearance {
  double object = INFINITY, table = INFINITY;
};
Clearance Measure(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                  const ObjectModel& object, const Eigen::Isometry3d& pose, double table_height) {
  geometry::CollisionWorld world;
  const int obj = world.AddMesh(object.mesh, pose);
  const int table = world.AddTable(table_height);
  const geometry::HandState s = geometry::ForwardKinematics(hand, q, base);
  Clearance c;
  for (size_t l = 0; l < hand.links.size(); ++l) {
    for (const geometry::LinkCollision& lc : hand.links[l].collision) {
      const int id = world.AddLink(lc.shape, s.link_pose[l] * lc.origin);
      c.object = std::min(c.object, world.Query(id, obj).distance);
      c.table = std::min(c.table, world.Query(id, table).distance);
    }
  }
  return c;
}

double MinProfile(const PlanResult& r) {
  double m = INFINITY;
  for (const ProfilePoint& p : r.profile) m = std::min(m, p.tvmmp);
  return m;
}

class BallLift : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    hand_ = new geometry::Hand(Hand("paper_hand"));
    ball_ = new ObjectModel(Object("ball"));
    lift_ = new Task(TaskNamed("lift"));
    result_ = new PlanResult(PlanGrasp(*hand_, *ball_, *lift_, Small(7, 400)));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete lift_;
    delete ball_;
    delete hand_;
  }
  static geometry::Hand* hand_;
  static ObjectModel* ball_;
  static Task* lift_;
  static PlanResult* result_;
};
geometry::Hand* BallLift::hand_ = nullptr;
ObjectModel* BallLift::ball_ = nullptr;
Task* BallLift::lift_ = nullptr;
PlanResult* BallLift::result_ = nullptr;

TEST_F(BallLift, FindsAGraspThatHoldsAlongTheLift) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.seed, 7u);
  EXPECT_GT(r.tvmmp, 0.0);
  ASSERT_EQ(r.profile.size(), 11u);  // the start and 10 steps
  EXPECT_DOUBLE_EQ(r.profile.front().s, 0.0);
  EXPECT_DOUBLE_EQ(r.profile.back().s, 1.0);
  EXPECT_EQ(r.min_tvmmp, MinProfile(r));
  EXPECT_EQ(r.tvmmp, r.profile.front().tvmmp);
  EXPECT_EQ(r.q.size(), hand_->num_dofs());
  int counted = r.scored;
  for (const auto& kv : r.rejected) {
    if (IsBeforeScoring(kv.first)) counted += kv.second;
  }
  EXPECT_EQ(counted, r.sampled) << "every sampled candidate is scored or rejected before scoring, with a reason";
}

TEST_F(BallLift, ContactsLieOnTheMeshAndTheSphere) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  // The mesh is inscribed in the sphere of radius 0.1: its faces lie up to `sag` inside it.
  const Eigen::Vector3d centre = r.object_pose.translation();
  double sag = 0.0;
  for (const Eigen::Vector3i& t : ball_->mesh.triangles) {
    const Eigen::Vector3d a = ball_->mesh.vertices.col(t[0]), b = ball_->mesh.vertices.col(t[1]),
                          c = ball_->mesh.vertices.col(t[2]);
    sag = std::max(sag, 0.1 - std::abs((b - a).cross(c - a).normalized().dot(a)));
  }
  ASSERT_LT(sag, 1e-4);
  int fingers = 0;
  for (const PlannedContact& c : r.contacts) {
    const Eigen::Vector3d local = r.object_pose.inverse() * c.position;
    if (c.environment) {
      EXPECT_NEAR(c.position.z(), r.table_height, 1e-4) << "a table D-point is on the table";
      continue;
    }
    ++fingers;
    EXPECT_LT((ball_->surface->Closest(local).position - local).norm(), 1e-4) << c.finger << " is on the mesh";
    EXPECT_NEAR((c.position - centre).norm(), 0.1, sag + 1e-4) << c.finger << " is on the sphere";
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-12);
    EXPECT_GT(c.normal.dot(centre - c.position), 0.99 * (centre - c.position).norm())
        << "the normal points into the ball";
  }
  EXPECT_EQ(fingers, 4);
}

TEST_F(BallLift, NothingPenetratesAtTheGraspOrAlongTheApproach) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  const double tol = geometry::ContactBand{}.penetration_tol;
  const Clearance c = Measure(*hand_, r.q, r.base, *ball_, r.object_pose, r.table_height);
  EXPECT_GE(c.object, -tol);
  EXPECT_GE(c.table, -tol);
  // Independently of FCL: every capsule against the analytic sphere (radius 0.1 plus the mesh's
  // sag, which the planner's mesh lets a link come inside of).
  const geometry::HandState s = geometry::ForwardKinematics(*hand_, r.q, r.base);
  const Eigen::Vector3d centre = r.object_pose.translation();
  for (size_t l = 0; l < hand_->links.size(); ++l) {
    for (const geometry::LinkCollision& lc : hand_->links[l].collision) {
      ASSERT_EQ(lc.shape.type, geometry::LinkShape::Type::kCapsule);
      const Eigen::Isometry3d T = s.link_pose[l] * lc.origin;
      const Eigen::Vector3d p0 = T * Eigen::Vector3d(0, 0, -0.5 * lc.shape.length),
                            p1 = T * Eigen::Vector3d(0, 0, 0.5 * lc.shape.length);
      const double t = std::clamp((centre - p0).dot(p1 - p0) / (p1 - p0).squaredNorm(), 0.0, 1.0);
      const double d = (p0 + t * (p1 - p0) - centre).norm() - 0.1 - lc.shape.radius;
      EXPECT_GE(d, -tol - 2e-5) << hand_->links[l].name;
      EXPECT_GE(std::min(p0.z(), p1.z()) - lc.shape.radius, r.table_height - tol) << hand_->links[l].name;
    }
  }
  ASSERT_GE(r.approach_path.size(), 2u);
  EXPECT_LT((r.approach_path.front() - hand_->open_pose).norm(), 1e-12) << "the approach starts at the open pose";
  EXPECT_LT((r.approach_path.back() - r.q).norm(), 1e-12) << "and ends at the grasp";
  for (const Eigen::VectorXd& q : r.approach_path) {
    const Clearance a = Measure(*hand_, q, r.base, *ball_, r.object_pose, r.table_height);
    EXPECT_GE(a.object, -tol);
    EXPECT_GE(a.table, -tol);
  }
}

TEST_F(BallLift, TheScoredSystemGivesTheReportedTvmmp) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  MeasureWorkspace w;
  MeasureResult m;
  w.Evaluate(r.system, {}, &m);
  ASSERT_EQ(m.status, LpStatus::kOptimal);
  EXPECT_NEAR(m.tvmmp, r.tvmmp, 1e-9 * std::max(1.0, r.tvmmp));
}

// The same run without refinement selects the same grasp: its minimum TVMMP is the refined
// run's starting value, and refinement returns nothing worse.
TEST_F(BallLift, RefinementStartsFromTheSelectedGraspAndIsNotWorse) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.refine_evaluations, 0);
  EXPECT_EQ(r.refine_after, r.min_tvmmp);
  PlannerOptions none = Small(7, 400);
  none.refine.evaluations = 0;
  const PlanResult u = PlanGrasp(*hand_, *ball_, *lift_, none);
  ASSERT_TRUE(u.ok()) << u.reason;
  EXPECT_EQ(u.refine_evaluations, 0);
  EXPECT_NEAR(u.min_tvmmp, r.refine_before, 1e-9);
  EXPECT_GE(r.min_tvmmp, u.min_tvmmp - 1e-9);
}

// Stage durations, measured as consecutive laps of one clock, add up to the total.
TEST_F(BallLift, TimingsAreStageDurationsThatAddUpToTheTotal) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.timings.count("total"));
  double sum = 0.0;
  for (const auto& kv : r.timings) {
    if (kv.first == "total") continue;
    EXPECT_GE(kv.second, 0.0) << kv.first;
    sum += kv.second;
  }
  for (const char* stage :
       {"setup", "placements", "sampling", "local_search", "profile", "approach", "refinement", "result"}) {
    EXPECT_TRUE(r.timings.count(stage)) << stage;
  }
  EXPECT_NEAR(sum, r.timings.at("total"), 0.02 * r.timings.at("total"));
  EXPECT_GE(r.seconds_to_first_valid, 0.0);
  EXPECT_LE(r.seconds_to_first_valid, r.timings.at("total"));
}

TEST_F(BallLift, SameSeedSameResult) {
  const PlanResult again = PlanGrasp(*hand_, *ball_, *lift_, Small(7, 400));
  const PlanResult& r = *result_;
  ASSERT_TRUE(again.ok()) << again.reason;
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(again.q, r.q);
  EXPECT_EQ(again.tvmmp, r.tvmmp);
  EXPECT_EQ(again.min_tvmmp, r.min_tvmmp);
  EXPECT_EQ(again.rejected, r.rejected);
  ASSERT_EQ(again.approach_path.size(), r.approach_path.size());
  for (size_t i = 0; i < r.approach_path.size(); ++i) EXPECT_EQ(again.approach_path[i], r.approach_path[i]);
  PlannerOptions one = Small(7, 400);
  one.threads = 1;
  const PlanResult serial = PlanGrasp(*hand_, *ball_, *lift_, one);
  ASSERT_TRUE(serial.ok()) << serial.reason;
  EXPECT_EQ(serial.q, r.q) << "the thread count does not change the result";
  const PlanResult other = PlanGrasp(*hand_, *ball_, *lift_, Small(8, 400));
  ASSERT_TRUE(other.ok()) << other.reason;
  EXPECT_NE(other.q, r.q) << "another seed, another grasp";
}

TEST_F(BallLift, EvaluatingThePlannedGraspGivesItsResult) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  std::vector<Eigen::Vector3d> points;
  for (const PlannedContact& c : r.contacts) {
    if (!c.environment) points.push_back(c.position);
  }
  const PlanResult e = EvaluateGrasp(*hand_, *ball_, *lift_, r.q, r.base, points);
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_NEAR(e.tvmmp, r.tvmmp, 1e-9);
  EXPECT_NEAR(e.min_tvmmp, r.min_tvmmp, 1e-9);
  ASSERT_EQ(e.profile.size(), r.profile.size());
  // A finger pulled 2 cm off its contact leaves the contact band.
  Eigen::VectorXd q = r.q;
  q[hand_->fingers[0].dofs[1]] -= 0.3;
  const PlanResult off = EvaluateGrasp(*hand_, *ball_, *lift_, q, r.base, points);
  EXPECT_FALSE(off.ok());
  EXPECT_FALSE(off.reason.empty());
  EXPECT_THROW(EvaluateGrasp(*hand_, *ball_, *lift_, r.q.head(3), r.base, points), Error);
  EXPECT_THROW(EvaluateGrasp(*hand_, *ball_, *lift_, r.q, r.base, {points[0]}), Error);
}

// The squeeze targets, checked from outside: a servo of the reported stiffness at the grasp
// pushes with K (q_squeeze - q) = sum J_i^T f_i + g, where the reported holding forces f_i
// balance the weight, lie inside their friction cones and press into the object.
TEST_F(BallLift, SqueezeTargetsPressWithForcesThatHoldTheWeight) {
  const PlanResult& r = *result_;
  ASSERT_TRUE(r.ok()) << r.reason;
  const int n = hand_->num_dofs();
  ASSERT_EQ(r.squeeze.size(), n);
  ASSERT_EQ(r.servo_stiffness.size(), n);
  EXPECT_TRUE((r.servo_stiffness.array() > 0).all());
  const geometry::HandState s = geometry::ForwardKinematics(*hand_, r.q, r.base);
  Eigen::VectorXd tau = geometry::GravityTorque(*hand_, s);
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  const Eigen::Vector3d com = r.object_pose * ball_->properties.center_of_mass;
  int pressing = 0;
  for (const PlannedContact& c : r.contacts) {
    if (c.environment) {
      EXPECT_EQ(c.holding_force.norm(), 0.0) << "the table is gone in the hold";
      continue;
    }
    const int link = hand_->LinkIndex(c.link);
    tau += geometry::PointJacobian(*hand_, s, link, c.position).transpose() * c.holding_force;
    force += c.holding_force;
    moment += (c.position - com).cross(c.holding_force);
    const double fn = c.holding_force.dot(c.normal);
    const double ft = (c.holding_force - fn * c.normal).norm();
    EXPECT_GE(fn, 0.0) << c.finger;
    EXPECT_LE(ft, r.friction * fn + 1e-9) << c.finger;
    pressing += fn > 1e-3;
  }
  EXPECT_GE(pressing, 2);
  const double weight = r.object_mass * geometry::kGravity;
  EXPECT_NEAR(force.x(), 0.0, 1e-6);
  EXPECT_NEAR(force.y(), 0.0, 1e-6);
  EXPECT_NEAR(force.z(), weight, 1e-6);
  EXPECT_LT(moment.norm(), 1e-6);
  const Eigen::VectorXd pushed = r.servo_stiffness.cwiseProduct(r.squeeze - r.q);
  EXPECT_LT((pushed - tau).cwiseAbs().maxCoeff(), 1e-6) << "K (q_squeeze - q) is the holding torque";
  for (int j = 0; j < n; ++j) EXPECT_LE(std::abs(tau[j]), geometry::LargestTorque(hand_->dof(j).range) + 1e-9);
  for (const ProfilePoint& w : r.profile) EXPECT_EQ(w.squeeze.size(), n) << "every waypoint has its targets";
  // The ball's grasp holds with servos half and twice as stiff too; the softer one lets the
  // ball sag more than the stiffer one lifts it (the deflection goes as 1 - 1/scale).
  ASSERT_EQ(r.servo_scales.size(), 2u);
  EXPECT_EQ(r.servo_scales[0].scale, 0.5);
  EXPECT_EQ(r.servo_scales[1].scale, 2.0);
  for (const ServoScaleCheck& c : r.servo_scales) {
    EXPECT_TRUE(c.holds) << c.scale;
    EXPECT_GT(c.displacement, 0.0);
    EXPECT_LT(c.displacement, 0.01);
  }
  EXPECT_NEAR(r.servo_scales[0].displacement, 2.0 * r.servo_scales[1].displacement,
              0.2 * r.servo_scales[1].displacement);
  EXPECT_EQ(r.profile.front().squeeze, r.squeeze);
  ASSERT_FALSE(r.approach_path.empty()) << "the pre-grasp is the approach's start";
  EXPECT_EQ(r.approach_path.back(), r.q);
  // The fingers come in together (each along its own planned path), so that none pushes the
  // resting ball alone: some step of the approach moves several fingers.
  int together = 0;
  for (size_t k = 0; k + 1 < r.approach_path.size(); ++k) {
    int moving = 0;
    for (const geometry::Finger& f : hand_->fingers) {
      bool moved = false;
      for (int d : f.own_dofs) moved = moved || r.approach_path[k + 1][d] != r.approach_path[k][d];
      moving += moved;
    }
    together += moving >= 2;
  }
  EXPECT_GT(together, 0);
}

// The holding LP on its own: two opposed frictional fingers hold a weight between them; one
// frictionless finger from the side cannot; a torque bound that leaves no room is infeasible.
TEST(HoldingForces, OpposedFingersHoldAndOneSideFingerCannot) {
  auto finger = [](const Eigen::Vector3d& p, const Eigen::Vector3d& n, double mu) {
    HoldingContact c;
    c.point = p;
    c.normal = n;
    c.mu = mu;
    c.jacobian = Eigen::MatrixXd::Identity(3, 3);  // a Cartesian finger
    return c;
  };
  Eigen::Matrix<double, 6, 1> load = Eigen::Matrix<double, 6, 1>::Zero();
  load[2] = -1.0;  // 1 N down at the origin
  const std::vector<HoldingContact> pair = {finger({-0.05, 0, 0}, {1, 0, 0}, 0.5),
                                            finger({0.05, 0, 0}, {-1, 0, 0}, 0.5)};
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(6), big = Eigen::VectorXd::Constant(6, 10.0);
  std::vector<HoldingContact> two = pair;
  two[0].jacobian = Eigen::MatrixXd::Zero(3, 6);
  two[0].jacobian.leftCols(3).setIdentity();
  two[1].jacobian = Eigen::MatrixXd::Zero(3, 6);
  two[1].jacobian.rightCols(3).setIdentity();
  const HoldingForces h = SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -big, big);
  ASSERT_TRUE(h.ok);
  EXPECT_NEAR((h.forces[0] + h.forces[1]).z(), 1.0, 1e-9);
  for (int i = 0; i < 2; ++i) {
    const double fn = h.forces[i].dot(two[i].normal);
    EXPECT_GT(fn, 0.0);
    EXPECT_LT((h.forces[i] - fn * two[i].normal).norm(), 0.5 * fn);
    EXPECT_LE(h.torque.cwiseAbs().maxCoeff(), 10.0 + 1e-9);
  }
  EXPECT_GT(h.margin, 0.0);
  // Squeezing harder is allowed up to the torque bound: the margin grows with it.
  const HoldingForces weak = SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -big / 4, big / 4);
  ASSERT_TRUE(weak.ok);
  EXPECT_LT(weak.margin, h.margin);
  const std::vector<HoldingContact> side = {finger({-0.05, 0, 0}, {1, 0, 0}, 0.0)};
  EXPECT_FALSE(
      SolveHoldingForces(side, Eigen::Vector3d::Zero(), load, Eigen::VectorXd::Zero(3), -big.head(3), big.head(3)).ok);
  const Eigen::VectorXd tiny = Eigen::VectorXd::Constant(6, 0.1);
  EXPECT_FALSE(SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -tiny, tiny).ok)
      << "0.1 N cannot lift 1 N at mu 0.5";
}

// Three fingers of three joints each (random Jacobians, stiffnesses and link gravity) hold a
// 1 N weight. ForcesAtServoScale is checked against the model it states: at stiffness alpha K
// the joints balance alpha K (K^-1 (J^T f + g) - dq) = J^T f' + g, the fingertips move with the
// object up to the pads' compliance (J dq = G^T dx + c (f' - f)), and the object is in
// equilibrium (G f' = -load). A softer servo lets the object sag under its weight, a stiffer
// one lifts it back; at alpha = 1 nothing moves.
TEST(HoldingForces, ServoScaleModelSatisfiesItsEquations) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 9;
  const Eigen::Vector3d p_O(0.01, -0.02, 0.03);
  Eigen::Matrix<double, 6, 1> load = Eigen::Matrix<double, 6, 1>::Zero();
  load[2] = -1.0;
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<HoldingContact> c(3);
    for (int i = 0; i < 3; ++i) {
      const double a = 2.0 * M_PI * i / 3.0 + 0.2 * u(rng);
      c[i].normal = -Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      c[i].point = p_O - 0.04 * c[i].normal + Eigen::Vector3d(0, 0, 0.01 * u(rng));
      c[i].mu = 0.8;
      c[i].jacobian = Eigen::MatrixXd::Zero(3, n);
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) c[i].jacobian(r, 3 * i + k) = 0.05 * u(rng) + (r == k ? 0.08 : 0.0);
    }
    Eigen::VectorXd K(n), g(n);
    for (int j = 0; j < n; ++j) {
      K[j] = 5.0 + 4.0 * u(rng);
      g[j] = 0.01 * u(rng);
    }
    const Eigen::VectorXd lim = Eigen::VectorXd::Constant(n, 5.0);
    const HoldingForces h = SolveHoldingForces(c, p_O, load, g, -lim, lim);
    ASSERT_TRUE(h.ok);
    Eigen::VectorXd f(9);
    for (int i = 0; i < 3; ++i) f.segment<3>(3 * i) = h.forces[i];
    Eigen::MatrixXd J(9, n), G = Eigen::MatrixXd::Zero(6, 9);
    for (int i = 0; i < 3; ++i) {
      J.middleRows(3 * i, 3) = c[i].jacobian;
      const Eigen::Vector3d r = c[i].point - p_O;
      G.block<3, 3>(0, 3 * i).setIdentity();
      G.block<3, 3>(3, 3 * i) << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    }
    const double pad = 0.01, cpad = pad * (J * K.cwiseInverse().asDiagonal() * J.transpose()).trace() / 9.0;
    for (double alpha : {0.5, 1.0, 2.0}) {
      const ScaledForces m = ForcesAtServoScale(c, p_O, load, g, K, alpha, pad);
      const Eigen::VectorXd fa = m.M * f + m.b, dx = m.D * f + m.d;
      EXPECT_LT((G * fa + load).norm(), 1e-9) << "equilibrium at alpha " << alpha;
      const Eigen::VectorXd dq = K.cwiseInverse().cwiseProduct(J.transpose() * f + g) -
                                 (alpha * K).cwiseInverse().cwiseProduct(J.transpose() * fa + g);
      EXPECT_LT((J * dq - G.transpose() * dx - cpad * (fa - f)).norm(), 1e-9) << "fingertips move with the object";
      if (alpha == 1.0) {
        EXPECT_LT((fa - f).norm(), 1e-9);
        EXPECT_LT(dx.norm(), 1e-12);
      } else {
        EXPECT_GT(dx.norm(), 1e-6);
        EXPECT_EQ(dx[2] < 0.0, alpha < 1.0) << "a softer servo lets the weight pull the object down";
      }
    }
  }
  EXPECT_THROW(ForcesAtServoScale({}, p_O, load, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 0.5, 0.01), Error);
}

// With a servo model the holding forces hold at every scale asked for, not only at K; with
// torques too tight for the doubled servo the robust problem has no solution while the
// nominal one still has.
TEST(HoldingForces, RobustToServoScaleWhereTheTorquesAllow) {
  auto finger = [](const Eigen::Vector3d& p, const Eigen::Vector3d& n, int first) {
    HoldingContact c;
    c.point = p;
    c.normal = n;
    c.mu = 0.5;
    c.jacobian = Eigen::MatrixXd::Zero(3, 6);
    c.jacobian.middleCols(first, 3) = 0.1 * Eigen::Matrix3d::Identity();  // 0.1 m levers
    return c;
  };
  const std::vector<HoldingContact> two = {finger({-0.05, 0, 0}, {1, 0, 0}, 0), finger({0.05, 0, 0}, {-1, 0, 0}, 3)};
  Eigen::Matrix<double, 6, 1> load = Eigen::Matrix<double, 6, 1>::Zero();
  load[2] = -1.0;
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(6), lim = Eigen::VectorXd::Constant(6, 1.0),
                        K = Eigen::VectorXd::Constant(6, 10.0);
  const ServoModel servo{K, {0.5, 2.0}, -lim, lim};
  const HoldingForces h = SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -lim / 2, lim / 2, 8, &servo);
  ASSERT_TRUE(h.ok);
  EXPECT_EQ(h.robust_scales, servo.scales);
  Eigen::VectorXd f(6);
  for (int i = 0; i < 2; ++i) f.segment<3>(3 * i) = h.forces[i];
  for (double alpha : servo.scales) {
    const ScaledForces m = ForcesAtServoScale(two, Eigen::Vector3d::Zero(), load, g, K, alpha, servo.pad_compliance);
    const Eigen::VectorXd fa = m.M * f + m.b;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d fi = fa.segment<3>(3 * i);
      const double fn = fi.dot(two[i].normal);
      EXPECT_GT(fn, 0.0);
      EXPECT_LE((fi - fn * two[i].normal).norm(), 0.5 * fn) << "inside the cone at alpha " << alpha;
    }
    EXPECT_LE((0.1 * fa).cwiseAbs().maxCoeff(), 1.0 + 1e-9) << "torques within the limits at alpha " << alpha;
  }
  // The nominal forces need 0.1 x (1 N / (2 mu)) = 0.1 N m of squeeze per finger; at half the
  // stiffness twice that must be planned, and the doubled servo then pushes 0.4 N m: more than
  // a 0.3 N m limit.
  const Eigen::VectorXd tight = Eigen::VectorXd::Constant(6, 0.3);
  const ServoModel strict{K, {0.5, 2.0}, -tight, tight};
  EXPECT_TRUE(SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -tight, tight).ok);
  EXPECT_FALSE(SolveHoldingForces(two, Eigen::Vector3d::Zero(), load, g, -tight, tight, 8, &strict).ok);
  std::vector<HoldingContact> slippery = two;
  slippery[0].mu = 0.0;
  EXPECT_THROW(SolveHoldingForces(slippery, Eigen::Vector3d::Zero(), load, g, -lim, lim, 8, &servo), Error)
      << "the model needs sticking contacts";
}

// ScopedSetting: nested and concurrent holders apply the value once and restore the caller's
// when the last one ends.
struct FakeSetting {
  using Value = int;
  static inline int value = 7, sets = 0;
  static Value Get() { return value; }
  static void Set(Value v) {
    value = v;
    ++sets;
  }
};
TEST(ScopedSetting, TheLastHolderRestoresTheCallersValue) {
  {
    const ScopedSetting<FakeSetting> a(1);
    EXPECT_EQ(FakeSetting::value, 1);
    {
      const ScopedSetting<FakeSetting> b(1);
      EXPECT_EQ(FakeSetting::value, 1);
    }
    EXPECT_EQ(FakeSetting::value, 1) << "a still holds it";
  }
  EXPECT_EQ(FakeSetting::value, 7);
  EXPECT_EQ(FakeSetting::sets, 2);
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t) {
    pool.emplace_back([] {
      for (int k = 0; k < 100; ++k) const ScopedSetting<FakeSetting> s(3);
    });
  }
  for (std::thread& t : pool) t.join();
  EXPECT_EQ(FakeSetting::value, 7);
}

TEST(Planner, AllegroHandLiftsTheBoxFromAbove) {
  const geometry::Hand hand = Hand("allegro_right");
  const ObjectModel box = Object("box");
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const PlanResult r = PlanGrasp(hand, box, TaskNamed("lift"), Small(1, 1500));
  EXPECT_EQ(ompl::msg::getLogLevel(), ompl::msg::LOG_WARN) << "the caller's OMPL log level is put back";
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_GT(r.min_tvmmp, 0.0);
  EXPECT_EQ(r.min_tvmmp, MinProfile(r));
  EXPECT_GE(r.refine_after, r.refine_before);
  EXPECT_GT(r.base.translation().z(), r.table_height) << "the wrist is above the table";
  const double tol = geometry::ContactBand{}.penetration_tol;
  const Clearance c = Measure(hand, r.q, r.base, box, r.object_pose, r.table_height);
  EXPECT_GE(c.object, -tol);
  EXPECT_GE(c.table, -tol);
  for (const PlannedContact& pc : r.contacts) {
    if (pc.environment) continue;
    const Eigen::Vector3d local = r.object_pose.inverse() * pc.position;
    EXPECT_LT((box.surface->Closest(local).position - local).norm(), 1e-4) << pc.finger;
  }
  // The approach moves the wrist in from away from the object.
  ASSERT_EQ(r.approach_base.size(), r.approach_path.size());
  ASSERT_GE(r.approach_path.size(), 2u);
  EXPECT_GT((r.approach_base.front().translation() - r.approach_base.back().translation()).norm(), 0.05);
}

// The coupled hand's fingers move on a curve each (two motors, three joints). Proposed whole,
// each finger pre-shaped around the object and closing towards its axis, they grasp the YCB
// apple from around it, with no finger-by-finger candidate at all.
TEST(Planner, WholeGraspProposalsAloneGraspTheAppleWithTheCoupledHand) {
  const geometry::Hand hand = Hand("coupled_hand");
  const ObjectModel apple = Object("ycb_apple");
  PlannerOptions o = Small(1, 0);
  o.search.whole_candidates = 300;
  o.search.extra_batches = 0;
  const PlanResult r = PlanGrasp(hand, apple, TaskNamed("lift"), o);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.sampled, 300);
  EXPECT_EQ(r.whole_sampled, 300);
  EXPECT_GT(r.whole_valid, 0);
  const double tol = geometry::ContactBand{}.penetration_tol;
  const Clearance c = Measure(hand, r.q, r.base, apple, r.object_pose, r.table_height);
  EXPECT_GE(c.object, -tol);
  EXPECT_GE(c.table, -tol);
  int fingers = 0;
  for (const PlannedContact& pc : r.contacts) fingers += !pc.environment;
  EXPECT_EQ(fingers, 3);
}

// When every candidate that touches with all its fingertips cannot hold, the reason says what
// limits it: the friction the best of them would need (the coupled hand's fingers, 0.14 m
// long with 1.05 N m motors, on the 0.168 kg box at mu 0.5 / 1.5).
TEST(Planner, ANoGraspReasonNamesWhatLimitsTheHold) {
  PlannerOptions o = Small(1, 300);
  o.search.whole_candidates = 100;
  o.search.rescue_candidates = 200;
  const PlanResult r = PlanGrasp(Hand("coupled_hand"), Object("box"), TaskNamed("lift"), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.reason.find("that touch with every fingertip"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.reason.find("would need friction") != std::string::npos ||
              r.reason.find("operating ranges") != std::string::npos)
      << r.reason;
  // Too few valid candidates: the search sampled its 3 extra batches before giving up, then,
  // none valid, the rescue batch of whole proposals (the coupled hand's fingers stand).
  EXPECT_EQ(r.sampled, 300 + 100 + 3 * 300 + 200);
  EXPECT_GE(r.whole_sampled, 100 + 200);
  o.search.rescue_candidates = 0;
  EXPECT_EQ(PlanGrasp(Hand("coupled_hand"), Object("box"), TaskNamed("lift"), o).sampled, 300 + 100 + 3 * 300);
}

TEST(Planner, AnObjectOutOfReachIsReportedAsUnreachable) {
  test::TempDir tmp;
  const std::string task =
      tmp.File("far.yaml",
               "format: tvmmp-task/1\nname: far\nobject: {xy: [1.0, 0], yaw: 0}\nrefs: {weight: true}\n"
               "rvds: [[0, 0, 1, 0, 0, 0]]\ntrajectory: {translation: [0, 0, 0.05], steps: 2}\n");
  const PlanResult r = PlanGrasp(Hand("paper_hand"), Object("ball"), LoadTask(task), Small(1, 50));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == planner::PlanStatus::kUnreachable);
  EXPECT_NE(r.reason.find("cannot reach"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("paper_hand"), std::string::npos) << r.reason;
}

// An error inside the planner's worker threads (here: the weight of a 1e308 kg object is not
// finite, which the grasp system refuses) reaches the caller as an Error; it used to leave its
// thread and terminate the process.
TEST(Planner, AnErrorInAWorkerThreadReachesTheCaller) {
  test::TempDir tmp;
  const std::string cfg = tmp.File(
      "heavy.yaml", "format: tvmmp-object/1\nmesh: " + kData + "/meshes/box.obj\nmass: 1.0e308\nfriction: 0.5\n");
  // The loader refuses such a mass, naming the file and the field...
  try {
    (void)LoadObject(cfg, kData + "/configs/objects");
    ADD_FAILURE() << "a 1e308 kg object was loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("heavy.yaml: mass: 1e+308 kg"), std::string::npos) << e.what();
  }
  // ... and one built in code fails inside the workers (its weight overflows the instance's
  // checks there): the error reaches the caller instead of ending the process.
  ObjectModel heavy = Object("box");
  heavy.mass = 1.0e308;
  const geometry::Hand hand = Hand("paper_hand");
  const Task lift = TaskNamed("lift");
  EXPECT_THROW(PlanGrasp(hand, heavy, lift, Small(1, 50)), Error);
}

// Options are checked by the library: out-of-range values are one-line errors naming the option.
TEST(Planner, InvalidOptionsAreErrorsNamingTheOption) {
  const geometry::Hand hand = Hand("paper_hand");
  const ObjectModel ball = Object("ball");
  const Task lift = TaskNamed("lift");
  auto message = [&](const PlannerOptions& o) {
    try {
      PlanGrasp(hand, ball, lift, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlannerOptions o = Small(1, 10);
  o.search.max_candidates = -1;
  EXPECT_NE(message(o).find("search.max_candidates = -1"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.refine.step = std::nan("");
  EXPECT_NE(message(o).find("refine.step"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.contact.friction_safety = 0.5;
  EXPECT_NE(message(o).find("contact.friction_safety = 0.5"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.refine.ascent_steps = -1;
  EXPECT_NE(message(o).find("refine.ascent_steps = -1"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.search.whole_candidates = -1;
  EXPECT_NE(message(o).find("search.whole_candidates = -1"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.search.rescue_candidates = -1;
  EXPECT_NE(message(o).find("search.rescue_candidates = -1"), std::string::npos) << message(o);
  o = Small(1, 10);
  o.time_limit = 0.0;
  EXPECT_NE(message(o).find("time_limit"), std::string::npos) << message(o);
  std::string why;
  EXPECT_TRUE(PlannerOptions{}.IsValid(&why)) << why;
  // Every rejection has its own JSON key.
  std::set<std::string> keys;
  for (int k = 0; k <= static_cast<int>(Rejection::kSimulationFailed); ++k)
    keys.insert(ToString(static_cast<Rejection>(k)));
  EXPECT_EQ(keys.size(), static_cast<size_t>(Rejection::kSimulationFailed) + 1);
  EXPECT_EQ(keys.count("unknown"), 0u);
}

TEST(Planner, BadNamesAndFilesAreOneLineErrors) {
  try {
    ResolveNamed("juggle", kData + "/configs/tasks", "task");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown task 'juggle'"), std::string::npos) << m;
    EXPECT_NE(m.find("lift"), std::string::npos) << "it lists the known tasks: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  test::TempDir tmp;
  const std::string cfg = tmp.File("ghost.yaml", "format: tvmmp-object/1\nmesh: ghost.obj\nmass: 0.1\nfriction: 0.5\n");
  try {
    LoadObject(cfg);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ghost.obj"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(Task, SlidingFingersSlipAlongTheTrajectory) {
  test::TempDir tmp;
  const std::string head = "format: tvmmp-task/1\nrefs: {weight: true}\nrvds: [[0, 0, 1, 0, 0, 0]]\n";
  const Task t =
      LoadTask(tmp.File("s.yaml", head + "trajectory: {translation: [0, 0, 0.05], rotation_z: 0.5, steps: 4}\n"
                                         "contacts: {default: F, fingers: {f2: S}}\n"));
  EXPECT_EQ(t.StateOf("f2"), ContactState::kS);
  EXPECT_EQ(t.StateOf("f1"), ContactState::kF);
  EXPECT_EQ(t.IntendedTwist(), (VectorXd(6) << 0, 0, 0.05, 0, 0, 0.5).finished());
  const std::string still = tmp.File("still.yaml", head + "contacts: {fingers: {f2: S}}\n");
  try {
    LoadTask(still);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(still + ": contacts.fingers.f2", 0), 0u) << m;
    EXPECT_NE(m.find("does not move"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace tvmmp::planner
