// A bare URDF as a hand: fingertips and the palm inferred from the tree and the collision
// geometry (configs/hands/README.md, "A bare URDF"), against hand-written configs; joints
// shared by fingers; operating ranges for any URDF through joint_actuators (names, globs,
// explicit boxes) and the one-line error for a joint with no usable limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "support/temp_dir.h"
#include "tvmmp/error.h"
#include "tvmmp/geometry/hand.h"

namespace tvmmp::geometry {
namespace {

const std::string kHands = std::string(TVMMP_SOURCE_DIR) + "/configs/hands/";

TEST(HandInference, AllegroTipsFromItsUrdfAgreeWithTheHandWrittenConfigWithin2mm) {
  const Hand bare = LoadHand(kHands + "allegro_hand/allegro_hand_right.urdf");
  const Hand yaml = LoadHand(kHands + "allegro_right.yaml");
  EXPECT_EQ(bare.mount, Mount::kFree);
  ASSERT_EQ(bare.fingers.size(), yaml.fingers.size());
  const HandState sb = ForwardKinematics(bare, bare.open_pose), sy = ForwardKinematics(yaml, yaml.open_pose);
  for (const Finger& y : yaml.fingers) {
    // Same tip link, tip centre and radius within 2 mm (the fit is within 0.1 mm of the cap's 12 mm).
    const auto it = std::find_if(bare.fingers.begin(), bare.fingers.end(),
                                 [&](const Finger& b) { return b.tip_link == y.tip_link; });
    ASSERT_NE(it, bare.fingers.end()) << y.name;
    const Eigen::Vector3d pb = sb.link_pose[it->tip_link] * it->tip_point, py = sy.link_pose[y.tip_link] * y.tip_point;
    EXPECT_LT((pb - py).norm(), 2e-3) << y.name;
    EXPECT_NEAR(it->tip_radius, y.tip_radius, 2e-3) << y.name;
    EXPECT_EQ(it->own_dofs, y.own_dofs);
  }
  // The palm faces the way the fingers curl (+x of the Allegro's base_link) in both.
  const PalmFrame pb = InferPalm(bare), py = InferPalm(yaml);
  EXPECT_GT(pb.normal.x(), 0.9);
  EXPECT_LT((pb.normal - py.normal).norm(), 0.05);
}

TEST(HandInference, LeavesWithoutMotionOfTheirOwnAreNotFingersAndAWristIsShared) {
  const Hand shadow = LoadHand(kHands + "shadow_hand/shadow_hand_right.urdf");
  EXPECT_EQ(shadow.num_dofs(), 24);
  ASSERT_EQ(shadow.fingers.size(), 5u);  // imu and ee_link hang off the palm by fixed joints
  const auto noted = [&](const std::string& what) {
    return std::any_of(shadow.notes.begin(), shadow.notes.end(),
                       [&](const std::string& n) { return n.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(noted("link 'imu' is not a fingertip"));
  EXPECT_TRUE(noted("the leaf has no collision geometry"));
  for (const Finger& f : shadow.fingers) {
    // The two wrist joints are on every chain: shared, not a finger's own.
    EXPECT_EQ(f.dofs.size(), f.own_dofs.size() + 2) << f.name;
    EXPECT_EQ(shadow.dof(f.dofs[0]).name, "WRJ2");
    EXPECT_GT(f.tip_radius, 0.004) << f.name;
    EXPECT_LT(f.tip_radius, 0.012) << f.name;
  }
  EXPECT_EQ(shadow.links[shadow.PalmLink()].name, "palm");
}

TEST(HandInference, JointActuatorsTakeNamesGlobsAndBoxesAndLaterEntriesWin) {
  test::TempDir dir;
  const std::string urdf = kHands + "barrett_hand/bhand_model.urdf";
  // Barrett's URDF has effort="0": refused with a message that says how to supply a range.
  try {
    LoadHand(urdf);
    ADD_FAILURE() << "effort 0 accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("finger_1_prox_joint"), std::string::npos) << m;
    EXPECT_NE(m.find("joint_actuators"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  const std::string wrapper = dir.File("b.yaml", "format: tvmmp-hand/1\nurdf: " + urdf +
                                                     "\njoint_actuators:\n  \"*\": {effort: 2, velocity: 3}\n"
                                                     "  \"finger_3_*\": {effort: 5, velocity: 1}\n");
  const Hand h = LoadHand(wrapper);
  EXPECT_EQ(h.mount, Mount::kFree);
  for (int i = 0; i < h.num_dofs(); ++i) {
    const bool f3 = h.dof(i).name.rfind("finger_3_", 0) == 0;
    EXPECT_EQ(h.dof(i).effort, f3 ? 5.0 : 2.0) << h.dof(i).name;
    EXPECT_EQ(h.dof(i).velocity, f3 ? 1.0 : 3.0) << h.dof(i).name;
  }
  try {
    LoadHand(dir.File("c.yaml", "format: tvmmp-hand/1\nurdf: " + urdf +
                                    "\njoint_actuators: {\"thumb_*\": {effort: 1, velocity: 1}}\n"));
    ADD_FAILURE() << "a glob matching nothing accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint_actuators.thumb_*"), std::string::npos) << e.what();
  }
}

TEST(HandInference, TheShippedBarrettConfigCouplesTheSpreadAcrossTwoFingers) {
  const Hand h = LoadHand(kHands + "barrett_bh8.yaml");
  EXPECT_EQ(h.num_dofs(), 7);  // 8 joints, the two spreads one motor
  ASSERT_EQ(h.fingers.size(), 3u);
  const int spread = h.FindLink("finger_1_prox_link");
  ASSERT_GE(spread, 0);
  for (const Finger& f : h.fingers) EXPECT_EQ(f.own_dofs.size(), 2u) << f.name;  // the spread is shared
  EXPECT_EQ(h.fingers[0].dofs.size(), 3u);
  EXPECT_NE(h.dof(0).range_source.find("bh8_proximal"), std::string::npos);
}

}  // namespace
}  // namespace tvmmp::geometry
