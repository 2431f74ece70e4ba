// Planned grasps in MuJoCo (planner/sim): the default ball lift holds and carries the ball; the
// same grasp with its supporting finger opened, with every finger backed off, or against a wrench
// it cannot resist drops it; the verdicts hold under a 2x change of each modelling parameter; the
// trajectory the planner returns keeps every fingertip on the moved object.
#include "tvmmp/sim/simulate.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/sim/mjcf.h"

namespace tvmmp::sim {
namespace {

const std::string kData = TVMMP_SOURCE_DIR;

class BallLiftSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    hand_ = new geometry::Hand(geometry::LoadHand(kData + "/configs/hands/paper_hand.yaml"));
    ball_ =
        new planner::ObjectModel(planner::LoadObject(kData + "/configs/objects/ball.yaml", kData + "/configs/objects"));
    lift_ = new planner::Task(planner::LoadTask(kData + "/configs/tasks/lift.yaml"));
    planner::PlannerOptions o;  // the default run (plan-grasp with no arguments)
    o.threads = 2;
    plan_ = new planner::PlanResult(planner::PlanGrasp(*hand_, *ball_, *lift_, o));
  }
  static void TearDownTestSuite() {
    delete plan_;
    delete lift_;
    delete ball_;
    delete hand_;
  }

  // The plan with the joints of `fingers` at the open pose, at the start and along the trajectory.
  static planner::PlanResult Opened(const std::vector<int>& fingers) {
    planner::PlanResult p = *plan_;
    for (int f : fingers) {
      for (int i : hand_->fingers[f].dofs) {
        p.q[i] = hand_->open_pose[i];
        for (planner::ProfilePoint& w : p.profile) w.q[i] = hand_->open_pose[i];
      }
    }
    return p;
  }

  // The plan with every fingertip moved `d` out of the object along its contact normal (IK of
  // all tips at once, as near as the joint limits allow), at the start and along the
  // trajectory; every tip ends at least d / 4 clear of the ball.
  static planner::PlanResult BackedOff(double d) {
    planner::PlanResult p = *plan_;
    auto back = [&](const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::Isometry3d& T) {
      std::vector<geometry::IkTarget> targets;
      const geometry::HandState s = geometry::ForwardKinematics(*hand_, q, base);
      const Eigen::Isometry3d move = T * plan_->object_pose.inverse();
      for (const planner::PlannedContact& c : plan_->contacts) {
        if (c.environment) continue;
        const geometry::Finger& fi = hand_->fingers[hand_->FindFinger(c.finger)];
        geometry::IkTarget t;
        t.link = fi.tip_link;
        t.point = fi.tip_point;
        t.target = s.link_pose[fi.tip_link] * fi.tip_point - d * (move.linear() * c.normal);
        targets.push_back(t);
      }
      const geometry::IkResult ik = geometry::SolveIk(*hand_, base, targets, q);
      const geometry::HandState moved = geometry::ForwardKinematics(*hand_, ik.q, base);
      for (const planner::PlannedContact& c : plan_->contacts) {
        if (c.environment) continue;
        const geometry::Finger& fi = hand_->fingers[hand_->FindFinger(c.finger)];
        const Eigen::Vector3d centre = T.inverse() * (moved.link_pose[fi.tip_link] * fi.tip_point);
        EXPECT_GT(ball_->surface->Touch(centre, fi.tip_radius).distance, 0.25 * d) << "finger " << c.finger;
      }
      return ik.q;
    };
    p.q = back(p.q, p.base, p.object_pose);
    for (planner::ProfilePoint& w : p.profile) w.q = back(w.q, w.base, w.object_pose);
    return p;
  }

  // The fingers whose friction cone (the planned friction) contains an upward force: every
  // other finger can only push the ball down or sideways, so without these it falls.
  static std::vector<int> SupportingFingers() {
    std::vector<int> out;
    const double cone = std::atan(plan_->friction);
    for (const planner::PlannedContact& c : plan_->contacts) {
      if (!c.environment && std::asin(std::clamp(c.normal.z(), -1.0, 1.0)) + cone > 0.0)
        out.push_back(hand_->FindFinger(c.finger));
    }
    return out;
  }

  static geometry::Hand* hand_;
  static planner::ObjectModel* ball_;
  static planner::Task* lift_;
  static planner::PlanResult* plan_;
};
geometry::Hand* BallLiftSim::hand_ = nullptr;
planner::ObjectModel* BallLiftSim::ball_ = nullptr;
planner::Task* BallLiftSim::lift_ = nullptr;
planner::PlanResult* BallLiftSim::plan_ = nullptr;

