// RequiredFriction (metric/friction_margin.h) on seeded random spatial grasps: the value it
// returns is the holding threshold (it holds a tolerance above, not a tolerance below, checked
// by TVMMP's own LPs at those friction coefficients), 0 exactly when the grasp holds without
// friction, and NaN when even mu_max does not hold.
#include "tvmmp/metric/friction_margin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "metric/test_instances.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

using testing::RandomSpatialGrasp;

// The F and S contacts of the hand at friction mu; whether TVMMP's LPs are feasible.
bool HoldsAt(const GraspSystem& system, double mu, MeasureWorkspace* ws) {
  GraspSystem s = system;
  for (Contact& c : s.contacts) {
    if (!c.environment && (c.state == ContactState::kF || c.state == ContactState::kS)) c.mu = mu;
  }
  s.Finalize();
  const MeasureResult r = ws->Evaluate(s);
  return r.status == LpStatus::kOptimal || r.status == LpStatus::kUnbounded;
}

TEST(RequiredFriction, IsTheHoldingThreshold) {
  std::mt19937 rng(708);
  MeasureWorkspace ws;
  constexpr double kTol = 1e-4;
  int exercised = 0;
  for (int n = 0; n < 30; ++n) {
    const GraspSystem s = RandomSpatialGrasp(rng);
    const double need = RequiredFriction(s, 5.0, kTol);
    if (std::isnan(need)) {
      EXPECT_FALSE(HoldsAt(s, 5.0, &ws)) << "instance " << n;
      continue;
    }
    ASSERT_GE(need, 0.0) << "instance " << n;
    EXPECT_TRUE(HoldsAt(s, need + kTol, &ws)) << "instance " << n << ": needs " << need;
    if (need > 2 * kTol) {
      EXPECT_FALSE(HoldsAt(s, need - 2 * kTol, &ws)) << "instance " << n << ": needs " << need;
      ++exercised;
    }
  }
  EXPECT_GE(exercised, 10);
}

// One fingertip under the ball pushing up can hold its weight alone: no friction needed, and
// the same answer as the LP with pyramids of mu = 0 (which RequiredFriction does not solve:
// such pyramids fold onto their normals and GLPK takes a hundred times longer on them).
TEST(RequiredFriction, ZeroWhenTheGraspHoldsWithoutFriction) {
  std::mt19937 rng(709);
  MeasureWorkspace ws;
  int zero = 0, positive = 0;
  for (int n = 0; n < 10; ++n) {
    GraspSystem s = RandomSpatialGrasp(rng);
    const double before = RequiredFriction(s, 5.0);
    if (!std::isnan(before)) {
      EXPECT_EQ(before == 0.0, HoldsAt(s, 0.0, &ws)) << "instance " << n << ": needs " << before;
      positive += before > 0.0;
    }
    Contact& c = s.contacts[0];
    c.position = s.object_origin - Vector3d(0, 0, 0.05);
    c.normal = Vector3d::UnitZ();
    c.jacobian = MatrixXd::Zero(3, c.jacobian.cols());
    c.jacobian(2, 0) = 0.1;  // a joint that lifts the contact point straight up
    s.Finalize();
    const double need = RequiredFriction(s, 5.0);
    if (std::isnan(need)) continue;
    EXPECT_EQ(need, 0.0) << "instance " << n;
    EXPECT_TRUE(HoldsAt(s, 0.0, &ws)) << "instance " << n;
    ++zero;
  }
  EXPECT_GE(zero, 5);
  EXPECT_GE(positive, 3);
}

// An F-point with mu = 0 pushes along its normal and never pulls (the pyramid's rows alone
// would let it pull): fingertips on top of the ball cannot hold its weight without friction,
// and hold it again from below.
TEST(FrictionlessFPoint, PushesButDoesNotPull) {
  std::mt19937 rng(711);
  MeasureWorkspace ws;
  for (int n = 0; n < 5; ++n) {
    GraspSystem s = RandomSpatialGrasp(rng);
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      Contact& c = s.contacts[i];
      const double az = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(s.contacts.size());
      const Vector3d out = Vector3d(0.3 * std::cos(az), 0.3 * std::sin(az), 1.0).normalized();  // upper cap
      c.position = s.object_origin + 0.05 * out;
      c.normal = -out;
      c.mu = 0.0;
      c.tangents.resize(0, 0);
    }
    s.Finalize();
    EXPECT_EQ(ws.Evaluate(s).status, LpStatus::kInfeasible) << "instance " << n;
    for (Contact& c : s.contacts) {
      c.position = 2.0 * s.object_origin - c.position;  // the mirror image below the centre
      c.normal = -c.normal;
    }
    s.Finalize();
    EXPECT_NE(ws.Evaluate(s).status, LpStatus::kInfeasible) << "instance " << n;
  }
}

TEST(RequiredFriction, NanWhenTheTorquesCannotHold) {
  std::mt19937 rng(710);
  GraspSystem s = RandomSpatialGrasp(rng);
  s.refs = {testing::Vec({0, 0, -1e6, 0, 0, 0})};  // a million newtons
  s.Finalize();
  EXPECT_TRUE(std::isnan(RequiredFriction(s, 5.0)));
}

}  // namespace
}  // namespace tvmmp
