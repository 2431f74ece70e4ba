// What a grasp is for (`format: tvmmp-task/1`, configs/tasks/): where the object rests on the
// table, the wrenches to hold (REFS), the velocity directions to keep (RVDS), the trajectory of
// the object, and the contact model. SI units; twists [v; w] and wrenches [f; m] about the
// object's origin in the world frame.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "tvmmp/metric/grasp_system.h"
#include "tvmmp/metric/types.h"

namespace tvmmp::planner {

/// The weight [0, 0, -m g] of an object of mass m [kg] as a wrench [f; m] about a point from
/// which its centre of mass is at `arm` (world frame, z up) [m]: [0, 0, -m g; arm x (0, 0, -m g)].
Eigen::Matrix<double, 6, 1> WeightWrench(double m, const Eigen::Vector3d& arm);

struct Task {
  std::string name;
  std::string source;
  Eigen::Vector2d object_xy = Eigen::Vector2d::Zero();  ///< where the object rests [m]
  double object_yaw = 0.0;                              ///< about world z [rad]
  double mass = -1.0;                                   ///< [kg]; < 0: the object's
  double friction = -1.0;                               ///< mu at the fingers; < 0: the object's
  /// Friction safety factor k >= 1: the grasp is planned with mu / k (the friction margin it
  /// keeps against a lower real friction). Why the default is 1.5: planner/README.md, "Grasps
  /// that hold". plan-grasp's --friction-safety overrides it.
  double friction_safety = 1.5;
  bool table_height_given = false;
  double table_height = 0.0;                              ///< world z [m]; default: the hand's (fixed) or 0 (free)
  bool weight = true;                                     ///< the weight (0, 0, -m g, 0, 0, 0) is in REFS
  std::vector<VectorXd> disturbances;                     ///< REFS = {weight + d} for each d (6 numbers) [N, N m]
  std::vector<VectorXd> rvds;                             ///< RVDS vertices (6 numbers each)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< of the object over the trajectory [m]
  double rotation_z = 0.0;  ///< about world z through the object's origin over the trajectory [rad]
  int steps = 0;            ///< waypoints after the start (0: the start pose only)
  ContactState default_state = ContactState::kF;      ///< F, N, or S (moving trajectories only)
  std::map<std::string, ContactState> finger_states;  ///< per finger name
  bool table_contact = true;  ///< D-points where the resting object touches the table, at the start
  int friction_cone_sides = 8;

  /// REFS vertices for an object of mass m [kg] whose centre of mass is `com` from the object's
  /// origin (world frame) [m]: the weight (WeightWrench, when `weight`) plus each disturbance.
  std::vector<VectorXd> Refs(double m, const Eigen::Vector3d& com = Eigen::Vector3d::Zero()) const;
  /// The object pose at s in [0, 1] given the start pose.
  Eigen::Isometry3d PoseAt(const Eigen::Isometry3d& start, double s) const;
  ContactState StateOf(const std::string& finger) const;
  /// The object's twist along the trajectory, [translation; rotation_z e_z] (per unit s): the
  /// intended motion rdot* from which S-points get their slip direction (the paper's rule).
  VectorXd IntendedTwist() const;
};

/// Reads a task file. Throws Error "<file>: <field>: ..." on anything malformed.
Task LoadTask(const std::string& path);

/// NAME (no '/' and no extension) -> `dir`/NAME.yaml; anything else is a path. Throws Error
/// "unknown <kind> 'NAME' (known: ...)" for a name without a file.
std::string ResolveNamed(const std::string& name_or_path, const std::string& dir, const std::string& kind);

}  // namespace tvmmp::planner
