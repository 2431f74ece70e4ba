// A planned grasp executed in MuJoCo (2.2.2, C API): does it hold the object, does it carry out
// the task, does it resist the task's wrenches?
//
// The scene is built by BuildMjcf (mjcf.h) from the same hand, object and table the planner
// used. Each dof is driven by a joint servo
//     tau = kp (q_ref - q) + kd (qdot_ref - qdot) [+ gravity and Coriolis of the hand's links]
//           [+ tau_hold],
// clipped at every step to the torques its operating range allows at the joint's present
// speed (so a joint cannot exceed its speed, nor push harder than its motor); kp is the
// stiffness the plan's squeeze targets assume (PlanResult::servo_stiffness, by default the
// joint's largest torque at 0.1 rad) times `servo_scale`. What makes the fingers press, by the
// controller chosen:
//   kForce (default): q_ref is the planned joint vector, the servo compensates the links'
//     gravity, and tau_hold = sum J_i^T f_i presses the fingertips that touch at the start with
//     the contact forces f_i that hold the object against its weight deepest inside their
//     friction pyramids (8 sides, inscribed in MuJoCo's elliptic cone), within `force_budget`
//     of every joint's torque limit: the grasp the metric scored, executed by an impedance
//     controller;
//   kPosition: a plain position servo (no feedforward, no gravity compensation) executing the
//     plan's targets: the pre-grasp, along the approach path to the grasp, then the squeeze
//     targets q + K^-1 (J^T f + g) (tvmmp/planner/servo.h) and every waypoint's own along the
//     task. A plan without them (an older result) gets the same targets computed here.
//
// The phases, each from the state the grasp phase leaves:
//   approach     kPosition only (and `approach`), when the plan has an approach path: the hand from the
//                pre-grasp along the path (joints within approach_joint_speed, the wrist within
//                approach_speed and approach_turn_rate) to the grasp, the object
//                resting on the table; it must stay within max_displacement;
//   grasp        the hand at the planned joint angles (and wrist), the object resting on the
//                table at its planned pose; the servos close over close_time (kPosition: to
//                the squeeze targets) and settle;
//   hold         the table is removed (it no longer touches the object) for hold_time: the
//                object must stay within max_displacement and max_rotation of where it was;
//   disturbance  for every REFS vertex w_k that is not the weight alone: the table removed,
//                w_k minus the weight applied to the object as an external wrench (gravity
//                supplies the weight), ramped in and held for disturbance_time;
//   task         the planned trajectory: wrist and joint references through the waypoints
//                (the object's planned poses), no faster than speed_fraction of any joint's
//                top speed, then end_time at the last waypoint; the object must follow the
//                planned poses within max_tracking_error. Skipped for a task without motion.
// The grasp passes when every phase does. Frames and units: world frame, SI.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/planner/task.h"
#include "tvmmp/sim/mjcf.h"

