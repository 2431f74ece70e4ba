// The per-thread evaluator: a collision scene and a measure workspace over the shared problem,
// and what every stage asks of a grasp: IK onto contacts, the physical contact of a fingertip,
// the grasp system, its TVMMP, and its profile along the trajectory.
#pragma once

#include <string>
#include <vector>

#include "candidate.h"
#include "problem.h"
#include "scene.h"
#include "tvmmp/metric/measure.h"

namespace tvmmp::planner {

class Evaluator {
 public:
  explicit Evaluator(const GraspProblem& p);

  const GraspProblem& problem() const { return p_; }
  Scene& scene() { return scene_; }

  // IK putting every fingertip sphere on its contact (world), from q0.
  geometry::IkResult Touch(const Eigen::Isometry3d& base, const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& inward, const Eigen::VectorXd& q0) const;
  // IK of finger f's tip sphere onto a contact (world), from q0: the finger's own joints only.
  geometry::IkResult TouchOne(const Eigen::Isometry3d& base, int f, const Eigen::Vector3d& point, const Eigen::Vector3d& inward,
                              const Eigen::VectorXd& q0) const;
  // Finger f's own joints moved from q0 until its tip sphere touches the object at the start
  // pose (false: the limits or the kinematics stop it first).
  bool CloseOnto(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q0, Eigen::VectorXd* q_out) const;
  geometry::IkOptions IkOpts() const;

  // The metric's system for the hand at (q, base) touching the object (pose T) at its contacts,
  // with the table's D-points when `with_table` (the start pose) and the task has them.
  GraspSystem System(const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::Isometry3d& T,
                     const std::vector<LocalContact>& contacts, bool with_table) const;
  // TVMMP into *tvmmp, or why there is none (cannot hold, unbounded, LP failure).
  Verdict Score(const GraspSystem& s, double* tvmmp);
  // The physical contact of finger f's tip sphere at hand state `s` with the object at the start
  // pose (spec section 9); kNearSharpEdge within the sharp-edge margin.
  Verdict Physical(int f, const geometry::HandState& s, LocalContact* out) const;
  // Lowest clearance of the hand's floor points above the table [m] (negative: below it).
  double FloorClearance(const geometry::HandState& s) const;
  // TVMMP along the trajectory: the contacts move with the object, the fingers follow by IK, a
  // free hand's wrist moves with the object. Nothing when every waypoint is valid, else the
  // reason (kTrajectory...) and in *detail where.
  Verdict Profile(const Candidate& c, std::vector<ProfilePoint>* profile, std::string* detail = nullptr);
  // Finger f's contact moved by (a, b) [m] in its tangent plane: the physical contact of the tip
  // sphere with its centre moved so (object frame).
  LocalContact Moved(int f, const LocalContact& c, double a, double b) const;

 private:
  const GraspProblem& p_;
  Scene scene_;
  MeasureWorkspace measure_;
  MeasureResult result_;
  std::vector<bool> touching_;
};

}  // namespace tvmmp::planner
