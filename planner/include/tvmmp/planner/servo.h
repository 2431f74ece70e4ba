// Joint targets for a position-controlled hand: the contact forces that hold the object, and the
// servo targets that make the joints press with them.
//
// A joint position servo of stiffness K pushes with tau = K (q_target - q). At the grasp q, the
// target q_squeeze = q + K^-1 tau_hold makes every joint supply tau_hold = sum_i J_i^T f_i + g_f
// (spec eq. (18)): the torques of the contact forces f_i that hold the object, plus those holding
// the fingers' own links against gravity. The servo is a plain one (no feedforward and no gravity
// compensation of its own); a servo that compensates gravity should subtract K^-1 g_f.
//
// Frames and units: world frame, SI (N, N m, rad, m); forces f_i act on the object.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "tvmmp/geometry/hand.h"

namespace tvmmp::planner {

/// One contact of the holding problem.
struct HoldingContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< where the finger presses [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, into the object
  Eigen::MatrixXd jacobian;                           ///< 3 x n: velocity of the finger's material point there = J qdot
  double mu = 0.0;  ///< friction coefficient; 0: frictionless (force along the normal)
};

struct HoldingForces {
  bool ok = false;
  std::vector<Eigen::Vector3d> forces;  ///< [N] on the object, one per contact
  Eigen::VectorXd torque;               ///< [N m] sum J^T f + g, per joint
  double margin = 0.0;                  ///< [N] the distance s of the forces from the pyramids' faces
  /// The servo stiffness scales the forces also hold at (ServoModel::scales), empty when they
  /// were asked to hold at the nominal stiffness only.
  std::vector<double> robust_scales;
};

/// What the holding problem knows of the servos that will press with the forces: plain joint
/// position servos of stiffness K (no gravity compensation), whose targets make them push with
/// J^T f + g at stiffness K. If the real stiffness is alpha K the fingers and the object settle
/// elsewhere: joints and contacts are springs (the joints K, the fingertip pads a small contact
/// compliance), the contacts stick, and the object moves until it is in equilibrium again. The
/// contact forces are then f(alpha) = M_alpha f + b_alpha (ForcesAtServoScale): for rigid pads,
/// f(alpha) = f_c + alpha (f - f_c), the load carried as the springs share it (f_c) plus alpha
/// times the squeeze.
struct ServoModel {
  Eigen::VectorXd stiffness;     ///< K [N m/rad or N/m], per joint, positive
  std::vector<double> scales;    ///< the alphas at which the forces must hold too
  Eigen::VectorXd lower, upper;  ///< [N m] the torque limits of the scaled servos
  /// The fingertip pads' compliance, as a fraction of the fingers' mean compliance at the
  /// contacts (trace(J K^-1 J^T) / 3F); it keeps the model defined for fingers with fewer than
  /// three joints.
  double pad_compliance = 0.01;
};

/// The affine map f(alpha) = M f + b (3F x 3F, 3F) of ServoModel, for the contacts pressing
/// with the forces f that hold `load` at the nominal stiffness (g: the links' gravity torques).
struct ScaledForces {
  Eigen::MatrixXd M;
  Eigen::VectorXd b;
  /// The object's displacement [v; w] (m, rad; small, about p_O) from where the targets hold it
  /// at stiffness K: dx = D f + d.
  Eigen::MatrixXd D;
  Eigen::VectorXd d;
};
ScaledForces ForcesAtServoScale(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                const Eigen::VectorXd& stiffness, double alpha, double pad_compliance);

/// The contact forces that hold the external wrench `load` ([f; m] about p_O: sum G_i f_i +
/// load = 0) deepest inside their friction pyramids: maximise s subject to every face of each
/// pyramid (`sides` faces inscribed in the cone of mu_i) at least s [N] from f_i, n_i^T f_i >= s,
/// and every joint's torque (J^T f + g)_j within [lower_j, upper_j]. A frictionless contact's
/// force lies along its normal. With `servo` (every contact frictional), the forces
/// f(alpha) the servos press with at each of its scales must satisfy the same pyramid rows
/// with the same s and its torque limits. ok = false (and zero forces) when no forces hold the
/// load.
HoldingForces SolveHoldingForces(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                 const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int sides = 8,
                                 const ServoModel* servo = nullptr);

/// How the squeeze targets are chosen.
struct SqueezeOptions {
  /// The fraction of each joint's torque limit at rest the holding torques may use (the rest is
  /// left to the servo's corrections and the task's motion); when no forces fit, the full limits.
  double budget = 0.5;
  int sides = 8;  ///< friction pyramid faces
  /// The servo stiffness scales (of the hand's K) at which the squeeze must hold too, within
  /// the full torque limits (ServoModel); where no forces do, the targets hold at K only and a
  /// note says so. Empty: at K only.
  std::vector<double> stiffness_scales = {0.5, 2.0};
};

/// What the targets do with servos of stiffness scale x K (ServoModel): whether the contact
/// forces they then press with stay inside the friction cones and the torque limits, and how
/// far the object settles from where the targets hold it (the joints are springs: a softer
/// servo lets the load deflect the fingers).
struct ServoScaleCheck {
  double scale = 1.0;
  bool holds = false;         ///< f(scale) inside every friction cone, torques within the limits
  double displacement = 0.0;  ///< [m] of the object's centre of mass
  double rotation = 0.0;      ///< [rad]
};

/// The squeeze target of the hand at (q, base) touching the object with `contacts` (the object
/// pose gives p_O and, with the centre of mass `com_world`, the weight's moment): the forces that
/// hold the object's weight `mass` [kg] (none when `weight` is false), at K and, where the torque
/// limits allow, at every one of options.stiffness_scales x K, then q + K^-1 (J^T f + g) with
/// K = hand.ServoStiffnesses(). A target may lie past a joint limit:
/// the servo then presses the joint into its stop, and a note says by how much (clamping such
/// targets to the limits made the paper hand drop the ball in the lift's simulation).
struct SqueezeTarget {
  Eigen::VectorXd q;               ///< the servo targets [rad or m]
  HoldingForces holding;           ///< the forces and torques the targets produce at the grasp
  std::vector<std::string> notes;  ///< a target past a limit, or no holding forces found
  /// One per SqueezeOptions::stiffness_scales, when every contact is frictional and forces
  /// were found; else empty.
  std::vector<ServoScaleCheck> scales;
};
SqueezeTarget Squeeze(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                      const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                      const Eigen::Vector3d& com_world, double mass, bool weight, const SqueezeOptions& options = {});

/// The holding contacts of fingertips pressing at `points` (world) with inward `normals` on the
/// links `links` of the hand at (q, base), each with friction mu (0: frictionless).
std::vector<HoldingContact> FingerContacts(const geometry::Hand& hand, const Eigen::VectorXd& q,
                                           const Eigen::Isometry3d& base, const std::vector<int>& links,
                                           const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& mu);

}  // namespace tvmmp::planner
