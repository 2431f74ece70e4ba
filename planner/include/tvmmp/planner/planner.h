// plan-grasp's engine. OMPL samples hand configurations (joints, and the wrist pose for a free
// hand) through a valid-state sampler that picks contact locations on the object's surface
// and solves IK to touch them with the fingertips; FCL checks that nothing penetrates the
// object, the table or another finger and that every fingertip is in the contact band; the
// metric scores each grasp by TVMMP (one workspace per thread, on all cores); the best grasps
// are followed along the task's trajectory, an OMPL planner finds the approach from the open
// pose, and NLopt moves the contacts on the surface to raise the minimum TVMMP along the
// trajectory.
//
// Frames and units: world frame, SI units. The table is the plane z = table height; the
// object starts resting on it.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/planner/object.h"
#include "tvmmp/planner/rejection.h"
#include "tvmmp/planner/servo.h"
#include "tvmmp/planner/task.h"

namespace tvmmp::planner {

struct PlanResult;

/// The verdict of a check of a finished grasp beyond the planner's own (a physics simulation).
struct GraspCheck {
  bool passed = false;
  std::string summary;  ///< one line: what was checked, and what failed
};

/// How many candidates, and how they are drawn.
struct SearchOptions {
  int max_candidates = 1500;  ///< candidates sampled (each: contacts, IK, checks, TVMMP)
  /// While fewer than `min_valid` of the candidates sampled are valid, up to `extra_batches`
  /// further batches of `max_candidates` (a hand or object on which few proposals hold).
  int min_valid = 8, extra_batches = 3;
  int profile_candidates = 128;  ///< best-scored grasps followed along the trajectory per batch
  int finger_poses = 12;         ///< random finger poses tried per placement attempt
  int place_attempts = 8;        ///< a free hand: placement attempts per finger and candidate
  int wrist_attempts = 100;      ///< a free hand: wrist draws until the open hand clears the table
  /// A free hand's candidates are proposed two ways: finger by finger (each finger at the
  /// surface point nearest one of `finger_poses` random poses) and whole (every finger closed
  /// from the open pose towards a point inside the object until it touches):
  /// `max_candidates` the first way, then `whole_candidates` the second. Further batches
  /// (`extra_batches`) give each kind the share of the 16 best valid candidates it gave.
  int whole_candidates = 300;
  /// A free hand whose fingers stand on the palm (they close around the object, as the
  /// coupled, Barrett and paper hands do) with no valid candidate after all of those batches:
  /// `rescue_candidates` more, proposed whole. For such hands the whole proposals are the ones
  /// that find the rare grasps of small, thin or boxy objects; a hand whose fingers lie along
  /// the palm gains nothing from them (measured: planner/README.md, "Sampling").
  int rescue_candidates = 6000;
  /// A fixed hand's finger-placement library: rounds of `library_round` attempts per finger,
  /// at most `library_rounds`, until every finger has `library_target` placements it can follow
  /// along the trajectory.
  int library_round = 100, library_target = 40, library_rounds = 200;
  /// Local search after sampling: coordinate ascent on TVMMP from the best `ascent_starts`
  /// distinct candidates, replacing one finger's placement at a time (each library entry for a
  /// fixed hand; `ascent_variants` fresh placements per finger for a free hand), at most
  /// `ascent_sweeps` sweeps over the fingers. 0 starts: none.
  int ascent_starts = 8, ascent_sweeps = 2, ascent_variants = 8;
  bool IsValid(std::string* why) const;
};

/// What counts as a contact, and how much margin a grasp keeps.
struct ContactOptions {
  geometry::ContactBand band;  ///< contact band and penetration tolerance
  /// [m] Fingertip contacts closer than this to a sharp edge of the mesh (geometry::kSharpEdgeAngle)
  /// are not used: there a small slip turns the contact normal by the edge's angle. 0: edge
  /// contacts are kept, with their physical normal.
  double sharp_edge_margin = 0.004;
  /// [m] Every link other than a touching fingertip keeps at least this distance from the object
  /// (the metric models the fingertip contacts only; a link that touched would carry load).
  double link_clearance = 0.002;
  /// Friction safety factor k >= 1: grasps are planned with mu / k, so that they still hold when
  /// the real friction is lower than the object's nominal one. < 0: the task's (default 1.5).
  double friction_safety = -1.0;
  bool IsValid(std::string* why) const;
};

/// The approach from the open pose (OMPL's RRT-Connect, then greedy shortcutting).
struct ApproachOptions {
  int iterations = 300;  ///< RRT-Connect iterations per query of a fixed hand's finger (the budget)
  /// A free hand's query (wrist and every joint at once: 6 + n dimensions). The Shadow hand's
  /// box lift finds no approach within 300 and finds one within 3000.
  int free_iterations = 3000;
  /// A fixed hand's placement enters the library only when its finger reaches it from the open
  /// pose (the other fingers open) within this many iterations (0: no such check). The
  /// approaches found take few; the check drops placements in pockets of the joint space the
  /// object cuts off (on the ball with the paper hand, the best-scoring combinations were all
  /// such, and every approach to them failed).
  int library_iterations = 60;
  /// [s] safety cap per query (per finger for a fixed hand; 4x for a free hand's wrist): each
  /// query stops at `iterations`, so the approach does not depend on the machine's speed unless
  /// a query runs into this cap (8x this value).
  double time_cap = 1.0;
  double check_resolution = 0.005;  ///< OMPL's motion-check resolution (fraction of the space's extent)
  double back_off = 0.1;            ///< [m] a free hand starts this far beyond the object's bounding sphere
  bool IsValid(std::string* why) const;
};

/// NLopt's refinement of the contacts on the surface (maximises the minimum TVMMP along the
/// trajectory).
struct RefineOptions {
  int evaluations = 60;  ///< objective evaluations per round (0: no refinement)
  /// Rounds per start: each a new BOBYQA run in the box about the best grasp so far, while the
  /// previous round improved. One by default: the gradient ascent goes on from it (3 rounds
  /// without the ascent reached the same grasps of the ball in twice the time).
  int rounds = 1;
  double step = 0.01;  ///< [m]: the contacts move within +-2 steps on the surface
  /// Refinement starts: the best grasp and the next best ones whose contacts differ from every
  /// start taken by more than `distinct` (each start needs its own approach). Three raise a
  /// free hand's grasps (the Allegro box, seed 1: 0.147 with one start, 0.158 with three; the
  /// LEAP mustard bottle 0.221 and 0.255, 3.4 s more), but the Shadow soup can and banana so
  /// refined fell in simulate-grasp's hold: one by default.
  int starts = 1;
  double distinct = 0.01;  ///< [m] the largest contact displacement that makes two grasps distinct
  /// Gradient ascent after the BOBYQA rounds, at most this many steps (0: none). TVMMP's
  /// gradient with respect to the contacts is the binding LP's duals (envelope theorem) chained
  /// through the surface, the hand's IK and kinematics; at a kink of the minimum over
  /// waypoints and pairs the step follows the least-norm element of the hull of the gradients
  /// of every piece within 2 % of the minimum (then 0.5 %, then the binding piece alone), with a
  /// backtracking line search from `step` (doubling after a success, at most 2 steps).
  int ascent_steps = 40;
  bool IsValid(std::string* why) const;
};

struct PlannerOptions {
  std::uint64_t seed = 1;
  /// [s] for the whole run: placements, sampling, local search, the profiles, approaches and
  /// refinement each stop when it is reached (the grasp in progress finishes); the best grasp
  /// found by then is returned, or no grasp with a reason naming the limit.
  double time_limit = 60.0;
  int threads = 0;  ///< 0: all cores
  /// Grasps returned: the best and up to num_grasps - 1 alternatives (PlanResult::alternatives),
  /// each with its approach, their contacts more than `grasp_distance` [m] apart (the largest
  /// displacement of a finger's contact between two grasps).
  int num_grasps = 1;
  double grasp_distance = 0.01;
  SearchOptions search;
  ContactOptions contact;
  ApproachOptions approach;
  RefineOptions refine;
  std::ostream* progress = nullptr;  ///< progress lines (candidates, best so far), or none
  /// A check of every grasp before it is returned, e.g. a physics simulation (plan-grasp
  /// --simulate passes tvmmp::sim's): called with the grasp as it would be returned (joint
  /// angles, wrist, contacts, trajectory, approach). The best of the first `verify_candidates`
  /// grasps with an approach that passes is returned (and refined only when the refined grasp
  /// passes too); none passing is a no_grasp result. Empty: no check. Called from the planning
  /// thread only.
  std::function<GraspCheck(const PlanResult&)> verify;
  int verify_candidates = 8;
  /// False with the offending option named in `why` (e.g. "search.max_candidates = -1: must be
  /// at least 0"); PlanGrasp throws Error with that message.
  bool IsValid(std::string* why) const;
};

struct PlannedContact {
  std::string finger, link;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world, on the object surface [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< world, unit, into the object
  ContactState state = ContactState::kF;
  bool environment = false;  ///< a table D-point
  /// [N] on the object, world: the force the squeeze targets press with (servo.h); zero for the
  /// table and for D-points.
  Eigen::Vector3d holding_force = Eigen::Vector3d::Zero();
  /// The point of the tip link that touches, in that link's frame [m], and whether it is on the
  /// finger's tip sphere (else on the rest of the tip link's geometry: geometry/tip.h).
  Eigen::Vector3d link_point = Eigen::Vector3d::Zero();
  bool on_tip_sphere = true;
};

/// One waypoint of the trajectory the planner followed: where the object is, where the hand is,
/// and the grasp's TVMMP there. A simulator (or a robot) executes the task from these.
struct ProfilePoint {
  double s = 0.0;                                                 ///< 0..1 along the trajectory
  double tvmmp = 0.0;                                             ///< [m/s or rad/s, as the RVDS]
  Eigen::VectorXd q;                                              ///< joint angles [rad or m, the hand's q order]
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();         ///< the hand's base (wrist) pose
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();  ///< the object's planned pose
  /// Position servo targets here [rad or m]: q + K^-1 (J^T f + g), pressing the fingertips with
  /// the forces f that hold the object (servo.h, PlanResult::servo_stiffness).
  Eigen::VectorXd squeeze;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoGrasp;
  bool ok() const { return status == PlanStatus::kOk; }
  /// Why no grasp, when not ok. kUnreachable: no candidate could even touch the object (no
  /// reachable surface point, or IK failed for all): an input problem rather than a search outcome.
  std::string reason;
  std::uint64_t seed = 0;
  double tvmmp = 0.0;      ///< at the start pose
  double min_tvmmp = 0.0;  ///< over the trajectory
  std::vector<ProfilePoint> profile;
  Eigen::VectorXd q;                                       ///< joint angles at the start pose
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< the hand's base (wrist) pose
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();
  std::vector<PlannedContact> contacts;  ///< fingers, then table D-points; start pose
  /// What a position-controlled hand executes: the pre-grasp (the approach path's first
  /// waypoint), the grasp (q, base), then `squeeze`: servo targets [rad or m] that press the
  /// fingertips with the forces holding the object's weight deepest inside the friction
  /// pyramids within half the torque limits, and at half and twice the stiffness too where the
  /// torque limits allow (servo.h), for servos of stiffness
  /// `servo_stiffness` [N m/rad or N/m, per q entry]. Every waypoint has its own (ProfilePoint).
  Eigen::VectorXd squeeze, servo_stiffness;
  /// The squeeze targets run by servos softer and stiffer than `servo_stiffness`
  /// (SqueezeOptions::stiffness_scales, 0.5 and 2): whether the contact forces stay inside the
  /// friction cones and the torque limits, and how far the object settles (servo.h).
  std::vector<ServoScaleCheck> servo_scales;
  std::vector<Eigen::VectorXd> approach_path;    ///< joint waypoints, open pose to grasp
  std::vector<Eigen::Isometry3d> approach_base;  ///< wrist poses along it (free hands)
  GraspSystem system;                            ///< the start-pose grasp, as scored
  double object_mass = 0.0;
  double friction = 0.0;         ///< mu of the fingers on the object (the task's, or the object's)
  double friction_safety = 1.0;  ///< k: the grasp was planned (and `system` built) with friction / k
  /// The smallest mu at which the grasp still holds every REFS vertex within the torque limits,
  /// over every waypoint of the trajectory (NaN: no mu up to 100 x friction holds it).
  double required_friction = 0.0;
  /// What ranked the returned grasp among the others: "min_tvmmp" (the minimum TVMMP along the
  /// trajectory, larger first), or "required_friction" when that minimum is 0 for every grasp
  /// followed in its batch (the fingers cannot move the object along the RVDS at all, as the
  /// Barrett hand's on a lift): then grasps are ranked by the friction they need to hold every
  /// REFS vertex within the torque limits at every waypoint, smaller first.
  std::string ranked_by;
  double table_height = 0.0;
  int sampled = 0, scored = 0;
  /// A free hand: of the candidates sampled, those proposed as a whole grasp, and how many of
  /// them were valid (SearchOptions::whole_candidates).
  int whole_sampled = 0, whole_valid = 0;
  std::map<Rejection, int> rejected;  ///< by reason (ToString gives the keys)
  StopReason stopped_by = StopReason::kMaxCandidates;
  double refine_before = 0.0, refine_after = 0.0;
  int refine_evaluations = 0;            ///< objective evaluations (BOBYQA and line searches)
  int refine_gradients = 0;              ///< TVMMP gradients taken by the ascent
  int refine_starts = 0;                 ///< refinement starts made (RefineOptions::starts)
  double seconds_to_first_valid = -1.0;  ///< [s] from the start of the run (-1: none)
  /// [s] durations of the run's stages, in the order they run: setup, placements (fixed hands),
  /// sampling, profile, approach, verification (with a check), refinement, result; they add
  /// up to `total`.
  std::map<std::string, double> timings;
  std::vector<std::string> notes;
  /// PlannerOptions::num_grasps > 1: the next best distinct grasps, ranked by min_tvmmp (not
  /// refined; refinement is for the returned grasp).
  struct Alternative {
    double tvmmp = 0.0, min_tvmmp = 0.0;
    Eigen::VectorXd q, squeeze;
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    std::vector<PlannedContact> contacts;
    std::vector<ProfilePoint> profile;
    std::vector<Eigen::VectorXd> approach_path;
    std::vector<Eigen::Isometry3d> approach_base;
  };
  std::vector<Alternative> alternatives;
  /// The checks of PlannerOptions::verify, in the order made (min TVMMP of the grasp checked and
  /// the verdict), and which of them is the returned grasp's (-1: none).
  struct Check {
    double min_tvmmp = 0.0;
    bool refined = false;
    GraspCheck verdict;
  };
  std::vector<Check> checks;
  int check = -1;
};

/// Plans a grasp. Bad input (options that fail PlannerOptions::IsValid, a task naming a finger
/// the hand lacks, an open pose that collides) throws Error; finding nothing is a result
/// (status kNoGrasp or kUnreachable, with the reason and the counts).
PlanResult PlanGrasp(const geometry::Hand& hand, const ObjectModel& object, const Task& task,
                     const PlannerOptions& options = {});

/// Evaluates a given grasp for a task, as the planner scores its candidates: the hand at joint
/// angles `q` [rad or m, the hand's q order] with its base at `base` (world; ignored for a fixed
/// hand, which stays at its own base pose), one fingertip contact point per finger (world frame,
/// the object at the task's start pose; each is projected onto the mesh for its normal), checked
/// for penetration and the contact band, then followed along the trajectory (fingers by IK).
/// ok with tvmmp, min_tvmmp, profile, contacts and the scored system; or ok = false with the
/// reason (the rejection key and what caused it). Throws Error for a q or contact list of the
/// wrong size or with NaN.
PlanResult EvaluateGrasp(const geometry::Hand& hand, const ObjectModel& object, const Task& task,
                         const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                         const std::vector<Eigen::Vector3d>& contacts, const PlannerOptions& options = {});

/// The start pose of the object for a task: resting on the table at the task's xy and yaw.
Eigen::Isometry3d RestingPose(const ObjectModel& object, const Task& task, double table_height);

/// Where the resting object touches the table: the corners of its support polygon (world).
std::vector<Eigen::Vector3d> TableContacts(const ObjectModel& object, const Eigen::Isometry3d& pose,
                                           double table_height);

}  // namespace tvmmp::planner
