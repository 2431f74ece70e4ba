// MuJoCo models (MJCF) of a grasp scene built from the project's own hand, object and table:
// one body per link (the hand's joints as hinges and slides with their limits, its collision
// shapes as capsules, cylinders, boxes, spheres and meshes, its masses and inertias), the
// object as a free body with its mass, centre of mass, inertia and friction, and the table as
// a plane. A free hand's root is a mocap body (the wrist pose is driven, as by an arm); a fixed
// hand's root is welded to the world at its base pose. Every dof gets a torque motor whose
// limit is the largest torque of its operating range. SI units, world frame, z up.
// A free hand's root has a free joint welded (an equality constraint) to the mocap body
// "wrist_target": moving that body drives the wrist as an arm would, with real velocities (a
// mocap body itself has none, so friction could not carry the object along).
//
// MuJoCo collides a mesh by its convex hull. A non-convex object (its hull's volume exceeds the
// mesh's by more than `convex_tolerance`) is decomposed into convex pieces that cover it and
// reach out of it by at most `decomposition_tolerance` where the splitting could bring them
// (geometry/convex_decomposition.h); the model's notes say how far they reach.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/object.h"

namespace tvmmp::sim {

/// The physical modelling parameters. Each default says why it was chosen; the simulation's
/// verdicts on the shipped grasps hold under a 2x change of each (tests/sim).
struct ModelOptions {
  /// [s] MuJoCo's default (2 ms) halved: fingertip contacts are stiff relative to the fingers'
  /// small inertias.
  double timestep = 1e-3;
  /// solref: [s] the contact's time constant and its damping ratio. 5 ms (MuJoCo's default is
  /// 20 ms): a fingertip squeezing with a few newtons sinks about 0.1 mm, inside the planner's
  /// 0.5 mm penetration band; critically damped.
  double contact_timeconst = 0.005;
  double contact_dampratio = 1.0;
  /// solimp (d0, dwidth, width [m]): MuJoCo's defaults made harder (0.95..0.99 over 1 mm).
  double solimp_d0 = 0.95, solimp_dwidth = 0.99, solimp_width = 0.001;
  /// The friction cone: elliptic (the true cone) or MuJoCo's pyramid.
  bool elliptic_cone = true;
  /// MuJoCo's no-slip solver iterations: without it friction creeps under a steady load (the
  /// soft constraints allow a slow slip), so a grasp that holds in theory drops in seconds.
  int noslip_iterations = 20;
  /// [kg m^2] (or kg for slides) rotor inertia reflected to each joint, as by a geared motor;
  /// also keeps a light distal link stable under its servo.
  double armature = 1e-3;
  /// [kg] links that move but have no mass in the hand file get this much (MuJoCo needs it).
  double min_link_mass = 1e-3;
  /// Non-convex objects: how far the convex pieces may reach out of the mesh [m], and at most
  /// how many there are (geometry/convex_decomposition.h).
  double decomposition_tolerance = 5e-4;
  int max_pieces = 256;
  /// Relative excess of the hull's volume over the mesh's below which the object is convex.
  double convex_tolerance = 2e-3;
};

/// The model and how its pieces are named: bodies "link:<link>", joints "joint:<joint>",
/// actuators "motor:<joint>", hand geoms "geom:<link>:<k>", the object's body "object" and
/// its geoms "object:<k>" (and "object:support" for a non-convex one), the table geom "table".
struct MjcfModel {
  std::string xml;
  bool object_convex = true;
  int object_pieces = 1;       ///< convex geoms the object is made of
  double object_excess = 0.0;  ///< [m] how far they reach out of the mesh (0 for a convex one)
  std::vector<std::string> notes;
};

/// How the object is modelled for MuJoCo: the mesh itself when convex, else its convex pieces.
/// Computing it can take a second for a non-convex object: compute it once (ObjectGeometry())
/// for many models of the same object.
struct ObjectGeometry {
  bool convex = true;
  std::vector<Eigen::Matrix3Xd> pieces;  ///< object frame; the mesh's vertices when convex
  double excess = 0.0;                   ///< [m] how far the pieces reach out of the mesh
};
ObjectGeometry MakeObjectGeometry(const planner::ObjectModel& object, const ModelOptions& options = {});

/// The scene: the hand, the object (its mass [kg] and friction against everything, its pose is
/// set by the caller through the free joint), and the table plane z = table_height. `geometry`:
/// the object's, computed here when null.
MjcfModel BuildMjcf(const geometry::Hand& hand, const planner::ObjectModel& object, double object_mass, double friction,
                    double table_height, const ModelOptions& options = {}, const ObjectGeometry* geometry = nullptr);

/// Collision-group bits: the object, the table, one bit per finger (a finger does not collide
/// with itself), one for the palm and shared links (colliding with the object and the table),
/// and a non-convex object's support: its convex hull, which alone rests on the table (its
/// lowest points are the object's; the pieces on the table would each add contacts).
constexpr int kObjectBit = 1, kTableBit = 2, kSupportBit = 1 << 29, kPalmBit = 1 << 30;
inline int FingerBit(int finger) { return 1 << (2 + finger); }
constexpr int kMaxFingers = 27;

}  // namespace tvmmp::sim
