// The planning problem, derived once per run from the hand, the object, the task and the
// options, and shared read-only by every thread and stage.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/tip.h"
#include "tvmmp/planner/planner.h"

namespace tvmmp::planner {

using geometry::NearestPart;
using geometry::PartContact;
using geometry::TipModel;
using geometry::TipPart;

// A pose of one finger's own joints (the rest of the hand open) and its tip in the base frame:
// its distance from the palm's axis (`lateral`) and in front of the palm's face (`depth`) [m].
struct FingerPose {
  Eigen::VectorXd q;  // the finger's own dofs, in Finger::own_dofs order
  double lateral = 0.0, depth = 0.0;
};

struct GraspProblem {
  GraspProblem(const geometry::Hand& h, const ObjectModel& o, const Task& t, const PlannerOptions& opt)
      : hand(h), object(o), task(t), options(opt) {}
  const geometry::Hand& hand;
  const ObjectModel& object;
  const Task& task;
  const PlannerOptions& options;
  bool free_hand = false;
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();  // object pose at s = 0
  double table_height = 0.0;
  double mass = 0.0, mu = 0.0;  // mu: what the grasp is planned with, mu_true / safety
  double mu_true = 0.0, safety = 1.0;
  std::vector<Eigen::Vector3d> table_points;
  // Per finger, tip link frame: from the last joint to the tip centre. A rounded tip touches
  // only with the half of its sphere this way (behind it the finger's body is wider).
  std::vector<Eigen::Vector3d> tip_axis;
  std::vector<TipModel> tips;                              // per finger: the parts of its tip that can touch
  std::vector<std::vector<bool>> locked;                   // per finger: the dofs its own IK leaves alone
  Eigen::Vector3d palm_normal = Eigen::Vector3d::UnitX();  // base frame: where flexing moves the tips
  Eigen::Vector3d finger_dir = Eigen::Vector3d::UnitZ();   // base frame: along the open fingers
  Eigen::Vector3d palm_face = Eigen::Vector3d::Zero();     // base frame: the palm's front, centred
  double palm_reach = 0.0;                                 // [m]: open tips in front of the palm face
  double finger_depth = 0.0;                               // [m]: the farthest a tip gets in front of it, flexed
  // Per finger (empty lists for a fixed hand): seeded sample poses whose tip is in front of the
  // palm, the pre-shapes of a free hand's whole grasps when its fingers stand on the palm
  // (CandidateSampler::Straddle).
  std::vector<std::vector<FingerPose>> preshapes;
  // Whether the fingers stand on the palm (open tips at least a quarter of the flexed reach in
  // front of it: the coupled hand, Barrett, the paper hand) rather than lie along it.
  bool fingers_stand() const { return palm_reach >= 0.25 * finger_depth; }
  double hand_radius = 0.0;  // [m]: the open hand's extent from its base
  double object_radius = 0.0;
  Eigen::Vector3d object_center_local;   // bounding-box centre, object frame
  Eigen::Vector3d object_lo, object_hi;  // bounding box, object frame
  // The object's vertices at the start pose (world), and less the bounding-box centre there:
  // the wrist samplers' extents along a direction.
  Eigen::Matrix3Xd object_vertices_world, object_vertices_centred;
  Eigen::RowVectorXd object_vertices_centred_norm2;  // their squared norms
  std::vector<geometry::IkFloorPoint> floor;         // link points IK keeps above the table
};

// The problem's inputs checked (options, finger names) and everything derived from them.
// Throws Error on bad input.
GraspProblem MakeProblem(const geometry::Hand& hand, const ObjectModel& object, const Task& task,
                         const PlannerOptions& options);

}  // namespace tvmmp::planner
