// Hands as kinematic trees: revolute, prismatic and fixed joints with limits, link frames, link
// masses and centres of mass, collision geometry per link, an operating range per joint.
// Loaded from the project's YAML (`format: tvmmp-hand/1`, configs/hands/) or from URDF
// (liburdfdom), see LoadHand().
//
// Frames and units: SI (m, kg, rad, N m, rad/s). Every link has a frame; a joint's `origin` is
// the pose of the joint frame in its parent link's frame at q = 0 (URDF's convention), the
// child link's frame is the joint frame moved by q about (revolute) or along (prismatic) the
// joint's unit `axis`, given in the joint frame. The root link sits at the hand's base pose in
// the world: fixed for a hand mounted on the table, chosen by the planner for a free hand.
// Gravity is 9.81 m/s^2 along world -z.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/metric/operating_range.h"
#include "tvmmp/metric/types.h"

namespace tvmmp::geometry {

constexpr double kGravity = 9.81;  ///< [m/s^2], along world -z

enum class JointType { kRevolute, kPrismatic, kFixed };
const char* ToString(JointType t);

/// One collision body of a link: a shape placed in the link frame.
struct LinkCollision {
  LinkShape shape;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< shape frame in the link frame
};

/// A visual mesh of a link (for scene export; not loaded by the hand loader).
struct LinkVisual {
  std::string mesh_path;  ///< absolute, or relative to the working directory
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

struct HandLink {
  std::string name;
  int parent_joint = -1;                              ///< index into Hand::joints; -1 for the root
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass, link frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the com, link axes [kg m^2]
  std::vector<LinkCollision> collision;
  std::vector<LinkVisual> visual;
};

struct HandJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  int parent_link = -1, child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< joint frame in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< unit, joint frame
  /// Index into q, the hand's actuated coordinates (metric/spec.md section 8); -1 for a fixed joint. A
  /// coupled joint has its master's index: its value is multiplier * q[dof] + offset.
  int dof = -1;
  /// A coupled (URDF <mimic>) joint: the joint it follows and q_this = m q_that + c as written
  /// (empty: actuated). Chains of mimics are composed into multiplier and offset by Finalize().
  std::string mimic;
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
  double multiplier = 1.0, offset = 0.0;  ///< composed: q_joint = multiplier * q[dof] + offset
  /// Limits [rad or m]. For an actuated joint that drives coupled joints, Finalize() narrows them
  /// to the coordinate range that keeps every driven joint within its own limits too.
  double lower = 0.0, upper = 0.0;
  double effort = 0.0, velocity = 0.0;  ///< URDF limits [N m or N, rad/s or m/s]; 0: not given
  std::string actuator;                 ///< actuator name; empty: the box range of effort and velocity
  OperatingRange range;                 ///< the joint's torque-velocity operating range
  std::string range_source;             ///< where the range came from, for reports
  /// [N m/rad or N/m] The stiffness of the joint's position servo, tau = K (q_target - q): the
  /// squeeze targets of a grasp (q_squeeze = q + K^-1 tau_hold) assume it. 0: not given, then
  /// Hand::ServoStiffness's default.
  double servo_stiffness = 0.0;
};

/// [rad or m] The default position servo: its torque reaches the largest torque of the joint's
/// operating range at this error (K = tau_max / 0.1 rad), a stiff servo that saturates gently,
/// as a geared motor under position control.
inline constexpr double kDefaultServoSaturation = 0.1;

/// The largest |torque| of an operating range over its four quadrants [N m or N].
double LargestTorque(const OperatingRange& range);
/// The largest torque [N m] a joint's range allows at speed |qdot| in the quadrant of (sign
/// of the torque, sign of qdot): 0 beyond the range's speed. `positive`: the torque's sign.
double TorqueLimit(const OperatingRange& range, bool positive, double qdot);

/// A finger: the chain from the root to its tip link, and a tip point on that link.
struct Finger {
  std::string name;
  int tip_link = -1;
  Eigen::Vector3d tip_point = Eigen::Vector3d::Zero();  ///< link frame [m]
  /// The fingertip touches as a sphere of this radius around tip_point (the capsule's end cap,
  /// the rounded tip) [m]; 0: a point.
  double tip_radius = 0.0;
  std::vector<int> dofs;  ///< q indices on the chain, root first
  /// The dofs of `dofs` that move no other finger's tip (a finger's own joints; a wrist or a
  /// coupling across fingers is shared). The planner places a finger by these alone.
  std::vector<int> own_dofs;
};

enum class Mount { kFixed, kFree };

class Hand {
 public:
  std::string name;
  std::string source;  ///< file it was loaded from
  Mount mount = Mount::kFixed;
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  ///< root link in the world
  std::vector<HandLink> links;                                  ///< links[0] is the root
  std::vector<HandJoint> joints;                                ///< parents before children
  std::vector<int> dof_joint;                                   ///< the actuated joint of each q entry
  std::vector<Finger> fingers;
  std::vector<std::string> notes;  ///< what the loader assumed (e.g. box ranges), one line each
  /// The open pose the approach to a grasp starts from (default: 0 clamped into the limits).
  Eigen::VectorXd open_pose;
  /// Where the table is for a fixed hand, in world z [m] (the paper's hand stands on it with
  /// its joint axes one link radius above it). Tasks may override it.
  double table_height = 0.0;

