// Properties of TVMMP over seeded random spatial grasps (Ceres-style invariants over many
// random instances). Each test also counts the instances where the property was exercised
// (optimal, finite alpha) and fails if the generator stopped producing them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <thread>

#include "metric/test_instances.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

using testing::RandomGraspOptions;
using testing::RandomSpatialGrasp;
using testing::Vec;

constexpr int kInstances = 60;
constexpr unsigned kSeed = 20081;  // fixed: every failure can be repeated
// LP optima agree to GLPK's feasibility tolerance (1e-7 relative on the data scaled here).
constexpr double kTol = 1e-6;

bool Finite(const MeasureResult& r) { return r.status == LpStatus::kOptimal; }

// More friction at F-points widens every pyramid: the feasible set only grows.
TEST(Property, AlphaNeverDecreasesWithFPointFriction) {
  std::mt19937 rng(kSeed);
  MeasureWorkspace ws;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    RandomGraspOptions o;
    o.mu = 0.2 + 0.3 * std::uniform_real_distribution<double>(0, 1)(rng);
    GraspSystem lo = RandomSpatialGrasp(rng, o);
    GraspSystem hi = lo;
    for (Contact& c : hi.contacts) c.mu *= 1.7;
    const MeasureResult a = ws.Evaluate(lo), b = ws.Evaluate(hi);
    if (a.status == LpStatus::kInfeasible) continue;
    ASSERT_NE(b.status, LpStatus::kInfeasible) << "instance " << n;
    if (Finite(a) && Finite(b)) {
      EXPECT_GE(b.tvmmp, a.tvmmp - kTol * (1 + a.tvmmp)) << "instance " << n;
      ++exercised;
    }
  }
  EXPECT_GE(exercised, kInstances / 2);
}

// An extra REFS vertex is one more wrench to hold: alpha never increases (plain and robust).
TEST(Property, AlphaNeverIncreasesWhenARefsVertexIsAdded) {
  std::mt19937 rng(kSeed + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  MeasureWorkspace ws;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    GraspSystem one = RandomSpatialGrasp(rng);
    GraspSystem two = one;
    two.refs.push_back(
        Vec({0.3 * u(rng), 0.3 * u(rng), -1 + 0.3 * u(rng), 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)}));
    for (bool robust : {false, true}) {
      MeasureOptions opt;
      opt.robust = robust;
      const MeasureResult a = ws.Evaluate(one, opt), b = ws.Evaluate(two, opt);
      if (!Finite(a)) continue;
      if (b.status == LpStatus::kInfeasible) continue;  // alpha "drops" to no solution
      ASSERT_TRUE(Finite(b)) << "instance " << n << ": " << b.reason;
      EXPECT_LE(b.tvmmp, a.tvmmp + kTol * (1 + a.tvmmp)) << "instance " << n;
      ++exercised;
    }
  }
  EXPECT_GE(exercised, kInstances / 2);
}

// With no finger gravity torque, scaling REFS up scales every required torque up: alpha never
// increases (a solution for s w gives one for w by scaling the forces by 1/s).
TEST(Property, AlphaNeverIncreasesWhenRefsIsScaledUp) {
  std::mt19937 rng(kSeed + 2);
  MeasureWorkspace ws;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    RandomGraspOptions o;
    o.gravity_torque = false;
    GraspSystem s = RandomSpatialGrasp(rng, o);
    GraspSystem big = s;
    for (VectorXd& w : big.refs) w *= 2.5;
    const MeasureResult a = ws.Evaluate(s), b = ws.Evaluate(big);
    if (!Finite(a) || b.status == LpStatus::kInfeasible) continue;
    ASSERT_TRUE(Finite(b));
    EXPECT_LE(b.tvmmp, a.tvmmp + kTol * (1 + a.tvmmp)) << "instance " << n;
    if (b.tvmmp < a.tvmmp - 1e-9) ++exercised;  // strictly smaller at least sometimes
  }
  EXPECT_GE(exercised, kInstances / 4);
}

// TVMMP is a property of the grasp, not of the world frame: rotating and translating the whole
// scene (with explicit tangents moved along) leaves every alpha unchanged.
TEST(Property, InvariantUnderRigidMotionOfTheScene) {
  std::mt19937 rng(kSeed + 3);
  std::uniform_real_distribution<double> u(-1, 1);
  MeasureWorkspace ws;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    RandomGraspOptions o;
    o.explicit_tangents = true;
    const GraspSystem s = RandomSpatialGrasp(rng, o);
    const Matrix3d R =
        Eigen::AngleAxisd(M_PI * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Vector3d t(u(rng), u(rng), u(rng));
    const GraspSystem m = testing::Transformed(s, R, t);
    const MeasureResult a = ws.Evaluate(s), b = ws.Evaluate(m);
    ASSERT_EQ(a.status, b.status) << "instance " << n;
    ASSERT_EQ(a.pairs.size(), b.pairs.size());
    for (size_t p = 0; p < a.pairs.size(); ++p) {
      ASSERT_EQ(a.pairs[p].status, b.pairs[p].status) << "instance " << n << " pair " << p;
      if (a.pairs[p].status == LpStatus::kOptimal) {
        EXPECT_NEAR(a.pairs[p].alpha, b.pairs[p].alpha, kTol * (1 + a.pairs[p].alpha));
      }
    }
    exercised += Finite(a);
  }
  EXPECT_GE(exercised, kInstances / 2);
}

