// The builder from a hand model to the metric's grasp system: the paper's Case 2 built from the
// loaded hand equals the test suite's hand-written one, the instance file round-trips, and bad
// contacts give one clear line.
#include "tvmmp/geometry/grasp_builder.h"

#include <gtest/gtest.h>

#include "support/paper_hand.h"
#include "tvmmp/error.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp::geometry {
namespace {

const std::string kHands = std::string(TVMMP_SOURCE_DIR) + "/configs/hands/";

// Case 2 (metric/spec.md section 7) at the support's joint values, through the builder.
GraspSpec Case2Spec(const Hand& hand, const GraspSystem& reference, ContactState side) {
  GraspSpec g;
  g.q = Eigen::VectorXd::Zero(16);
  // Recover q per finger from the reference: the support solved the same DLS; re-solve here
  // with the library's IK from the same starts and compare positions below.
  const auto paper = testing::PaperHand();
  const Eigen::Vector4d start[4] = {{0, 0.3, 2.0, 1.5}, {0, 1.2, 1.0, 0.5}, {0, 0.6, 1.8, 1.2}, {0, 1.2, 1.0, 0.5}};
  const int link[4] = {2, 1, 2, 1};
  for (int f = 0; f < 4; ++f) {
    g.q.segment<4>(4 * f) = paper[f].Solve(reference.contacts[f].position, link[f], 0.1, start[f]);
  }
  g.object_pose.translation() = reference.object_origin;
  const char* links[4] = {"f1_link3", "f2_link2", "f3_link3", "f4_link2"};
  for (int f = 0; f < 4; ++f) {
    ContactSpec c;
    c.name = "f" + std::to_string(f + 1);
    c.link = links[f];
    c.position = reference.contacts[f].position;
    c.normal = reference.contacts[f].normal;
    c.state = (f == 1 || f == 3) ? side : ContactState::kF;
    c.mu = 0.3;
    g.contacts.push_back(c);
  }
  g.contacts.push_back(EnvironmentContact("base", Eigen::Vector3d::Zero()));
  g.refs = reference.refs;
  g.rvds = reference.rvds;
  g.intended_twist = VectorXd::Zero(6);
  g.intended_twist[2] = 1.0;
  (void)hand;
  return g;
}

TEST(GraspBuilder, PaperCase2FromTheHandModelEqualsTheHandWrittenOne) {
  const Hand hand = LoadHand(kHands + "paper_hand.yaml");
  for (ContactState side : {ContactState::kS, ContactState::kN}) {
    GraspSystem ref = testing::PaperCase2(side);
    GraspSpec spec = Case2Spec(hand, ref, side);
    // F2 and F4 touch with link 2: by default their fourth joints stay out of the system.
    const GraspSystem own = BuildGraspSystem(hand, spec);
    EXPECT_EQ(own.num_joints(), 14);
    spec.all_joints = true;  // the hand-written system keeps all 16
    const GraspSystem built = BuildGraspSystem(hand, spec);
    ASSERT_EQ(built.num_joints(), 16);
    // The reference rounds the RE 25 polygon to the spec's 4 digits (22.25, 25.03 rad/s); the
    // hand computes it from the datasheet (22.2529, 25.0337). Compare on the same range.
    ASSERT_EQ(built.ranges.size(), 1u);
    ref.ranges = built.ranges;
    ASSERT_EQ(built.contacts.size(), ref.contacts.size());
    for (int j = 0; j < 16; ++j) EXPECT_NEAR(built.joints[j].gravity_torque, ref.joints[j].gravity_torque, 1e-12);
    for (size_t i = 0; i < ref.contacts.size(); ++i) {
      const Contact &a = built.contacts[i], &b = ref.contacts[i];
      EXPECT_EQ(a.state, b.state);
      if (!b.environment) {
        EXPECT_LT((a.jacobian - b.jacobian).norm(), 1e-9) << a.name;
      }
      if (b.state == ContactState::kS) {
        EXPECT_LT((a.slip.normalized() - b.slip.normalized()).norm(), 1e-9);
      }
    }
    const double t_built = ComputeTvmmp(built).tvmmp, t_ref = ComputeTvmmp(ref).tvmmp;
    EXPECT_NEAR(t_built, t_ref, 1e-9 * t_ref);
    // The left-out joints only hold their own link: same TVMMP.
    EXPECT_NEAR(ComputeTvmmp(own).tvmmp, t_ref, 1e-9 * t_ref);
    // Export and re-import: the same TVMMP.
    const GraspSystem again = ParseInstance(FormatInstance(built), "exported");
    EXPECT_NEAR(ComputeTvmmp(again).tvmmp, t_built, 1e-12 * t_built);
  }
}

TEST(GraspBuilder, OnlyTheJointsOfTouchingFingersByDefault) {
  const Hand hand = LoadHand(kHands + "paper_hand.yaml");
  GraspSpec g;
  g.q = Eigen::VectorXd::Zero(16);
  g.q.segment<4>(8) << 0, 0.6, 1.8, 1.2;
  const HandState s = ForwardKinematics(hand, g.q);
  ContactSpec c;
  c.name = "tip";
  c.link = "f3_link3";
  c.position = s.link_pose[hand.LinkIndex("f3_link3")] * Eigen::Vector3d(0.1, 0, 0);
  c.normal = Eigen::Vector3d(-1, 0, 0);
  g.contacts = {c};
  g.object_pose.translation() = c.position + Eigen::Vector3d(0.1, 0, 0);
  g.refs = {VectorXd::Zero(6)};
  g.rvds = {VectorXd::Unit(6, 0)};
  const GraspSystem sys = BuildGraspSystem(hand, g);
  ASSERT_EQ(sys.num_joints(), 4);
  EXPECT_EQ(sys.joints[0].name, "f3_j1");
  g.all_joints = true;
  EXPECT_EQ(BuildGraspSystem(hand, g).num_joints(), 16);
}

TEST(GraspBuilder, BadContactsAreOneLineErrors) {
  const Hand hand = LoadHand(kHands + "paper_hand.yaml");
  GraspSpec g;
  g.q = Eigen::VectorXd::Zero(16);
  ContactSpec c;
  c.name = "tip";
  c.link = "f9_link3";
  g.contacts = {c};
  g.refs = {VectorXd::Zero(6)};
  try {
    BuildGraspSystem(hand, g);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "contacts[0] (tip): link 'f9_link3' does not exist in hand 'paper_hand'");
  }
  g.contacts[0].link = "f1_link3";
  g.contacts[0].state = ContactState::kS;
  try {
    BuildGraspSystem(hand, g);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("S-point has no slip"), std::string::npos) << e.what();
  }
  g.q = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(BuildGraspSystem(hand, g), Error);
}

}  // namespace
}  // namespace tvmmp::geometry
