// Analytic cases worked out by hand (issue: measure, tests a-c).
#include <gtest/gtest.h>

#include <cmath>

#include "metric/test_instances.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

using testing::BoxRange;
using testing::Vec;

// Planar 2R finger: tip position and 2x2 Jacobian.
struct TwoLink {
  Vector2d base;
  double l1, l2, q1, q2;
  Vector2d Tip() const {
    return base + Vector2d(l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l1 * std::sin(q1) + l2 * std::sin(q1 + q2));
  }
  Eigen::Matrix2d Jacobian() const {
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const double s12 = std::sin(q1 + q2), c12 = std::cos(q1 + q2);
    Eigen::Matrix2d j;
    j << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
    return j;
  }
};

// (a) Planar two-finger grasp, each finger 2R with its F-point at the tip, box range
// |qdot| <= w, no load: J_i qdot_i = G_i^T rdot gives qdot = K rdot with
// K = [J1^-1 G1^T; J2^-1 G2^T], so alpha = w / ||K rhat||_inf.
TEST(Analytic, PlanarTwoFingerBoxRange) {
  const double w = 3.0;
  const TwoLink f1{{-0.2, -0.1}, 0.1, 0.08, 0.6, 0.9};
  const TwoLink f2{{0.2, -0.1}, 0.1, 0.08, 2.5, -0.9};
  GraspSystem s;
  s.dimension = 2;
  s.object_origin = Vec({0.0, 0.02});
  s.ranges = {BoxRange(5.0, w)};
  s.range_names = {"box"};
  for (int j = 0; j < 4; ++j) s.joints.push_back({"j" + std::to_string(j), 0, 0.0});
  const TwoLink* fingers[2] = {&f1, &f2};
  Eigen::Matrix<double, 4, 3> K;
  for (int i = 0; i < 2; ++i) {
    Contact c;
    c.name = "tip" + std::to_string(i);
    c.state = ContactState::kF;
    c.position = fingers[i]->Tip();
    c.normal = (s.object_origin - c.position).normalized();
    c.mu = 0.5;
    c.jacobian = MatrixXd::Zero(2, 4);
    c.jacobian.block<2, 2>(0, 2 * i) = fingers[i]->Jacobian();
    const MatrixXd G = GraspBlock(c.position, s.object_origin);
    K.block<2, 3>(2 * i, 0) = fingers[i]->Jacobian().inverse() * G.transpose();
    s.contacts.push_back(c);
  }
  s.refs = {Vec({0, 0, 0})};
  s.rvds = {Vec({1, 0, 0}), Vec({0, 1, 0}), Vec({0, 0, 1}), Vec({-1, 2, 0.5}), Vec({0, 0, 0})};
  s.Finalize();
  const MeasureResult r = ComputeTvmmp(s);
  ASSERT_EQ(r.status, LpStatus::kOptimal) << r.reason;
  ASSERT_EQ(r.pairs.size(), 4u);  // the zero vertex has no pair
  double expected_min = INFINITY;
  for (const PairResult& p : r.pairs) {
    const Eigen::Vector3d rhat = s.rvds[p.rvds];
    const double expected = w / (K * rhat).cwiseAbs().maxCoeff();
    EXPECT_EQ(p.status, LpStatus::kOptimal);
    EXPECT_NEAR(p.alpha, expected, 1e-9 * expected) << "rvds " << p.rvds;
    expected_min = std::min(expected_min, expected);
    // Remark 4: the distribution vertex is alpha * rhat.
    EXPECT_TRUE(r.distribution[p.rvds].isApprox(expected * s.rvds[p.rvds], 1e-9));
  }
  EXPECT_NEAR(r.tvmmp, expected_min, 1e-9 * expected_min);
  EXPECT_TRUE(r.distribution[4].isZero(0.0));
}

// (b) An object lifted by a prismatic joint through an F-point below its origin, triangular
// range (0,0), (t0,0), (0,w0), load mg: tau = mg, so qdot_max <= w0 (1 - mg / t0).
GraspSystem PrismaticLift(double mg, double t0, double w0) {
  GraspSystem s;
  s.dimension = 3;
  s.object_origin = Vec({0, 0, 0.1});
  s.ranges = {OperatingRange::Uniform({{0, 0}, {t0, 0}, {0, w0}})};
  s.range_names = {"triangle"};
  s.joints = {{"lift", 0, 0.0}};
  Contact c;
  c.name = "pad";
  c.state = ContactState::kF;
  c.position = Vec({0, 0, 0.05});
  c.normal = Vec({0, 0, 1});
  c.mu = 0.5;
  c.jacobian = MatrixXd::Zero(3, 1);
  c.jacobian(2, 0) = 1.0;
  s.contacts = {c};
  s.refs = {Vec({0, 0, -mg, 0, 0, 0})};
  s.rvds = {Vec({0, 0, 1, 0, 0, 0})};
  s.Finalize();
  return s;
}

TEST(Analytic, PrismaticLiftTriangularRange) {
  const double t0 = 4.0, w0 = 0.5;
  for (double mg : {0.0, 1.0, 2.5, 3.9}) {
    const MeasureResult r = ComputeTvmmp(PrismaticLift(mg, t0, w0));
    ASSERT_EQ(r.status, LpStatus::kOptimal) << "mg " << mg << ": " << r.reason;
    EXPECT_NEAR(r.tvmmp, w0 * (1.0 - mg / t0), 1e-9) << "mg " << mg;
  }
}