std::string Phases(const SimReport& r) {
  std::string s;
  for (const PhaseResult& p : r.phases) {
    s += p.name + (p.passed ? " ok" : " FAIL") + " (" + std::to_string(p.displacement) + " m" +
         (p.why.empty() ? "" : ": " + p.why) + "); ";
  }
  return s;
}

// The modelling parameters and a 2x change of each, both ways.
std::vector<std::pair<std::string, SimOptions>> Variations() {
  std::vector<std::pair<std::string, SimOptions>> v;
  v.push_back({"defaults", SimOptions()});
  for (double f : {0.5, 2.0}) {
    SimOptions o;
    o.model.timestep *= f;
    v.push_back({"timestep x" + std::to_string(f), o});
    o = SimOptions();
    o.servo_scale *= f;  // servo gains x f
    v.push_back({"servo gains x" + std::to_string(f), o});
    o = SimOptions();
    o.model.contact_timeconst *= f;
    v.push_back({"contact softness x" + std::to_string(f), o});
  }
  return v;
}

void CallersWarning(const char*) {}

TEST_F(BallLiftSim, TheDefaultLiftHoldsAndCarriesTheBall) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  // The simulation's MuJoCo hooks are in place only while it runs: the caller's come back.
  mju_user_warning = CallersWarning;
  for (const auto& [name, o] : Variations()) {
    const SimReport r = SimulateGrasp(*hand_, *ball_, *lift_, *plan_, o);
    EXPECT_EQ(mju_user_warning, &CallersWarning) << name;
    EXPECT_EQ(mju_user_error, nullptr) << name;
    EXPECT_TRUE(r.passed) << name << ": " << r.reason << "\n" << Phases(r);
    EXPECT_LT(r.tracking_error, o.max_tracking_error) << name;
    EXPECT_EQ(r.fingers_in_contact.size(), hand_->fingers.size()) << name;
    EXPECT_TRUE(r.other_links_in_contact.empty()) << name;
    EXPECT_LT(r.max_penetration, 2e-3) << name;
  }
}

// A plain position servo executing the plan's targets: from the pre-grasp along the approach,
// the squeeze, the lift; with the stiffness the targets assume, and halved and doubled.
TEST_F(BallLiftSim, APositionServoExecutingTheSqueezeTargetsLiftsTheBall) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  ASSERT_EQ(plan_->squeeze.size(), hand_->num_dofs());
  for (double scale : {0.5, 1.0, 2.0}) {
    SimOptions o;
    o.controller = Controller::kPosition;
    o.servo_scale = scale;
    const SimReport r = SimulateGrasp(*hand_, *ball_, *lift_, *plan_, o);
    EXPECT_TRUE(r.passed) << "stiffness x" << scale << ": " << r.reason << "\n" << Phases(r);
    ASSERT_FALSE(r.phases.empty());
    EXPECT_EQ(r.phases.front().name, "approach");
    EXPECT_EQ(r.fingers_in_contact.size(), hand_->fingers.size()) << scale;
  }
  // Targets that do not press (the grasp itself) leave nothing to hold the ball with.
  planner::PlanResult slack = *plan_;
  slack.squeeze = slack.q;
  for (planner::ProfilePoint& w : slack.profile) w.squeeze = w.q;
  SimOptions o;
  o.controller = Controller::kPosition;
  const SimReport r = SimulateGrasp(*hand_, *ball_, *lift_, slack, o);
  EXPECT_FALSE(r.passed) << Phases(r);
}

// Without the fingers that can push it up, the ball falls (the simulation sees a failed grasp).
TEST_F(BallLiftSim, OpeningTheSupportingFingersDropsTheBall) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  const std::vector<int> fingers = SupportingFingers();
  ASSERT_FALSE(fingers.empty());
  ASSERT_LT(fingers.size(), hand_->fingers.size()) << "some fingers stay closed";
  const planner::PlanResult opened = Opened(fingers);
  for (const auto& [name, o] : Variations()) {
    const SimReport r = SimulateGrasp(*hand_, *ball_, *lift_, opened, o);
    EXPECT_FALSE(r.passed) << name << ", " << fingers.size() << " supporting fingers opened: " << Phases(r);
  }
}