namespace tvmmp::sim {

enum class Controller { kForce, kPosition };
const char* ToString(Controller c);

struct SimOptions {
  ModelOptions model;
  Controller controller = Controller::kForce;
  /// kForce: the fraction of each joint's torque limit the holding forces may use (the rest
  /// is left to the servo's corrections and the task's motion).
  double force_budget = 0.5;
  /// The servos' stiffness is this times the one the plan's targets assume (below 1: a softer
  /// servo than planned for; the targets then press less than planned).
  double servo_scale = 1.0;
  /// kd = 2 zeta sqrt(kp M_ii), M_ii the joint's own inertia (links and rotor) at the grasp.
  double servo_damping_ratio = 1.0;
  /// kForce: the servo adds the torques holding the hand's own links against gravity (g_f).
  bool gravity_compensation = true;
  /// kPosition's approach: the wrist's top speed [m/s] and turn rate [rad/s], and the joints'
  /// top speed [rad/s or m/s] (at most speed_fraction of their own).
  double approach_speed = 0.2, approach_turn_rate = 1.0, approach_joint_speed = 1.0;
  /// kPosition: execute the approach from the pre-grasp (false: start at the grasp, as kForce).
  bool approach = true;
  /// [s] Phase durations.
  double close_time = 0.3, settle_time = 0.3, hold_time = 2.0, disturbance_time = 1.0, end_time = 0.5;
  /// [s] The shortest time the task's trajectory is executed in.
  double min_task_time = 1.0;
  /// The fraction of each joint's top speed its reference may move at along the trajectory.
  double speed_fraction = 0.5;
  /// Verdicts: the object's largest displacement [m] and rotation [rad] in the hold and
  /// disturbance phases, and its largest distance from the planned pose along the task [m].
  double max_displacement = 0.01, max_rotation = 0.1745, max_tracking_error = 0.01;
  /// A phase stops early once the object is this far from its reference [m] (it has fallen).
  double fall_distance = 0.05;
  /// The simulated friction is the plan's times this: below 1, the real friction is lower than
  /// the one the grasp was planned for (a test of its friction margin).
  double friction_scale = 1.0;
  /// The object as modelled (MakeObjectGeometry(object, model)), shared by the simulations of
  /// one object; null: computed for each.
  std::shared_ptr<const ObjectGeometry> object_geometry;
  /// False with the reason in *why for a non-positive scale, speed, tolerance or duration.
  bool IsValid(std::string* why) const;
};

struct PhaseResult {
  std::string name;  ///< "approach", "grasp", "hold", "disturbance <k>", "task"
  bool passed = false;
  double displacement = 0.0;        ///< [m] the object's largest distance from the phase's reference
  double rotation = 0.0;            ///< [rad] its largest rotation from it
  double final_displacement = 0.0;  ///< [m] at the end of the phase
  double duration = 0.0;            ///< [s] simulated
  std::string why;                  ///< what failed (empty when passed)
};

/// One sample of the object's motion (every 10 ms).
struct SimSample {
  double t = 0.0;             ///< [s] since the start of the phase
  int phase = 0;              ///< index into SimReport::phases
  double displacement = 0.0;  ///< [m] from the phase's reference pose
};

struct SimReport {
  bool passed = false;
  std::string reason;  ///< the first phase that failed and why; empty when passed
  std::vector<PhaseResult> phases;
  double tracking_error = 0.0;                      ///< [m] task: largest distance of the object from its planned pose
  double tracking_rotation = 0.0;                   ///< [rad] task: largest rotation from it
  double max_penetration = 0.0;                     ///< [m] deepest hand-object contact MuJoCo reported, any phase
  std::vector<std::string> fingers_in_contact;      ///< fingers whose tip link touches the object at the end
  std::vector<std::string> other_links_in_contact;  ///< other links touching the object at the end
  /// [m] At the start: the largest difference between MuJoCo's fingertip-object contact
  /// distance and the exact one (sphere of the tip against the mesh); NaN without contacts.
  double contact_model_error = std::numeric_limits<double>::quiet_NaN();
  double simulated_seconds = 0.0, wall_seconds = 0.0;
  std::vector<SimSample> series;
  /// The state at the end of the last phase (for drawing).
  Eigen::VectorXd final_q;
  Eigen::Isometry3d final_base = Eigen::Isometry3d::Identity(), final_object_pose = Eigen::Isometry3d::Identity();
  bool object_convex = true;
  int object_pieces = 1;
  std::vector<std::string> notes;
};

/// Simulates a planned grasp (plan.ok()) of `object` by `hand` for `task`. Throws Error for a plan
/// that does not fit the hand (wrong q size, no trajectory) or a model MuJoCo rejects; a grasp
/// that drops the object is a result (passed = false with the reason).
SimReport SimulateGrasp(const geometry::Hand& hand, const planner::ObjectModel& object, const planner::Task& task,
                        const planner::PlanResult& plan, const SimOptions& options = {});

using geometry::TorqueLimit;

}  // namespace tvmmp::sim