TEST(Analytic, PrismaticLiftTooHeavyIsInfeasible) {
  const MeasureResult r = ComputeTvmmp(PrismaticLift(4.5, 4.0, 0.5));
  EXPECT_EQ(r.status, LpStatus::kInfeasible);
  EXPECT_EQ(r.failed_refs, 0);
  EXPECT_EQ(r.pairs.at(0).status, LpStatus::kInfeasible);
  EXPECT_NE(r.reason.find("REFS vertex 0"), std::string::npos) << r.reason;
  EXPECT_TRUE(std::isnan(r.tvmmp));
}

// (c) A D-point table contact forbids moving down (alpha 0), allows moving up; a rotation about
// the vertical through the pad is not limited by the hand (unbounded).
TEST(Analytic, TableDPointAndFreeRotation) {
  GraspSystem s = PrismaticLift(1.0, 4.0, 0.5);
  Contact table;
  table.name = "table";
  table.state = ContactState::kD;
  table.position = Vec({0.03, 0, 0.0});
  table.normal = Vec({0, 0, 1});
  table.environment = true;
  s.contacts.push_back(table);
  s.rvds = {Vec({0, 0, -1, 0, 0, 0}), Vec({0, 0, 1, 0, 0, 0}), Vec({0, 0, 0, 0, 0, 1})};
  s.Finalize();
  const MeasureResult r = ComputeTvmmp(s);
  ASSERT_EQ(r.pairs.size(), 3u);
  EXPECT_EQ(r.pairs[0].status, LpStatus::kOptimal);
  EXPECT_NEAR(r.pairs[0].alpha, 0.0, 1e-12);
  EXPECT_EQ(r.pairs[1].status, LpStatus::kOptimal);
  EXPECT_NEAR(r.pairs[1].alpha, 0.5 * (1.0 - 1.0 / 4.0), 1e-9);
  EXPECT_EQ(r.pairs[2].status, LpStatus::kUnbounded);
  EXPECT_TRUE(std::isinf(r.pairs[2].alpha));
  EXPECT_EQ(r.status, LpStatus::kOptimal);
  EXPECT_NEAR(r.tvmmp, 0.0, 1e-12);
  EXPECT_EQ(r.binding_rvds, 0);

  // Only the free rotation asked for: the whole measure is unbounded.
  s.rvds = {Vec({0, 0, 0, 0, 0, 1})};
  const MeasureResult u = ComputeTvmmp(s);
  EXPECT_EQ(u.status, LpStatus::kUnbounded);
  EXPECT_TRUE(std::isinf(u.tvmmp));
}

// Per-quadrant ranges: a motor that brakes harder than it drives. Lowering a load (qdot < 0
// while tau > 0 holds it up) uses the pm polygon.
TEST(Analytic, BrakingQuadrantLimitsLowering) {
  GraspSystem s = PrismaticLift(2.0, 4.0, 0.5);
  s.ranges = {OperatingRange::PerQuadrant(
      {OperatingRange::Polygon{{0, 0}, {4, 0}, {0, 0.5}}, OperatingRange::Polygon{{0, 0}, {8, 0}, {0, 0.5}},
       OperatingRange::Polygon{{0, 0}, {8, 0}, {0, 0.5}}, OperatingRange::Polygon{{0, 0}, {4, 0}, {0, 0.5}}})};
  s.rvds = {Vec({0, 0, 1, 0, 0, 0}), Vec({0, 0, -1, 0, 0, 0})};
  s.Finalize();
  const MeasureResult r = ComputeTvmmp(s);
  ASSERT_EQ(r.status, LpStatus::kOptimal);
  EXPECT_NEAR(r.pairs[0].alpha, 0.5 * (1 - 2.0 / 4.0), 1e-9);  // lifting: motoring, pp
  EXPECT_NEAR(r.pairs[1].alpha, 0.5 * (1 - 2.0 / 8.0), 1e-9);  // lowering: braking, pm
}

// S-point: the slip speed rho couples sliding and the object's motion; kinetic friction is a
// fixed fraction mu of the normal force against the slip.
TEST(Analytic, SlidingPadPushedAlongTable) {
  // A box pushed along +x on a table (S-point, environment) by a prismatic joint along x
  // through an N-point on its side. Friction on the object: -mu * lambda_table along +x.
  GraspSystem s;
  s.dimension = 3;
  s.object_origin = Vec({0, 0, 0.05});
  const double t0 = 4.0, w0 = 0.5, mg = 2.0, mu = 0.25;
  s.ranges = {OperatingRange::Uniform({{0, 0}, {t0, 0}, {0, w0}})};
  s.range_names = {"triangle"};
  s.joints = {{"push", 0, 0.0}};
  Contact pusher;
  pusher.name = "pusher";
  pusher.state = ContactState::kN;
  pusher.position = Vec({-0.05, 0, 0.05});
  pusher.normal = Vec({1, 0, 0});
  pusher.jacobian = MatrixXd::Zero(3, 1);
  pusher.jacobian(0, 0) = 1.0;
  Contact table;
  table.name = "table";
  table.state = ContactState::kS;
  table.position = Vec({0, 0, 0});
  table.normal = Vec({0, 0, 1});
  table.mu = mu;
  table.environment = true;
  table.slip = Vec({1, 0, 0});
  s.contacts = {pusher, table};
  // The push acts at the height of the origin and friction at the table: balance the moment
  // with a pure-force REFS here by placing the weight's line through the table contact.
  s.refs = {Vec({0, 0, -mg, 0, -mu * mg * 0.05, 0})};
  s.rvds = {Vec({1, 0, 0, 0, 0, 0})};
  s.Finalize();
  const MeasureResult r = ComputeTvmmp(s);
  ASSERT_EQ(r.status, LpStatus::kOptimal) << r.reason;
  // Pushing force mu mg needs torque mu mg on the prismatic joint.
  EXPECT_NEAR(r.tvmmp, w0 * (1.0 - mu * mg / t0), 1e-9);
}

}  // namespace
}  // namespace tvmmp
