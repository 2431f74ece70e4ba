// The paper's examples on the hand model (apps/paper_cases.h): the geometry the spec fixes, the
// trends the paper reports where this reading reproduces them, and Case 2 against the test
// suite's hand-written model.
#include "paper_cases.h"

#include <gtest/gtest.h>

#include "support/paper_hand.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/metric/polytope.h"

namespace tvmmp::paper {
namespace {

const geometry::Hand& PaperHandModel() {
  static const geometry::Hand hand =
      geometry::LoadHand(std::string(TVMMP_SOURCE_DIR) + "/configs/hands/paper_hand.yaml");
  return hand;
}

TEST(PaperCases, Case1ContactsTouchTheBallTangentially) {
  const Case1 c = BuildCase1(PaperHandModel(), false);
  ASSERT_EQ(c.system.contacts.size(), 3u);
  const geometry::HandState s = geometry::ForwardKinematics(PaperHandModel(), c.q);
  const char* links[3] = {"f1_link2", "f3_link1", "f3_link2"};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Isometry3d& T = s.link_pose[PaperHandModel().LinkIndex(links[i])];
    const Eigen::Vector3d axis = T.linear() * Eigen::Vector3d::UnitX();
    EXPECT_LT(std::abs(axis.dot(c.system.contacts[i].normal)), 1e-5) << links[i];
    // The contact lies on the link's axis segment.
    const Eigen::Vector3d local = T.inverse() * Eigen::Vector3d(c.system.contacts[i].position);
    EXPECT_LT(local.tail<2>().norm(), 1e-6);
    EXPECT_GE(local.x(), 0.0);
    EXPECT_LE(local.x(), 0.1);
  }
}

TEST(PaperCases, Case1aIsLowerDimensionalAndCase1bOnlyMovesWithPositiveVx) {
  const PolytopeResult a = ComputeTvmp(BuildCase1(PaperHandModel(), false).system);
  ASSERT_EQ(a.status, PolytopeStatus::kOk) << a.reason;
  EXPECT_LT(a.affine_dimension, 6);
  EXPECT_EQ(a.volume, 0.0);
  EXPECT_GT(a.relative_volume, 0.0);
  const PolytopeResult b = ComputeTvmp(BuildCase1(PaperHandModel(), true).system);
  ASSERT_EQ(b.status, PolytopeStatus::kOk) << b.reason;
  double vx_max = 0.0;
  for (const VectorXd& v : b.vertices) {
    EXPECT_GE(v[0], -1e-9);               // the paper: only vx > 0
    EXPECT_LT(v.tail<3>().norm(), 1e-9);  // the RVDS cone: no rotation
    vx_max = std::max(vx_max, v[0]);
  }
  EXPECT_GT(vx_max, 0.1);
  // Case 1a's translations, by contrast, stay on a line through the origin in both signs.
  EXPECT_GT(a.Support(VectorXd::Unit(6, 0)), 0.0);
  EXPECT_GT(a.Support(-VectorXd::Unit(6, 0)), 0.0);
}

TEST(PaperCases, Case2StartEqualsTheHandWrittenModel) {
  MeasureWorkspace ws;
  for (ContactState side : {ContactState::kN, ContactState::kS}) {
    Case2Options o;
    o.side = side;
    const Case2 c = BuildCase2(PaperHandModel(), o, Case2StartPose());
    ASSERT_TRUE(c.reachable) << c.reason;
    GraspSystem ref = testing::PaperCase2(side);
    ref.ranges = c.system.ranges;  // the datasheet polygon, not the spec's 4-digit rounding
    EXPECT_NEAR(ws.Evaluate(c.system).tvmmp, ws.Evaluate(ref).tvmmp, 1e-9);
  }
}

TEST(PaperCases, TheLiftRisesThenFallsAndForcesShowAlongPlusZ) {
  MeasureWorkspace ws;
  Eigen::VectorXd q = Case2StartPose();
  std::vector<double> alpha;
  for (int i = 0; i <= 50; ++i) {
    Case2Options o;
    o.lift = 0.005 * i;
    o.pyramid_rvds = false;
    const Case2 c = BuildCase2(PaperHandModel(), o, q);
    if (!c.reachable) break;
    q = c.q;
    alpha.push_back(ws.Evaluate(c.system).tvmmp);
  }
  ASSERT_GE(alpha.size(), 20u);
  const auto peak = std::max_element(alpha.begin(), alpha.end()) - alpha.begin();
  EXPECT_GT(peak, 0);
  EXPECT_LT(peak, static_cast<long>(alpha.size()) - 1);
  EXPECT_GT(alpha[peak], 1.2 * alpha.front());
  EXPECT_GT(alpha[peak], 1.2 * alpha.back());
  // Fig. 9 along +z: TVMMP grows with mu and shrinks with mg.
  double last = 0.0;
  for (double mu : {0.1, 0.2, 0.3, 0.4, 0.5}) {
    Case2Options o;
    o.pyramid_rvds = false;
    o.mg = 2.0;
    o.mu = mu;
    const double a = ws.Evaluate(BuildCase2(PaperHandModel(), o, Case2StartPose()).system).tvmmp;
    EXPECT_GT(a, last);
    last = a;
  }
  last = 1e9;
  for (double mg : {0.0, 1.0, 2.0, 3.0}) {
    Case2Options o;
    o.pyramid_rvds = false;
    o.mg = mg;
    const double a = ws.Evaluate(BuildCase2(PaperHandModel(), o, Case2StartPose()).system).tvmmp;
    EXPECT_LT(a, last);
    last = a;
  }
}

}  // namespace
}  // namespace tvmmp::paper