TEST_F(BallLiftSim, BackingEveryFingerOffDropsTheBall) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  const planner::PlanResult backed = BackedOff(0.02);
  for (const auto& [name, o] : Variations()) {
    const SimReport r = SimulateGrasp(*hand_, *ball_, *lift_, backed, o);
    EXPECT_FALSE(r.passed) << name << ": " << Phases(r);
    EXPECT_TRUE(r.fingers_in_contact.empty()) << name;
  }
}

TEST_F(BallLiftSim, AWrenchTheGraspCannotResistFails) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  // 20 N sideways: the RE 25 joints (1.05 N m) cannot resist that with these contacts.
  planner::Task shove = *lift_;
  shove.disturbances = {(VectorXd(6) << 20, 0, 0, 0, 0, 0).finished()};
  for (const auto& [name, o] : Variations()) {
    const SimReport r = SimulateGrasp(*hand_, *ball_, shove, *plan_, o);
    EXPECT_FALSE(r.passed) << name;
    bool failed_disturbance = false;
    for (const PhaseResult& p : r.phases)
      failed_disturbance = failed_disturbance || (p.name.rfind("disturbance", 0) == 0 && !p.passed);
    EXPECT_TRUE(failed_disturbance) << name << ": " << Phases(r);
  }
}

TEST_F(BallLiftSim, TheTrajectoryKeepsEveryFingertipOnTheMovedBall) {
  ASSERT_TRUE(plan_->ok()) << plan_->reason;
  ASSERT_EQ(static_cast<int>(plan_->profile.size()), lift_->steps + 1);
  for (const planner::ProfilePoint& w : plan_->profile) {
    const geometry::HandState s = geometry::ForwardKinematics(*hand_, w.q, w.base);
    for (const geometry::Finger& fi : hand_->fingers) {
      const Eigen::Vector3d c = w.object_pose.inverse() * (s.link_pose[fi.tip_link] * fi.tip_point);
      // The analytic sphere (radius 0.1 m, centred at the object origin) and the mesh.
      EXPECT_NEAR(c.norm() - 0.1 - fi.tip_radius, 0.0, 1e-3) << fi.name << " at s = " << w.s;
      EXPECT_NEAR(ball_->surface->Touch(c, fi.tip_radius).distance, 0.0, 1e-3) << fi.name << " at s = " << w.s;
    }
  }
}

TEST(Mjcf, EveryShippedHandAndObjectCompiles) {
  for (const char* h : {"paper_hand.yaml", "paper_hand_urdf.yaml", "allegro_right.yaml"}) {
    const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/" + h);
    for (const char* o : {"ball", "box", "cylinder", "mug"}) {
      const planner::ObjectModel object = planner::LoadObject(kData + "/configs/objects/" + o + ".yaml");
      const MjcfModel m = BuildMjcf(hand, object, object.mass, object.friction, 0.0);
      EXPECT_EQ(m.object_convex, std::string(o) != "mug") << o;
      EXPECT_FALSE(m.xml.empty());
      // One hinge per revolute joint, one motor per dof.
      size_t hinges = 0, motors = 0;
      for (size_t p = 0; (p = m.xml.find("type=\"hinge\"", p)) != std::string::npos; ++p) ++hinges;
      for (size_t p = 0; (p = m.xml.find("<motor ", p)) != std::string::npos; ++p) ++motors;
      EXPECT_EQ(static_cast<int>(hinges), hand.num_dofs()) << h;
      EXPECT_EQ(static_cast<int>(motors), hand.num_dofs()) << h;
    }
  }
}

TEST(TorqueLimit, FollowsTheRangeAtTheJointsSpeed) {
  // The RE 25 + 1:40 continuous range: (0,0), (1.052,0), (1.052,22.25), (0,25.03).
  const OperatingRange r = OperatingRange::Uniform({{0, 0}, {1.052, 0}, {1.052, 22.2532}, {0, 25.028}});
  EXPECT_NEAR(TorqueLimit(r, true, 0.0), 1.052, 1e-12);
  EXPECT_NEAR(TorqueLimit(r, true, 10.0), 1.052, 1e-12);
  EXPECT_NEAR(TorqueLimit(r, true, 23.64), 1.052 * (25.028 - 23.64) / (25.028 - 22.2532), 1e-9);
  EXPECT_NEAR(TorqueLimit(r, false, -23.64), 1.052 * (25.028 - 23.64) / (25.028 - 22.2532), 1e-9);
  EXPECT_EQ(TorqueLimit(r, true, 30.0), 0.0);  // beyond the no-load speed the motor cannot drive
}

}  // namespace
}  // namespace tvmmp::sim
