// From a hand at joint values q touching an object to the metric's grasp system (metric/spec.md sections
// 1-2): contact Jacobians of the touching links' material points, gravity torques of the links,
// operating ranges of the joints, the task's REFS and RVDS, and the paper's S-point slip rule.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/metric/grasp_system.h"

namespace tvmmp::geometry {

/// One contact, world frame at the grasp: the material point of `link` at `position` touches the
/// object there. An environment contact (table, base) has no link and a zero Jacobian.
struct ContactSpec {
  std::string name;
  std::string link;  ///< a link of the hand; empty for an environment contact
  bool environment = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< on the object surface [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, pointing into the object
  ContactState state = ContactState::kF;
  double mu = 0.3;
  Eigen::Vector3d slip = Eigen::Vector3d::Zero();  ///< S only; zero: from GraspSpec::intended_twist
};

/// A contact with the fixed environment (the table, the base): a D-point by default.
ContactSpec EnvironmentContact(const std::string& name, const Eigen::Vector3d& position,
                               const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ(),
                               ContactState state = ContactState::kD);

struct GraspSpec {
  Eigen::VectorXd q;                                              ///< hand joint values [rad, m]
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();         ///< the hand's base (root) pose
  Eigen::Isometry3d object_pose = Eigen::Isometry3d::Identity();  ///< p_O is its translation
  std::vector<ContactSpec> contacts;
  std::vector<VectorXd> refs, rvds, rvds_cone;  ///< 6 numbers each (wrench / twist)
  /// rdot* for the paper's slip rule (metric/spec.md section 2) at S-points without their own slip.
  VectorXd intended_twist;
  int friction_cone_sides = 16;
  FrictionCone friction_cone = FrictionCone::kCircumscribed;
  /// false (default): only the joints on the chains from the root to the touching links enter
  /// the system (the others carry no contact force and cannot move the object); true: all.
  bool all_joints = false;
};

/// Builds and Finalize()s the spatial grasp system. Throws Error naming the contact for a link
/// the hand does not have, a non-unit normal, an S-point without a slip, a wrong q size.
GraspSystem BuildGraspSystem(const Hand& hand, const GraspSpec& spec);

}  // namespace tvmmp::geometry
