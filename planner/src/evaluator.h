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

  // IK putting every finger's touching part (`parts[f]` of its TipModel, all 0: the tip spheres)
  // on its contact (world), from q0. `tolerance` > 0 replaces the IK's position tolerance [m].
  geometry::IkResult Touch(const Eigen::Isometry3d& base, const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& inward, const std::vector<int>& parts,
                           const Eigen::VectorXd& q0, double tolerance = 0.0) const;
  // IK of part `part` of finger f's tip onto a contact (world), from q0: the finger's own joints
  // only.
  geometry::IkResult TouchOne(const Eigen::Isometry3d& base, int f, const Eigen::Vector3d& point,
                              const Eigen::Vector3d& inward, const Eigen::VectorXd& q0, int part = 0) const;
  // Finger f's own joints moved from q0 until the part of its tip nearest the object touches it
  // at the start pose: closing onto it from outside, or backing out from inside (false: the
  // limits or the kinematics stop it first). *part: the touching part.
  bool CloseOnto(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q0, Eigen::VectorXd* q_out,
                 int* part = nullptr);
  // The part of finger f's tip nearest the object (start pose) at hand state s, and its contact.
  PartContact Nearest(int f, const geometry::HandState& s, std::vector<int>* active = nullptr, double margin = 0.0);
  geometry::IkOptions IkOpts() const;

  // The metric's system for the hand at (q, base) touching the object (pose T) at its contacts,
  // with the table's D-points when `with_table` (the start pose) and the task has them.
  GraspSystem System(const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::Isometry3d& T,
                     const std::vector<LocalContact>& contacts, bool with_table) const;
  // TVMMP into *tvmmp, or why there is none (cannot hold, unbounded, LP failure).
  Verdict Score(const GraspSystem& s, double* tvmmp);
  // The physical contact of finger f's tip part out->part at hand state `s` with the object at
  // the start pose (metric/spec.md section 9); kNearSharpEdge within the sharp-edge margin.
  Verdict Physical(int f, const geometry::HandState& s, LocalContact* out) const;
  // Lowest clearance of the hand's floor points above the table [m] (negative: below it).
  double FloorClearance(const geometry::HandState& s) const;
  // TVMMP along the trajectory: the contacts move with the object, the fingers follow by IK, a
  // free hand's wrist moves with the object. Nothing when every waypoint is valid, else the
  // reason (kTrajectory...) and in *detail where.
  Verdict Profile(const Candidate& c, std::vector<ProfilePoint>* profile, std::string* detail = nullptr);
  // Finger f's contact moved by (a, b) [m] in its tangent plane: the physical contact of its
  // touching part with the part's centre moved so (object frame).
  LocalContact Moved(int f, const LocalContact& c, double a, double b) const;

  // The grasp systems at waypoints `ks` (ascending) of the trajectory with the hand closed on
  // `contacts` (object frame) starting from c's joints: IK to `tolerance` at every waypoint up to
  // the last, each from the previous one's joints, as Profile() follows them. False when an IK
  // fails.
  bool SystemsAt(const Candidate& c, const std::vector<LocalContact>& contacts, const std::vector<int>& ks,
                 double tolerance, std::vector<GraspSystem>* out) const;
  // Gradients of the pieces of c's minimum TVMMP along the trajectory (`profile`, from
  // Profile(c)) with respect to its contact offsets: 2 per finger [1/m], finger f's contact moved
  // by (x[2f], x[2f + 1]) as Moved() does. A piece is an optimal (REFS, RVDS) pair at a waypoint
  // whose alpha is within a factor (1 + band) of the minimum; the first is the binding pair of
  // the lowest waypoint, whose gradient is the minimum's where nothing else is tied (elsewhere
  // the pieces' convex hull is the band's subdifferential). Each is its LP's Lagrangian
  // (envelope theorem, tvmmp::MeasureWorkspace::Lagrangian) differenced centrally over the data,
  // which follow the offsets through the surface, the hand's IK along the trajectory, its
  // Jacobians and gravity torques: no LP is re-solved. False when an IK of the differences fails
  // (the grasp is at the edge of the hand's reach).
  bool Gradients(const Candidate& c, const std::vector<ProfilePoint>& profile, double band,
                 std::vector<Eigen::VectorXd>* pieces);

 private:
  // Waypoint j of the task: its parameter s, the object's pose, the hand's base (moving with the
  // object for a free hand), and `contacts` (object frame) in the world with inward normals.
  struct Waypoint {
    double s = 0.0;
    Eigen::Isometry3d object, base;
    std::vector<Eigen::Vector3d> points, inward;
    std::vector<int> parts;
  };
  void WaypointAt(const Candidate& c, const std::vector<LocalContact>& contacts, int j, Waypoint* w) const;

  const GraspProblem& p_;
  Scene scene_;
  MeasureWorkspace measure_;
  MeasureResult result_;
  std::vector<bool> touching_;
};

}  // namespace tvmmp::planner