  /// Actuated coordinates (one per motor): the movable joints less the coupled ones.
  int num_dofs() const { return static_cast<int>(dof_joint.size()); }
  /// Whether any joint is coupled to another (q has fewer entries than the movable joints).
  bool coupled() const;
  /// The value of every joint (index into joints; 0 for fixed ones) for actuated coordinates q.
  Eigen::VectorXd JointValues(const Eigen::VectorXd& q) const;
  /// The coupling q_joints = M q + c of metric/spec.md section 8 over the movable joints in joint order
  /// (movable x num_dofs); `c` optional.
  Eigen::MatrixXd CouplingMatrix(Eigen::VectorXd* c = nullptr) const;
  /// The link all fingers' chains share that lies farthest from the root (the palm); 0 when
  /// the hand has no fingers.
  int PalmLink() const;
  const HandJoint& dof(int i) const { return joints[dof_joint[i]]; }
  /// The position servo stiffness of dof i [N m/rad or N/m]: the hand file's `servo` entry, else
  /// LargestTorque(range) / kDefaultServoSaturation.
  double ServoStiffness(int i) const;
  /// ServoStiffness of every dof, in q order.
  Eigen::VectorXd ServoStiffnesses() const;
  /// Index of a link, or -1.
  int FindLink(const std::string& link_name) const;
  /// Index of a link; throws Error "hand '<name>' has no link '<link>' (links: ...)".
  int LinkIndex(const std::string& link_name) const;
  int FindFinger(const std::string& finger_name) const;
  Eigen::VectorXd LowerLimits() const;
  Eigen::VectorXd UpperLimits() const;
  /// q clamped into the limits.
  Eigen::VectorXd Clamp(const Eigen::VectorXd& q) const;
  /// The dofs on the chain from the root to `link`, root first.
  std::vector<int> ChainDofs(int link) const;
  /// The finger owning each link: the one finger whose chain (root to tip link) passes through
  /// it; -1 for the palm and for links shared by several fingers' chains.
  std::vector<int> LinkFingers() const;

