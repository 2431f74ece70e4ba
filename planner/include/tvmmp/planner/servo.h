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

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "tvmmp/geometry/hand.h"

namespace tvmmp::planner {

/// One contact of the holding problem.
struct HoldingContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< where the finger presses [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, into the object
  Eigen::MatrixXd jacobian;  ///< 3 x n: velocity of the finger's material point there = J qdot
  double mu = 0.0;           ///< friction coefficient; 0: frictionless (force along the normal)
};

struct HoldingForces {
  bool ok = false;
  std::vector<Eigen::Vector3d> forces;  ///< [N] on the object, one per contact
  Eigen::VectorXd torque;               ///< [N m] sum J^T f + g, per joint
  double margin = 0.0;                  ///< [N] the distance s of the forces from the pyramids' faces
};

/// The contact forces that hold the external wrench `load` ([f; m] about p_O: sum G_i f_i +
/// load = 0) deepest inside their friction pyramids: maximise s subject to every face of each
/// pyramid (`sides` faces inscribed in the cone of mu_i) at least s [N] from f_i, n_i^T f_i >= s,
/// and every joint's torque (J^T f + g)_j within [lower_j, upper_j]. A frictionless contact's
/// force lies along its normal. ok = false (and zero forces) when no forces hold the load.
HoldingForces SolveHoldingForces(const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                                 const Eigen::Matrix<double, 6, 1>& load, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int sides = 8);

/// How the squeeze targets are chosen.
struct SqueezeOptions {
  /// The fraction of each joint's torque limit at rest the holding torques may use (the rest is
  /// left to the servo's corrections and the task's motion); when no forces fit, the full limits.
  double budget = 0.5;
  int sides = 8;  ///< friction pyramid faces
};

/// The squeeze target of the hand at (q, base) touching the object with `contacts` (the object
/// pose gives p_O and, with the centre of mass `com_world`, the weight's moment): the forces that
/// hold the object's weight `mass` [kg] (none when `weight` is false), then
/// q + K^-1 (J^T f + g) with K = hand.ServoStiffnesses(). A target may lie past a joint limit:
/// the servo then presses the joint into its stop, and a note says by how much (clamping such
/// targets to the limits made the paper hand drop the ball in the lift's simulation).
struct SqueezeTarget {
  Eigen::VectorXd q;        ///< the servo targets [rad or m]
  HoldingForces holding;    ///< the forces and torques the targets produce at the grasp
  std::vector<std::string> notes;  ///< a target past a limit, or no holding forces found
};
SqueezeTarget Squeeze(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                      const std::vector<HoldingContact>& contacts, const Eigen::Vector3d& p_O,
                      const Eigen::Vector3d& com_world, double mass, bool weight, const SqueezeOptions& options = {});

/// The holding contacts of fingertips pressing at `points` (world) with inward `normals` on the
/// links `links` of the hand at (q, base), each with friction mu (0: frictionless).
std::vector<HoldingContact> FingerContacts(const geometry::Hand& hand, const Eigen::VectorXd& q, const Eigen::Isometry3d& base,
                                           const std::vector<int>& links, const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& mu);

}  // namespace tvmmp::planner