// The inscribed pyramid lies inside the circumscribed one.
TEST(Property, InscribedNeverExceedsCircumscribed) {
  std::mt19937 rng(kSeed + 4);
  MeasureWorkspace ws;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    RandomGraspOptions o;
    o.mu = 0.3;
    GraspSystem c = RandomSpatialGrasp(rng, o);
    c.friction_cone_sides = 4 + n % 13;
    GraspSystem i = c;
    i.friction_cone = FrictionCone::kInscribed;
    const MeasureResult a = ws.Evaluate(c), b = ws.Evaluate(i);
    if (b.status == LpStatus::kInfeasible) continue;
    ASSERT_NE(a.status, LpStatus::kInfeasible);
    if (Finite(a) && Finite(b)) {
      EXPECT_LE(b.tvmmp, a.tvmmp + kTol * (1 + a.tvmmp));
      ++exercised;
    }
  }
  EXPECT_GE(exercised, kInstances / 2);
}

// One shared joint motion for all REFS vertices can only do worse; with one vertex it is the
// same problem.
TEST(Property, RobustNeverExceedsMeasureAndEqualsItForOneRefsVertex) {
  std::mt19937 rng(kSeed + 5);
  std::uniform_real_distribution<double> u(-1, 1);
  MeasureWorkspace ws;
  MeasureOptions robust;
  robust.robust = true;
  int exercised = 0;
  for (int n = 0; n < kInstances; ++n) {
    GraspSystem s = RandomSpatialGrasp(rng);
    const MeasureResult a1 = ws.Evaluate(s), b1 = ws.Evaluate(s, robust);
    ASSERT_EQ(a1.status, b1.status);
    if (Finite(a1)) {
      EXPECT_NEAR(a1.tvmmp, b1.tvmmp, kTol * (1 + a1.tvmmp));
    }
    s.refs.push_back(Vec({0.5 * u(rng), 0.5 * u(rng), -0.5, 0, 0, 0}));
    const MeasureResult a = ws.Evaluate(s), b = ws.Evaluate(s, robust);
    if (!Finite(a) || b.status == LpStatus::kInfeasible) continue;
    ASSERT_TRUE(Finite(b));
    EXPECT_LE(b.tvmmp, a.tvmmp + kTol * (1 + a.tvmmp));
    ++exercised;
  }
  EXPECT_GE(exercised, kInstances / 2);
}

// GLPK's exact rational simplex confirms the floating-point optimum on small instances.
TEST(Property, ExactSimplexAgreesWithFloatingPoint) {
  std::mt19937 rng(kSeed + 6);
  MeasureWorkspace fp, ex;
  MeasureOptions exact;
  exact.exact = true;
  int exercised = 0;
  for (int n = 0; n < 12; ++n) {
    RandomGraspOptions o;
    o.fingers = 3;
    o.joints_per_finger = 2;
    GraspSystem s = RandomSpatialGrasp(rng, o);
    s.friction_cone_sides = 6;
    const MeasureResult a = fp.Evaluate(s), b = ex.Evaluate(s, exact);
    ASSERT_EQ(a.status, b.status) << "instance " << n << ": " << b.reason;
    for (size_t p = 0; p < a.pairs.size(); ++p) {
      ASSERT_EQ(a.pairs[p].status, b.pairs[p].status);
      if (a.pairs[p].status == LpStatus::kOptimal) {
        EXPECT_NEAR(a.pairs[p].alpha, b.pairs[p].alpha, 1e-9 * (1 + b.pairs[p].alpha));
        ++exercised;
      }
    }
  }
  EXPECT_GE(exercised, 12);
}

// The workspace reuses its LP across grasps of one structure and still gives the answer of a
// fresh workspace.
TEST(Property, WarmWorkspaceMatchesColdEvaluation) {
  std::mt19937 rng(kSeed + 7);
  MeasureWorkspace warm;
  for (int n = 0; n < 30; ++n) {
    const GraspSystem s = RandomSpatialGrasp(rng);
    const MeasureResult a = warm.Evaluate(s), b = ComputeTvmmp(s);
    ASSERT_EQ(a.status, b.status);
    if (Finite(a)) {
      EXPECT_NEAR(a.tvmmp, b.tvmmp, kTol * (1 + b.tvmmp));
    }
  }
  EXPECT_EQ(warm.rebuilds(), 1);  // one structure: built once, then coefficients only
}

}  // namespace
}  // namespace tvmmp

namespace tvmmp {
namespace {

// One workspace per thread: GLPK's environment is thread-local, so two threads evaluating the
// same grasps concurrently get the single-threaded answers.
TEST(Property, WorkspacesInTwoThreadsAgreeWithOneThread) {
  std::mt19937 rng(kSeed + 8);
  std::vector<GraspSystem> grasps;
  for (int n = 0; n < 20; ++n) grasps.push_back(RandomSpatialGrasp(rng));
  std::vector<double> serial;
  for (const GraspSystem& g : grasps) serial.push_back(ComputeTvmmp(g).tvmmp);
  std::vector<double> a(grasps.size()), b(grasps.size());
  auto run = [&](std::vector<double>* out) {
    MeasureWorkspace ws;
    for (int rep = 0; rep < 5; ++rep) {
      for (size_t i = 0; i < grasps.size(); ++i) (*out)[i] = ws.Evaluate(grasps[i]).tvmmp;
    }
  };
  std::thread t1(run, &a), t2(run, &b);
  t1.join();
  t2.join();
  for (size_t i = 0; i < grasps.size(); ++i) {
    if (std::isnan(serial[i])) {
      EXPECT_TRUE(std::isnan(a[i]) && std::isnan(b[i]));
    } else {
      EXPECT_NEAR(a[i], serial[i], kTol * (1 + serial[i]));
      EXPECT_NEAR(b[i], serial[i], kTol * (1 + serial[i]));
    }
  }
}

}  // namespace
}  // namespace tvmmp