  /// Checks the tree (one root, every link reached once, unique names, limits lower <= upper,
  /// unit axes, non-negative masses, finite numbers), numbers the dofs, and derives fingers'
  /// dofs. Throws Error naming the offending joint or link. Called by the loaders.
  void Finalize();
};

/// World poses of every link for joint values q (size num_dofs) and a base pose.
struct HandState {
  Eigen::VectorXd q;
  std::vector<Eigen::Isometry3d> link_pose;   ///< link frame in the world
  std::vector<Eigen::Vector3d> joint_origin;  ///< joint frame origin in the world
  std::vector<Eigen::Vector3d> joint_axis;    ///< joint axis in the world (unit)
};

/// Forward kinematics. Throws Error when q has the wrong size or is not finite.
HandState ForwardKinematics(const Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base);
inline HandState ForwardKinematics(const Hand& hand, const Eigen::VectorXd& q) {
  return ForwardKinematics(hand, q, hand.base_pose);
}

/// 3 x num_dofs world-frame Jacobian of the material point of `link` now at `point_world`:
/// its velocity is J qdot (the base held still).
MatrixXd PointJacobian(const Hand& hand, const HandState& state, int link, const Eigen::Vector3d& point_world);
/// 3 x num_dofs angular-velocity Jacobian of `link`.
MatrixXd AngularJacobian(const Hand& hand, const HandState& state, int link);
/// Gravitational potential energy of the links, sum m g z_com [J].
double PotentialEnergy(const Hand& hand, const HandState& state);
/// g_f: the joint torques that hold the links against gravity (the gradient of the potential
/// energy), num_dofs entries [N m or N].
Eigen::VectorXd GravityTorque(const Hand& hand, const HandState& state);

/// One IK task: the material point `point` (link frame) of `link` reaches `target` (world). With
/// `offset` > 0 the point is placed `offset` behind the target along the object normal, so a
/// sphere (or capsule) of that radius around it touches the object at the target. Optionally the
/// link's `tangent_axis` (link frame) is made perpendicular to the object normal (a capsule or
/// segment lies tangent to the surface), or the link's outward `surface_normal` (link frame) is
/// aligned with the object normal (a flat face lies on the surface).
struct IkTarget {
  int link = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_normal = Eigen::Vector3d::Zero();  ///< unit, into the object; zero: none
  double offset = 0.0;
  bool tangent = false;
  Eigen::Vector3d tangent_axis = Eigen::Vector3d::UnitZ();
  bool align = false;
  Eigen::Vector3d surface_normal = Eigen::Vector3d::UnitZ();
};

/// Points of links that IK keeps above a horizontal plane (the table): the point (link frame)
/// stays at least `radius` above `height` (world z).
struct IkFloorPoint {
  int link = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct IkOptions {
  /// Keep these points above floor_height (empty: no floor). Violations are residual rows of
  /// the least squares, so IK fails (with the reason) when the targets need the floor crossed.
  std::vector<IkFloorPoint> floor;
  double floor_height = 0.0;
  /// Dofs IK leaves where q0 has them (empty: every dof may move), num_dofs entries.
  std::vector<bool> locked;
  int max_iterations = 300;
  double position_tolerance = 1e-6;  ///< [m]
  double angle_tolerance = 1e-5;     ///< [rad]
  double angle_weight = 0.05;        ///< [m per rad]: how orientation rows weigh against positions
  double initial_damping = 1e-4;     ///< Levenberg-Marquardt lambda [m^2]
};

struct IkResult {
  bool reached = false;
  Eigen::VectorXd q;            ///< best joint values found, within limits
  double position_error = 0.0;  ///< max over targets [m]
  double angle_error = 0.0;     ///< max over orientation rows [rad]
  int worst_target = -1;        ///< index of the target with the largest error
  int iterations = 0;
  std::string reason;  ///< empty when reached, else which target is out of reach by how much
};

/// Damped least squares (Levenberg-Marquardt with step acceptance) within the joint limits, from
/// q0; all targets at once. Not reaching is a result (reached = false with the reason), not an
/// error; a bad link index or q0 size throws Error.
IkResult SolveIk(const Hand& hand, const Eigen::Isometry3d& base, const std::vector<IkTarget>& targets,
                 const Eigen::VectorXd& q0, const IkOptions& options = {});

/// Fingertips from the kinematic tree and the collision geometry, for a hand file that names
/// none (the rules: configs/hands/README.md). A fingertip is a leaf link with a movable joint
/// between it and the nearest branching of the tree; its tip lies on the nearest link at or
/// above the leaf with collision geometry: the sphere fitting the end of that geometry farthest
/// from the finger's last joint (a sphere's or capsule's own radius; a mesh's osculating sphere
/// at its farthest vertex; a box's or cylinder's half width). One line per leaf in `why`.
/// The hand must be finalized.
std::vector<Finger> InferFingers(const Hand& hand, std::vector<std::string>* why = nullptr);

/// The palm of a hand with fingers, in its root frame: the link the fingers' chains share
/// farthest from the root, the direction the open fingers run in (from their first own joints
/// to their tips), the palm's facing direction (the way flexing moves the tips, across the
/// fingers' direction) and a point of its face (the fingers' bases moved out to the palm link's
/// collision geometry along that normal).
struct PalmFrame {
  int link = 0;
  Eigen::Vector3d finger_dir = Eigen::Vector3d::UnitX();  ///< unit
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();      ///< unit, out of the palm towards the grasp
  Eigen::Vector3d face = Eigen::Vector3d::Zero();         ///< [m]
  /// |mean of the open fingers' unit directions|: 1 when they are parallel. From kParallelFingers
  /// up the normal is the way flexing moves the tips; below it, from the bases to where the
  /// flexed tips meet (fingers spread around the palm, e.g. opposed or radial).
  double parallel = 0.0;
  /// How far the open fingertips stand out in front of the palm's face along the normal [m], at
  /// least 0: about 0 for fingers along the palm, a finger's length for fingers standing on it.
  double reach = 0.0;
};
constexpr double kParallelFingers = 0.6;
PalmFrame InferPalm(const Hand& hand);

/// Loads a hand: `.urdf` through liburdfdom (every joint gets the box range of its URDF effort
/// and velocity limits, noted in Hand::notes), or `format: tvmmp-hand/1` YAML (inline links and
/// joints, or `urdf:` plus actuators per joint). Mesh paths are relative to the file. Throws
/// Error "<file>: <what>" on anything malformed: a missing mesh, a joint without limits, an
/// unknown actuator, a broken tree.
Hand LoadHand(const std::string& path);

}  // namespace tvmmp::geometry
