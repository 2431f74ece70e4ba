// TVMMP's first-order sensitivity (the binding LP's Lagrangian, envelope theorem) against
// central finite differences of the measure itself on seeded random grasps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "test_instances.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

using testing::RandomGraspOptions;
using testing::RandomSpatialGrasp;

// A smooth path through the system's data: every position, Jacobian, gravity torque and REFS
// vertex moves linearly in t, every normal turns (renormalised) towards a random direction.
struct DataPath {
  GraspSystem base;
  std::vector<Vector3d> dp, dn;
  std::vector<MatrixXd> dJ;
  VectorXd dg;
  std::vector<VectorXd> dw;

  GraspSystem At(double t) const {
    GraspSystem s = base;
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      Contact& c = s.contacts[i];
      c.position += t * dp[i];
      c.normal = (c.normal + t * dn[i]).normalized();
      c.jacobian += t * dJ[i];
    }
    for (size_t j = 0; j < s.joints.size(); ++j) s.joints[j].gravity_torque += t * dg[static_cast<int>(j)];
    for (size_t k = 0; k < s.refs.size(); ++k) s.refs[k] += t * dw[k];
    s.Finalize();
    return s;
  }
};

DataPath RandomPath(std::mt19937& rng, const GraspSystem& s) {
  std::normal_distribution<double> n(0.0, 1.0);
  DataPath p;
  p.base = s;
  const int M = s.num_joints();
  for (const Contact& c : s.contacts) {
    p.dp.push_back(0.01 * Vector3d(n(rng), n(rng), n(rng)));
    p.dn.push_back(0.3 * Vector3d(n(rng), n(rng), n(rng)));
    MatrixXd dJ = MatrixXd::Zero(3, M);
    for (int j = 0; j < M; ++j) {
      if (c.jacobian.col(j).isZero(0.0)) continue;  // keep each finger's own joints
      for (int r = 0; r < 3; ++r) dJ(r, j) = 0.05 * n(rng);
    }
    p.dJ.push_back(dJ);
  }
  p.dg = VectorXd::Zero(M);
  for (int j = 0; j < M; ++j) p.dg[j] = 0.02 * n(rng);
  for (const VectorXd& w : s.refs) {
    VectorXd d(w.size());
    for (int m = 0; m < d.size(); ++m) d[m] = 0.2 * n(rng);
    p.dw.push_back(d);
  }
  return p;
}

struct Comparison {
  int compared = 0, skipped = 0;
  double worst = 0.0;  // relative error of the sensitivity against the finite difference
};

// Along each random path: the Lagrangian equals TVMMP at t = 0, and its central difference
// equals TVMMP's where the binding pair and the one-sided slopes agree (no kink, no basis change).
Comparison Compare(std::mt19937& rng, int instances, const RandomGraspOptions& o, ContactState first_state,
                   const MeasureOptions& mo = {}) {
  Comparison out;
  MeasureWorkspace ws;
  for (int n = 0; n < instances; ++n) {
    GraspSystem s = RandomSpatialGrasp(rng, o);
    if (first_state == ContactState::kN) {
      s.contacts[0].state = ContactState::kN;
      s.Finalize();
    }
    const DataPath path = RandomPath(rng, s);
    const MeasureResult r0 = ws.Evaluate(s, mo);
    if (r0.status != LpStatus::kOptimal || r0.tvmmp < 1e-3) {
      ++out.skipped;
      continue;
    }
    const MeasureSensitivity at = ws.Sensitivity(s, mo, r0);
    EXPECT_NEAR(ws.Lagrangian(s, at), r0.tvmmp, 1e-9 * (1.0 + r0.tvmmp)) << "instance " << n;

    const double h = 1e-6;
    MeasureWorkspace fresh;
    const MeasureResult rp = fresh.Evaluate(path.At(h), mo), rm = fresh.Evaluate(path.At(-h), mo);
    if (rp.status != LpStatus::kOptimal || rm.status != LpStatus::kOptimal) {
      ++out.skipped;
      continue;
    }
    const double forward = (rp.tvmmp - r0.tvmmp) / h, backward = (r0.tvmmp - rm.tvmmp) / h;
    const double fd = (rp.tvmmp - rm.tvmmp) / (2 * h);
    const bool same_pair = rp.binding_refs == r0.binding_refs && rp.binding_rvds == r0.binding_rvds &&
                           rm.binding_refs == r0.binding_refs && rm.binding_rvds == r0.binding_rvds;
    if (!same_pair || std::abs(forward - backward) > 1e-4 * (std::abs(fd) + r0.tvmmp)) {
      ++out.skipped;  // a kink of the min over pairs or an active-set change at t = 0
      continue;
    }
    const double dl = (ws.Lagrangian(path.At(h), at) - ws.Lagrangian(path.At(-h), at)) / (2 * h);
    const double err = std::abs(dl - fd) / std::max(std::abs(fd), 1e-2 * r0.tvmmp);
    out.worst = std::max(out.worst, err);
    EXPECT_LT(err, 1e-4) << "instance " << n << ": Lagrangian slope " << dl << ", finite difference " << fd;
    ++out.compared;
  }
  return out;
}

