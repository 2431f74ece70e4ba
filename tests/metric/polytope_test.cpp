// The velocity polytope TVMP and its volume TVMM (Problem 1; issue: polytope).
#include "tvmmp/metric/polytope.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "metric/polytope_checks.h"
#include "metric/test_instances.h"
#include "support/paper_hand.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/convex_hull.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp {
namespace {

using testing::BoxRange;
using testing::Vec;

constexpr double kW = 2.0;  // joint speed limit of the box ranges [rad/s]

Contact FingerContact(const std::string& name, ContactState state, const VectorXd& p, const VectorXd& n,
                      const MatrixXd& jacobian) {
  Contact c;
  c.name = name;
  c.state = state;
  c.position = p;
  c.normal = n.normalized();
  c.mu = 0.5;
  c.jacobian = jacobian;
  return c;
}

// An analytic case: qdot = K rdot with K square, box ranges |qdot| <= kW, no load, so
// S_ov = {rdot : ||K rdot||_inf <= kW}, a parallelepiped of volume (2 kW)^D / |det K|.
struct AnalyticBox {
  GraspSystem system;
  MatrixXd K;
};

AnalyticBox BoxSkeleton(int d, const VectorXd& origin) {
  AnalyticBox b;
  GraspSystem& s = b.system;
  s.dimension = d;
  s.object_origin = origin;
  s.ranges = {BoxRange(5.0, kW)};
  s.range_names = {"box"};
  const int D = s.twist_dim();
  for (int j = 0; j < D; ++j) s.joints.push_back({"j" + std::to_string(j), 0, 0.0});
  b.K = MatrixXd::Zero(D, D);
  return b;
}

// Planar: a 2R finger's F-point and a 1-joint finger's N-point (8 vertices).
AnalyticBox MakePlanarBox() {
  AnalyticBox b = BoxSkeleton(2, Vec({0.0, 0.05}));
  GraspSystem& s = b.system;
  Eigen::Matrix2d JA;
  JA << -0.12, -0.05, 0.09, 0.07;
  MatrixXd J0 = MatrixXd::Zero(2, 3);
  J0.leftCols(2) = JA;
  const VectorXd pA = Vec({-0.05, 0.05}), pB = Vec({0.04, 0.08});
  s.contacts.push_back(FingerContact("a", ContactState::kF, pA, Vec({1.0, 0.0}), J0));
  MatrixXd J1 = MatrixXd::Zero(2, 3);
  J1.col(2) = Vec({-0.06, -0.08});
  const VectorXd nB = (s.object_origin - pB).normalized();
  s.contacts.push_back(FingerContact("b", ContactState::kN, pB, nB, J1));
  s.refs = {Vec({0, 0, 0})};
  s.Finalize();
  b.K.topRows(2) = JA.inverse() * GraspBlock(pA, s.object_origin).transpose();
  b.K.row(2) = (nB.transpose() * GraspBlock(pB, s.object_origin).transpose()) / nB.dot(J1.col(2));
  return b;
}

// Spatial: a 3-joint finger's F-point and three 1-joint fingers' N-points (64 vertices).
AnalyticBox MakeSpatialBox() {
  AnalyticBox b = BoxSkeleton(3, Vec({0.01, -0.02, 0.1}));
  GraspSystem& s = b.system;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  Eigen::Matrix3d JA;
  for (int i = 0; i < 9; ++i) JA(i / 3, i % 3) = u(rng);
  JA += 0.1 * Eigen::Matrix3d::Identity();
  MatrixXd J = MatrixXd::Zero(3, 6);
  J.leftCols(3) = JA;
  const VectorXd pA = Vec({-0.05, 0.0, 0.1});
  s.contacts.push_back(FingerContact("a", ContactState::kF, pA, Vec({1, 0, 0}), J));
  b.K.topRows(3) = JA.inverse() * GraspBlock(pA, s.object_origin).transpose();
  const VectorXd p[3] = {Vec({0.05, 0.01, 0.1}), Vec({0.0, 0.05, 0.12}), Vec({0.01, -0.03, 0.15})};
  for (int i = 0; i < 3; ++i) {
    MatrixXd Ji = MatrixXd::Zero(3, 6);
    Ji.col(3 + i) = Vec({u(rng), u(rng), u(rng)});
    // Normals off the centre: with all of them through p_O the ball could spin about the
    // line from p_A through p_O.
    const VectorXd n = (s.object_origin - p[i] + Vec({0.02 * i, -0.03, 0.01 * i})).normalized();
    if (n.dot(Ji.col(3 + i)) < 0) Ji.col(3 + i) *= -1.0;
    Ji.col(3 + i) += 0.05 * n;
    s.contacts.push_back(FingerContact("n" + std::to_string(i), ContactState::kN, p[i], n, Ji));
    b.K.row(3 + i) = (n.transpose() * GraspBlock(p[i], s.object_origin).transpose()) / n.dot(Ji.col(3 + i));
  }
  s.refs = {Vec({0, 0, 0, 0, 0, 0})};
  s.Finalize();
  return b;
}

// Every vertex of the analytic box lies on D of the faces |(K v)_i| = kW.
void ExpectBoxVertices(const PolytopeResult& r, const MatrixXd& K) {
  for (const VectorXd& v : r.vertices) {
    const VectorXd kv = K * v;
    for (int i = 0; i < kv.size(); ++i) EXPECT_NEAR(std::abs(kv[i]), kW, 1e-6) << v.transpose();
  }
}

// Fewer than three points, or points on a segment: a one-line error, not a read past the
// singular values (the Case 1b view has two vertices).
TEST(HullMesh, SegmentsAndPointsAreErrorsAndTrianglesAMesh) {
  Matrix3Xd two(3, 2);
  two << 0, 1, 0, 0, 0, 0;
  EXPECT_THROW(HullMesh(two, 1e-6), Error);
  EXPECT_THROW(HullMesh(Matrix3Xd::Zero(3, 1), 1e-6), Error);
  Matrix3Xd three(3, 3);
  three << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const TriangleMesh3 m = HullMesh(three, 1e-6);
  EXPECT_EQ(m.vertices.cols(), 3);
  EXPECT_EQ(m.triangles.size(), 1u);
}

TEST(Polytope, PlanarAnalyticVolume) {
  const AnalyticBox b = MakePlanarBox();
  const PolytopeResult r = ComputeTvmp(b.system);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  EXPECT_EQ(r.affine_dimension, 3);
  EXPECT_EQ(r.vertices.size(), 8u);
  EXPECT_EQ(r.facets.size(), 6u);
  const double expected = std::pow(2 * kW, 3) / std::abs(b.K.determinant());
  EXPECT_NEAR(r.volume / expected, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.volume, r.relative_volume);
  EXPECT_TRUE(r.basis.isApprox(MatrixXd::Identity(3, 3)));
  ExpectBoxVertices(r, b.K);
}

TEST(Polytope, SpatialAnalyticVolume) {
  const AnalyticBox b = MakeSpatialBox();
  const PolytopeResult r = ComputeTvmp(b.system);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  EXPECT_EQ(r.affine_dimension, 6);
  EXPECT_EQ(r.vertices.size(), 64u);
  EXPECT_EQ(r.facets.size(), 12u);
  const double expected = std::pow(2 * kW, 6) / std::abs(b.K.determinant());
  EXPECT_NEAR(r.volume / expected, 1.0, 1e-9);
  ExpectBoxVertices(r, b.K);
}

// Every reported facet is tight: the LP support value along it equals its offset, and every
// vertex satisfies every facet.
void ExpectFacetsTight(const GraspSystem& s, const PolytopeResult& r) {
  LiftedProgram lp;
  lp.Load(s, LiftedProgram::Mode::kPolytope, static_cast<int>(s.refs.size()));
  for (const PolytopeFacet& f : r.facets) {
    const VectorXd c = r.basis.transpose() * f.normal;
    lp.SetTwistObjective(c);
    const LpOutcome o = lp.Solve();
    ASSERT_EQ(o.status, LpStatus::kOptimal);
    EXPECT_NEAR(o.objective - c.dot(r.origin), f.offset, 10 * r.tolerance);
    for (const VectorXd& v : r.vertices) {
      EXPECT_LE(f.normal.dot(r.basis * (v - r.origin)), f.offset + 10 * r.tolerance);
    }
  }
}

// With one REFS vertex, the polytope's gauge along each RVDS vertex is the measure's alpha, and
// the support over the vertices along any direction is the LP's support value. The paper's
// Case 2 grasp (4 fingers x 4 joints, RE 25, 16-sided pyramids), N-points at F2/F4, at a tight
// tolerance.
TEST(Polytope, AgreesWithMeasureAndSupportLp) {
  std::mt19937 rng(2024);
  for (double lift : {0.0, 0.03}) {
    const GraspSystem s = testing::PaperCase2(ContactState::kN, lift);
    const MeasureResult m = ComputeTvmmp(s);
    PolytopeOptions o;
    o.tolerance = 1e-8;
    const PolytopeResult p = ComputeTvmp(s, o);
    ASSERT_EQ(p.status, PolytopeStatus::kOk) << p.reason;
    ASSERT_EQ(m.status, LpStatus::kOptimal) << m.reason;
    EXPECT_EQ(p.affine_dimension, 6);
    for (const PairResult& pr : m.pairs) {
      const double g = p.Gauge(s.rvds[pr.rvds]);
      EXPECT_NEAR(g / pr.alpha, 1.0, 1e-6) << "lift " << lift << " rvds " << pr.rvds;
    }
    LiftedProgram lp;
    lp.Load(s, LiftedProgram::Mode::kPolytope, 1);
    std::normal_distribution<double> n01;
    for (int i = 0; i < 20; ++i) {
      VectorXd c(6);
      for (int m6 = 0; m6 < 6; ++m6) c[m6] = n01(rng);
      lp.SetTwistObjective(c);
      const LpOutcome o2 = lp.Solve();
      ASSERT_EQ(o2.status, LpStatus::kOptimal);
      EXPECT_NEAR(p.Support(c), o2.objective, 1e-6 * std::abs(o2.objective));
    }
    ExpectFacetsTight(s, p);
    // The face-lattice volume against qhull's triangulation of the vertices (which needs
    // joggled input on these nearly coplanar sets: agreement to its joggle, ~1e-6).
    MatrixXd V(6, static_cast<Eigen::Index>(p.vertices.size()));
    for (size_t i = 0; i < p.vertices.size(); ++i) V.col(static_cast<Eigen::Index>(i)) = p.vertices[i];
    EXPECT_EQ(p.stats.rebuilds, 0);
    EXPECT_NEAR(p.volume / ComputeConvexHull(V, true).volume, 1.0, 1e-5);
  }
}

// A coarser tolerance resolves fewer vertices and gives nearly the same volume (the all-F
// Case 2 grasp: at 1e-3 and 1e-4 the same 136 vertices, the features below them appear at 1e-5).
TEST(Polytope, ToleranceShrinksTheOuterApproximation) {
  const GraspSystem s = testing::PaperCase2(ContactState::kF, 0.02);
  PolytopeOptions c;
  c.tolerance = 1e-3;
  const PolytopeResult coarse = ComputeTvmp(s, c);
  PolytopeOptions o;
  o.tolerance = 1e-5;
  const PolytopeResult tight = ComputeTvmp(s, o);
  ASSERT_EQ(coarse.status, PolytopeStatus::kOk) << coarse.reason;
  ASSERT_EQ(tight.status, PolytopeStatus::kOk) << tight.reason;
  EXPECT_GE(coarse.vertices.size(), 20u);
  EXPECT_GT(tight.vertices.size(), coarse.vertices.size());  // finer features resolved
  EXPECT_NEAR(coarse.volume / tight.volume, 1.0, 1e-4);
  EXPECT_LE(tight.volume_error_bound, coarse.volume_error_bound);
  ExpectFacetsTight(s, coarse);
}

// An environment N-point (a table under the object, frictionless) takes one direction away:
// a 2-D polytope in the planar 3-D twist space, with volume 0 and a positive area.
TEST(Polytope, LowerDimensional) {
  AnalyticBox b = MakePlanarBox();
  Contact table;
  table.name = "table";
  table.state = ContactState::kF;
  table.environment = true;
  table.position = Vec({0.0, 0.0});
  table.normal = Vec({0.0, 1.0});
  table.mu = 0.5;
  table.jacobian = MatrixXd::Zero(2, 3);
  // Two F-points on the fixed world: only standing still, k = 0.
  GraspSystem s1 = b.system;
  s1.contacts.push_back(table);
  s1.contacts.back().name = "table2";
  s1.contacts.back().position = Vec({0.03, 0.0});
  s1.contacts.push_back(table);
  s1.Finalize();
  const PolytopeResult r1 = ComputeTvmp(s1);
  ASSERT_EQ(r1.status, PolytopeStatus::kOk) << r1.reason;
  EXPECT_EQ(r1.affine_dimension, 0);
  ASSERT_EQ(r1.vertices.size(), 1u);
  EXPECT_EQ(r1.vertices[0].norm(), 0.0);
  EXPECT_EQ(r1.volume, 0.0);
  EXPECT_EQ(r1.relative_volume, 0.0);

  // One fixed F-point: the object may only turn about it, k = 1; its extent is where the
  // first joint of either finger reaches its speed limit.
  GraspSystem s2 = b.system;
  s2.contacts.push_back(table);
  s2.Finalize();
  const PolytopeResult r2 = ComputeTvmp(s2);
  ASSERT_EQ(r2.status, PolytopeStatus::kOk) << r2.reason;
  EXPECT_EQ(r2.affine_dimension, 1);
  // Turning about p = (0, 0) with the origin at (0, 0.05): v = w x (p_O - p) = (-0.05 w, 0).
  const VectorXd dir = Vec({-0.05, 0.0, 1.0}).normalized();
  EXPECT_NEAR(std::abs(r2.basis.row(0).dot(dir)), 1.0, 1e-9);
  EXPECT_EQ(r2.vertices.size(), 2u);
  const double w_max = kW / (b.K * dir).cwiseAbs().maxCoeff();  // speed along dir
  EXPECT_NEAR(r2.relative_volume, 2 * w_max, 1e-7 * w_max);
  EXPECT_EQ(r2.volume, 0.0);
  EXPECT_NEAR(r2.Gauge(dir), w_max, 1e-7 * w_max);

  // A fixed N-point instead: the object may not move into the table: n^T G^T rdot = 0 -> k = 2.
  GraspSystem s3 = b.system;
  table.state = ContactState::kN;
  s3.contacts.push_back(table);
  s3.Finalize();
  const PolytopeResult r3 = ComputeTvmp(s3);
  ASSERT_EQ(r3.status, PolytopeStatus::kOk) << r3.reason;
  EXPECT_EQ(r3.affine_dimension, 2);
  EXPECT_EQ(r3.volume, 0.0);
  EXPECT_GT(r3.relative_volume, 0.0);
  const VectorXd normal = GraspBlock(table.position, s3.object_origin) * table.normal;
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(r3.basis.row(i).dot(normal), 0.0, 1e-9);
  for (const VectorXd& v : r3.vertices) EXPECT_NEAR(normal.dot(v), 0.0, 1e-9);
  // The parallelogram is the box cut by the plane: its area is the box's section.
  EXPECT_GE(r3.vertices.size(), 4u);
  ExpectFacetsTight(s3, r3);
}

TEST(Polytope, EmptyWhenARefsVertexCannotBeHeld) {
  AnalyticBox b = MakePlanarBox();
  b.system.refs = {Vec({0, 0, 0}), Vec({0, -500.0, 0})};
  b.system.Finalize();
  const PolytopeResult r = ComputeTvmp(b.system);
  EXPECT_EQ(r.status, PolytopeStatus::kInfeasible);
  EXPECT_EQ(r.failed_refs, 1);
  EXPECT_NE(r.reason.find("REFS vertex 1"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.vertices.empty());
}

TEST(Polytope, UnboundedDirectionIsReported) {
  // The F finger alone: the object may turn about the contact point at any speed.
  AnalyticBox b = MakePlanarBox();
  b.system.contacts.pop_back();
  b.system.Finalize();
  const PolytopeResult r = ComputeTvmp(b.system);
  ASSERT_EQ(r.status, PolytopeStatus::kUnbounded) << r.reason;
  ASSERT_EQ(r.unbounded_direction.size(), 3);
  // Turning about p_A = (-0.05, 0.05) with p_O = (0, 0.05): v = w x (p_O - p_A) = (0, 0.05 w).
  const VectorXd dir = Vec({0.0, 0.05, 1.0}).normalized();
  EXPECT_NEAR(std::abs(r.unbounded_direction.dot(dir)), 1.0, 1e-9);
}

// The S-point's slip may only go one way: the half-space through 0 halves the symmetric box,
// and every vertex slips the right way.
TEST(Polytope, SlidingPointHalvesTheBox) {
  const AnalyticBox b = MakePlanarBox();
  const PolytopeResult full = ComputeTvmp(b.system);
  GraspSystem s = b.system;
  Contact& c = s.contacts[1];
  c.state = ContactState::kS;
  const MatrixXd T = ContactTangents(c, 2);
  c.slip = T.row(0).transpose();
  s.Finalize();
  const PolytopeResult r = ComputeTvmp(s);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  EXPECT_NEAR(r.volume / full.volume, 0.5, 1e-9);
  // Slip of the object's point relative to the finger along t: t^T (G^T v - J K v) >= 0.
  const MatrixXd G = GraspBlock(c.position, s.object_origin);
  const VectorXd t = T.row(0).transpose();
  double centroid_slip = 0.0;
  for (const VectorXd& v : r.vertices) {
    const double slip = t.dot(G.transpose() * v - c.jacobian * (b.K * v));
    EXPECT_GE(slip, -1e-9);
    centroid_slip += slip / static_cast<double>(r.vertices.size());
  }
  EXPECT_GT(centroid_slip, 1e-3);  // shifted towards the slip direction
  ExpectFacetsTight(s, r);
}

TEST(Polytope, RvdsConeCutsIt) {
  const AnalyticBox b = MakePlanarBox();
  const PolytopeResult full = ComputeTvmp(b.system);
  GraspSystem s = b.system;
  s.rvds_cone = {Vec({0.0, -1.0, 0.0})};  // vy >= 0 only
  s.Finalize();
  const PolytopeResult r = ComputeTvmp(s);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  EXPECT_NEAR(r.volume / full.volume, 0.5, 1e-9);
  for (const VectorXd& v : r.vertices) EXPECT_GE(v[1], -1e-9);
  EXPECT_NEAR(r.Gauge(Vec({0, -1, 0})), 0.0, 1e-12);
  EXPECT_NEAR(r.Gauge(Vec({0, 1, 0})), full.Gauge(Vec({0, 1, 0})), 1e-9);
}

// A rigid motion of the whole scene rotates the polytope: same volume, same vertex count.
TEST(Polytope, InvariantUnderRigidMotion) {
  const AnalyticBox b = MakeSpatialBox();
  const PolytopeResult r0 = ComputeTvmp(b.system);
  const Matrix3d R = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const PolytopeResult r1 = ComputeTvmp(testing::Transformed(b.system, R, Vector3d(0.3, -0.1, 0.2)));
  ASSERT_EQ(r1.status, PolytopeStatus::kOk) << r1.reason;
  EXPECT_NEAR(r1.volume / r0.volume, 1.0, 1e-9);
  EXPECT_EQ(r1.vertices.size(), r0.vertices.size());
}

// One workspace reused across grasps gives the fresh answers.
TEST(Polytope, WorkspaceReuse) {
  PolytopeWorkspace ws;
  for (double lift : {0.02, 0.025, 0.03}) {
    const GraspSystem s = testing::PaperCase2(ContactState::kF, lift);
    const PolytopeResult a = ws.Compute(s);
    const PolytopeResult fresh = ComputeTvmp(s);
    ASSERT_EQ(a.status, PolytopeStatus::kOk);
    EXPECT_NEAR(a.volume / fresh.volume, 1.0, 1e-4);
  }
}

// The guarantee of polytope.h on r: the reported supports within tol of the true ones along
// `directions` random directions (at most 1 above, 1 below, in tol), every facet a supporting
// hyperplane (a fresh LP along its normal gives its offset to round-off: a cut's offset is taken
// at the end of its gauge LP, where LP duality makes the plane supporting; 0.026 tol is the worst
// measured over the suite at 1e-6), the vertices in the facets' polytope to `incidence` tol (the
// cuts' margins keep them within 1e-5 tol), and every facet through k of them, so that the facets
// bound exactly the reported polytope.
void ExpectGuarantee(const GraspSystem& s, const PolytopeResult& r, std::mt19937& rng, int directions, double incidence,
                     const std::string& what) {
  const testing::SupportCheck c = testing::CheckSupports(s, r, rng, directions);
  EXPECT_LE(c.excess, 1.0 + 1e-6) << what;
  EXPECT_LE(c.shortfall, 1.0 + 1e-6) << what;
  const testing::FacetSupportCheck fs = testing::CheckFacetSupports(s, r);
  EXPECT_EQ(fs.failed_lps, 0) << what;
  EXPECT_LE(fs.gap, 0.1) << what;
  const testing::FacetIncidence fi = testing::CheckFacetIncidence(r);
  EXPECT_LE(fi.worst_excess, incidence) << what;
  EXPECT_GE(fi.fewest_on_facet, r.affine_dimension) << what;
}

// Elongated polytopes (joint speeds and torques spread over 10^3; k = 2 to 6): the tolerance
// holds in every direction of the rounded coordinates, thin ones keep their dimension, and the
// volume is that of the reported facets (against halfspace intersection + qhull).
TEST(Polytope, RoundedToleranceHoldsInEveryDirection) {
  constexpr std::array<std::array<int, 3>, 5> kPatterns = {{{1, 2, 2}, {2, 2, 2}, {2, 2, 3}, {2, 3, 3}, {3, 3, 3}}};
  std::mt19937 rng(1808);
  PolytopeOptions o;
  o.tolerance = 1e-3;
  o.rounded = true;
  PolytopeWorkspace ws;
  int exercised = 0, elongated = 0;
  for (int i = 0; i < 15; ++i) {
    const GraspSystem s = testing::RandomPolytopeGrasp(rng, kPatterns[i % 5], 3.0);
    const PolytopeResult r = ws.Compute(s, o);
    if (r.status == PolytopeStatus::kInfeasible) continue;
    ASSERT_EQ(r.status, PolytopeStatus::kOk) << "instance " << i << ": " << r.reason;
    EXPECT_EQ(r.affine_dimension, testing::ExpectedDimension(s)) << "instance " << i;
    ExpectGuarantee(s, r, rng, 40, 1e-4, "instance " + std::to_string(i));
    // The volume against FacetVolume (qhull's dual hull of the facets, vertices by least
    // squares, simplices over a joggled triangulation).
    const double fv = testing::FacetVolume(r);
    EXPECT_NEAR(fv / r.relative_volume, 1.0, 1e-9) << "instance " << i;
    EXPECT_TRUE(std::isfinite(r.volume_error_bound)) << "instance " << i;
    EXPECT_GT(r.volume_error_bound, 0.0) << "instance " << i;
    elongated += r.stats.rounding_aspect > 30.0;
    ++exercised;
  }
  EXPECT_GE(exercised, 10);
  EXPECT_GE(elongated, 3);  // the suite must contain thin polytopes for this test to mean anything
}

// The hardest instance of the randomized suite (configs/instances/elongated_6d.yaml): 6-D,
// 9,000 times longer than thick, at 1e-6 in rounded coordinates. Its cuts met round-off: with a
// cut margin of 1e-6 tol (1e-12 of the radius) they failed, waited and rebuilt P_out from every
// plane (111 s when each rebuilt at once, then 5 s with one rebuild); with the margin's floor of
// 1e-11 of the radius none fails (1.5 s, 6,900 LPs). The result must keep the guarantee of
// polytope.h like any other.
TEST(Polytope, ElongatedSixDimensionalAtTightTolerance) {
  const GraspSystem s = LoadInstance(std::string(TVMMP_SOURCE_DIR) + "/configs/instances/elongated_6d.yaml");
  PolytopeOptions o;
  o.tolerance = 1e-6;
  o.rounded = true;
  const PolytopeResult r = ComputeTvmp(s, o);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  EXPECT_EQ(r.affine_dimension, 6);
  EXPECT_GT(r.stats.rounding_aspect, 1000.0);
  std::mt19937 rng(173);
  // A rebuild's joggled dual hull can leave vertices beyond planes they are not on, by up to
  // the joggle (0.031 tol measured here when it rebuilt); the cuts alone keep them within the
  // margins, 1e-4 tol.
  ExpectGuarantee(s, r, rng, 30, r.stats.rebuilds > 0 ? 0.1 : 1e-4, "elongated_6d");
  EXPECT_GT(r.volume_error_bound, 0.0);
  EXPECT_LT(r.volume_error_bound, 1e-4);
  RecordProperty("rebuilds", r.stats.rebuilds);
  RecordProperty("lps", r.stats.lp_count);
}

// The benchmark's 4-finger grasp (polytope_benchmark Ring/4/8/3/0): 6-D, 1,700 vertices lying by
// the hundred on 91 facets. The face lattice's volume against the independent one of the
// reported facets (measured 4e-13; qhull's own volume of the same vertices is 1.5e-6 off, so
// this needs SimplicialHullVolume), and every facet against a fresh LP.
TEST(Polytope, BenchmarkGraspVolumeIsTheFacetsVolume) {
  const GraspSystem s = testing::RingGrasp(4, 8);
  PolytopeOptions o;
  o.tolerance = 1e-3;
  const PolytopeResult r = ComputeTvmp(s, o);
  ASSERT_EQ(r.status, PolytopeStatus::kOk) << r.reason;
  ASSERT_EQ(r.affine_dimension, 6);
  EXPECT_GT(r.vertices.size(), 1000u);
  EXPECT_NEAR(testing::FacetVolume(r) / r.relative_volume, 1.0, 1e-9);
  const testing::FacetSupportCheck fs = testing::CheckFacetSupports(s, r);
  EXPECT_EQ(fs.failed_lps, 0);
  EXPECT_LE(fs.gap, 0.1);
}

TEST(SimplicialHullVolume, UnitCubeAndSimplexAndBadInput) {
  MatrixXd cube(3, 8);
  for (int i = 0; i < 8; ++i) cube.col(i) << (i & 1), (i >> 1 & 1), (i >> 2 & 1);
  EXPECT_NEAR(SimplicialHullVolume(cube), 1.0, 1e-12);
  MatrixXd simplex = MatrixXd::Zero(6, 7);
  simplex.rightCols(6) = 2.0 * MatrixXd::Identity(6, 6);
  EXPECT_NEAR(SimplicialHullVolume(simplex), 64.0 / 720.0, 1e-14);
  EXPECT_THROW(SimplicialHullVolume(cube.leftCols(3)), Error);
  EXPECT_THROW(SimplicialHullVolume(cube, 0.0), Error);
  MatrixXd flat = cube;
  flat.row(2).setZero();  // 8 points in a plane
  EXPECT_THROW(SimplicialHullVolume(flat), Error);
  // Affine invariance: a box 1000 times longer than thick, turned.
  const Eigen::Matrix3d stretch = Eigen::Vector3d(1000.0, 1.0, 0.5).asDiagonal();
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(SimplicialHullVolume(turn * stretch * cube) / 500.0, 1.0, 1e-12);
  cube(0, 0) = std::nan("");
  EXPECT_THROW(SimplicialHullVolume(cube), Error);
}

TEST(Polytope, LpBudgetIsReported) {
  std::mt19937 rng(3);
  const GraspSystem s = testing::RandomSpatialGrasp(rng);
  PolytopeOptions o;
  o.max_lps = 40;
  const PolytopeResult r = ComputeTvmp(s, o);
  EXPECT_EQ(r.status, PolytopeStatus::kLimit);
  EXPECT_NE(r.reason.find("max_lps (40)"), std::string::npos) << r.reason;
  EXPECT_LE(r.stats.lp_count, 40);
}

// An object held rigidly by an n-joint arm (three F-points on its flange, no load) with box
// ranges |qdot_j| <= v_j: S_ov = {J_arm qdot} is a zonotope with n generators in 6-D, whose
// vertices (2 sum_{i<6} C(n-1, i)), facets (2 C(n, 5)) and volume (2^6 sum over 6-subsets S of
// |det| of the generators in S) are known exactly. Its vertices are degenerate (a 7-generator
// zonotope's vertex lies on about 11 facets): P_out splits each into copies that round-off and
// the cuts' margins place apart (131 and 147 vertices were reported before the copies were
// merged into one).
GraspSystem ArmZonotope(std::mt19937& rng, int n, MatrixXd* generators) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> speed(0.5, 3.0);
  const Vector3d flange(0.4, 0.1, 0.5);
  MatrixXd arm(6, n);  // flange twist [v; w] of each joint's unit speed: z x (p - o), z
  for (int j = 0; j < n; ++j) {
    const Vector3d z = Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Vector3d o(0.3 * g(rng), 0.3 * g(rng), 0.3 * g(rng));
    arm.col(j) << z.cross(flange - o), z;
  }
  GraspSystem s;
  s.object_origin = flange;
  *generators = MatrixXd(6, n);
  for (int j = 0; j < n; ++j) {
    const double v = speed(rng);
    s.ranges.push_back(BoxRange(50.0, v));
    s.range_names.push_back("r" + std::to_string(j));
    s.joints.push_back({"j" + std::to_string(j), j, 0.0});
    generators->col(j) = v * arm.col(j);
  }
  const std::array<Vector3d, 3> offsets = {Vector3d(0.03, 0, 0), Vector3d(-0.015, 0.026, 0),
                                           Vector3d(-0.015, -0.026, 0)};
  for (int i = 0; i < 3; ++i) {
    const Vector3d& r = offsets[i];
    Eigen::Matrix<double, 3, 6> transport;  // v + w x r of the flange twist
    transport << Eigen::Matrix3d::Identity(),
        -(Eigen::Matrix3d() << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0).finished();
    Contact c;
    c.name = "c" + std::to_string(i);
    c.position = flange + r;
    c.normal = -r.normalized();
    c.mu = 1.0;
    c.jacobian = transport * arm;
    s.contacts.push_back(c);
  }
  s.refs = {VectorXd::Zero(6)};
  s.Finalize();
  return s;
}

TEST(Polytope, ArmZonotopeHasExactlyItsVerticesFacetsAndVolume) {
  std::mt19937 rng(126);
  for (const int n : {7, 8}) {
    const int vertices = n == 7 ? 126 : 240, facets = n == 7 ? 42 : 112;
    for (int trial = 0; trial < 4; ++trial) {
      MatrixXd G;
      const GraspSystem s = ArmZonotope(rng, n, &G);
      double volume = 0.0;  // 2^6 sum over 6-subsets of |det|
      for (int mask = 0; mask < (1 << n); ++mask) {
        if (__builtin_popcount(mask) != 6) continue;
        MatrixXd M(6, 6);
        for (int j = 0, c = 0; j < n; ++j) {
          if (mask & (1 << j)) M.col(c++) = G.col(j);
        }
        volume += 64.0 * std::abs(M.determinant());
      }
      for (const bool rounded : {false, true}) {
        for (const double tolerance : {1e-4, 1e-6, 0.0}) {
          PolytopeOptions o;
          o.rounded = rounded;
          o.tolerance = tolerance;
          const PolytopeResult r = ComputeTvmp(s, o);
          const std::string what = "n " + std::to_string(n) + " trial " + std::to_string(trial) +
                                   (rounded ? " rounded" : "") + " tolerance " + std::to_string(tolerance);
          ASSERT_EQ(r.status, PolytopeStatus::kOk) << what << ": " << r.reason;
          EXPECT_EQ(r.affine_dimension, 6) << what;
          EXPECT_EQ(static_cast<int>(r.vertices.size()), vertices) << what;
          EXPECT_EQ(static_cast<int>(r.facets.size()), facets) << what;
          EXPECT_NEAR(r.volume / volume, 1.0, 1e-9) << what;
          // Every reported vertex is a vertex of the zonotope: J_arm qdot with every |qdot_j| = v_j.
          int exact = 0;
          for (const VectorXd& x : r.vertices) {
            double best = std::numeric_limits<double>::infinity();  // nearest sign vector's image
            for (int signs = 0; signs < (1 << n); ++signs) {
              VectorXd q(n);
              for (int j = 0; j < n; ++j) q[j] = (signs >> j) & 1 ? 1.0 : -1.0;
              best = std::min(best, (G * q - x).norm());
            }
            exact += best <= 1e-8 * G.norm();
          }
          EXPECT_EQ(exact, vertices) << what;
        }
      }
    }
  }
}

// The guarantee of polytope.h on grasps with 12 to 16 joints, N-, S- and D-points and
// four-quadrant ranges (testing::RandomMixedGrasp), in rounded coordinates, at 1e-3: reported supports
// within tol of the true ones in every direction, every facet a support plane, every vertex in
// the facets' polytope, every facet through k vertices. Instances whose polytope takes more
// than 20,000 LPs at 1e-3 are skipped (BM_Mixed times them).
TEST(Polytope, GuaranteeHoldsOnMixedStatesAndFourQuadrantRanges) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PolytopeWorkspace ws;
  int exercised = 0, with_sliding = 0;
  for (int i = 0; i < 40 && exercised < 6; ++i) {
    const GraspSystem s = testing::RandomMixedGrasp(rng, 3.0 * u(rng), u(rng) < 0.3);
    PolytopeOptions o;
    o.tolerance = 1e-3;
    o.rounded = true;  // unrounded, directions thinner than tolerance x radius are dropped (README)
    o.max_lps = 20000;
    const PolytopeResult r = ws.Compute(s, o);
    if (r.status == PolytopeStatus::kInfeasible || r.status == PolytopeStatus::kUnbounded ||
        r.status == PolytopeStatus::kLimit) {
      continue;
    }
    ASSERT_EQ(r.status, PolytopeStatus::kOk) << "draw " << i << ": " << r.reason;
    ASSERT_GE(r.affine_dimension, 2) << "draw " << i;
    ExpectGuarantee(s, r, rng, 30, 1e-4, "draw " + std::to_string(i));
    for (const Contact& contact : s.contacts) with_sliding += contact.state == ContactState::kS;
    ++exercised;
  }
  EXPECT_EQ(exercised, 6);
  EXPECT_GT(with_sliding, 0);  // the draws must include S-points for the test to mean anything
}

TEST(Polytope, ToleranceOutsideZeroToOneIsAnError) {
  std::mt19937 rng(1);
  MatrixXd G;
  const GraspSystem s = ArmZonotope(rng, 7, &G);
  for (const double t : {-1e-3, 1.0, std::nan("")}) {
    PolytopeOptions o;
    o.tolerance = t;
    EXPECT_THROW(ComputeTvmp(s, o), Error) << t;
  }
}

}  // namespace
}  // namespace tvmmp
