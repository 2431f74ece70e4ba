// The shipped hands that plan today, each given as its bare URDF (where it has usable limits)
// and as its YAML, lift the box and the cylinder; each grasp's exported instance re-evaluates to
// the reported TVMMP, and a coupled hand's instance has its actuators as joints. (Labelled
// "integration": it plans eight times, so .ci/run runs it in release only.)
#include <gtest/gtest.h>

#include <string>

#include "support/temp_dir.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {
namespace {

const std::string kData = TVMMP_SOURCE_DIR;

struct Case {
  std::string hand, object;
};

class ShippedHand : public ::testing::TestWithParam<Case> {};

TEST_P(ShippedHand, LiftsTheObjectAndItsInstanceReEvaluates) {
  const Case& c = GetParam();
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/" + c.hand);
  const ObjectModel object = LoadObject(kData + "/configs/objects/" + c.object + ".yaml", kData + "/configs/objects");
  const Task lift = LoadTask(kData + "/configs/tasks/lift.yaml");
  PlannerOptions o;  // the default run
  o.seed = 1;
  o.threads = 2;
  const PlanResult r = PlanGrasp(hand, object, lift, o);
  ASSERT_TRUE(r.ok()) << c.hand << " " << c.object << ": " << r.reason;
  ASSERT_EQ(r.q.size(), hand.num_dofs());
  // What ranked it: the minimum TVMMP, or where no grasp can move the object along the RVDS (the
  // Barrett hand's fingers on a lift: its arm lifts), the friction the grasp needs.
  if (r.min_tvmmp > 0) {
    EXPECT_EQ(r.ranked_by, "min_tvmmp");
  } else {
    EXPECT_EQ(r.ranked_by, "required_friction");
    EXPECT_GT(r.required_friction, 0.0);
    EXPECT_LE(r.required_friction, r.friction / r.friction_safety);  // planned to hold with mu / k
  }
  if (c.hand == "barrett_bh8.yaml") {
    EXPECT_EQ(r.ranked_by, "required_friction");
  }
  test::TempDir dir;
  const std::string path = dir.File("grasp.yaml");
  SaveInstance(r.system, path);
  const GraspSystem back = LoadInstance(path);
  EXPECT_EQ(back.num_joints(), r.system.num_joints());
  EXPECT_LE(back.num_joints(), hand.num_dofs());  // the actuated coordinates, not every joint
  MeasureWorkspace ws;
  const MeasureResult m = ws.Evaluate(back);
  ASSERT_EQ(m.status, LpStatus::kOptimal);
  EXPECT_NEAR(m.tvmmp, r.tvmmp, 1e-9 * std::max(1.0, r.tvmmp));
}

INSTANTIATE_TEST_SUITE_P(Hands, ShippedHand,
                         ::testing::Values(Case{"allegro_hand/allegro_hand_right.urdf", "box"},
                                           Case{"allegro_hand/allegro_hand_right.urdf", "cylinder"},
                                           Case{"allegro_right.yaml", "box"}, Case{"allegro_right.yaml", "cylinder"},
                                           Case{"barrett_bh8.yaml", "box"}, Case{"barrett_bh8.yaml", "cylinder"}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string n = i.param.hand + "_" + i.param.object;
                           for (char& ch : n) {
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace tvmmp::planner