TEST(Sensitivity, LagrangianSlopeEqualsFiniteDifferenceOfTvmmp) {
  std::mt19937 rng(20261216);
  const Comparison c = Compare(rng, 60, {}, ContactState::kF);
  EXPECT_GE(c.compared, 30) << c.skipped << " skipped";
  std::printf("compared %d skipped %d worst %.3g\n", c.compared, c.skipped, c.worst);
  RecordProperty("worst_relative_error", std::to_string(c.worst));
}

TEST(Sensitivity, HoldsWithFrictionlessPointsAndFourFingers) {
  std::mt19937 rng(7);
  RandomGraspOptions o;
  o.fingers = 4;
  const Comparison c = Compare(rng, 40, o, ContactState::kN);
  EXPECT_GE(c.compared, 15) << c.skipped << " skipped";
}

TEST(Sensitivity, HoldsForTheRobustVariant) {
  std::mt19937 rng(11);
  RandomGraspOptions o;
  o.fingers = 4;
  // Two REFS vertices: the weight and a sideways push.
  int compared = 0;
  MeasureOptions mo;
  mo.robust = true;
  for (int n = 0; n < 20; ++n) {
    GraspSystem s = RandomSpatialGrasp(rng, o);
    s.refs.push_back(testing::Vec({0.3, 0, -1.0, 0, 0, 0}));
    s.Finalize();
    MeasureWorkspace ws;
    const MeasureResult r0 = ws.Evaluate(s, mo);
    if (r0.status != LpStatus::kOptimal || r0.tvmmp < 1e-3) continue;
    const MeasureSensitivity at = ws.Sensitivity(s, mo, r0);
    EXPECT_EQ(at.refs, -1);
    EXPECT_NEAR(ws.Lagrangian(s, at), r0.tvmmp, 1e-9 * (1.0 + r0.tvmmp));
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

TEST(Sensitivity, ASignFlippedDualIsCaught) {
  // The comparison can fail: with the duals negated the slope is wrong on most instances.
  std::mt19937 rng(3);
  MeasureWorkspace ws;
  int wrong = 0, tried = 0;
  for (int n = 0; n < 20; ++n) {
    const GraspSystem s = RandomSpatialGrasp(rng);
    const DataPath path = RandomPath(rng, s);
    const MeasureResult r0 = ws.Evaluate(s);
    if (r0.status != LpStatus::kOptimal || r0.tvmmp < 1e-3) continue;
    MeasureSensitivity at = ws.Sensitivity(s, {}, r0);
    at.point.pi = -at.point.pi;
    const double h = 1e-6;
    MeasureWorkspace fresh;
    const double fd = (fresh.Evaluate(path.At(h)).tvmmp - fresh.Evaluate(path.At(-h)).tvmmp) / (2 * h);
    const double dl = (ws.Lagrangian(path.At(h), at) - ws.Lagrangian(path.At(-h), at)) / (2 * h);
    ++tried;
    if (std::abs(dl - fd) > 1e-3 * std::max(std::abs(fd), 1e-2)) ++wrong;
  }
  EXPECT_GT(tried, 10);
  EXPECT_GE(wrong, tried / 2);
}

TEST(Sensitivity, ContactForcesHoldTheBindingRefsVertex) {
  // eq. (19) at the binding pair's optimum: sum_i G_i f_i = -w_k; F-point forces in the cone.
  std::mt19937 rng(17);
  MeasureWorkspace ws;
  int checked = 0;
  for (int n = 0; n < 20; ++n) {
    RandomGraspOptions o;
    o.fingers = 3 + n % 2;
    const GraspSystem s = RandomSpatialGrasp(rng, o);
    const MeasureResult r = ws.Evaluate(s);
    if (r.status != LpStatus::kOptimal) continue;
    const MeasureSensitivity at = ws.Sensitivity(s, {}, r);
    ASSERT_EQ(at.forces.size(), s.contacts.size());
    VectorXd w = s.refs[at.refs];
    for (size_t i = 0; i < s.contacts.size(); ++i) {
      const Contact& c = s.contacts[i];
      w += GraspBlock(c.position, s.object_origin) * at.forces[i];
      const double normal = at.forces[i].dot(c.normal);
      EXPECT_GE(normal, -1e-9);
      EXPECT_LE((at.forces[i] - normal * c.normal).norm(),
                c.mu * normal * 1.0 / std::cos(M_PI / s.friction_cone_sides) + 1e-9);
    }
    EXPECT_LT(w.norm(), 1e-9) << "instance " << n;
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(Sensitivity, RefusesANonOptimalMeasure) {
  std::mt19937 rng(5);
  GraspSystem s = RandomSpatialGrasp(rng);
  s.refs = {testing::Vec({0, 0, -1e6, 0, 0, 0})};  // far beyond the torque limits
  s.Finalize();
  MeasureWorkspace ws;
  const MeasureResult r = ws.Evaluate(s);
  ASSERT_EQ(r.status, LpStatus::kInfeasible);
  EXPECT_THROW(ws.Sensitivity(s, {}, r), Error);
}

}  // namespace
}  // namespace tvmmp
