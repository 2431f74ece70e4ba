// The approach from the open pose to a grasp, collision-free, by OMPL's RRT-Connect with seeded
// sampling and an iteration budget, then greedy shortcutting. A fixed hand's fingers share no
// joint, so they are planned one after the other, each in its own joint space with the others
// still (the earlier ones already at the grasp); the path returned then moves them together
// along their own paths, all arriving at once (Together), when that is collision-free too (else
// together over the last 50, 20 or 5 % of each finger's path): a finger arriving alone would
// push the resting object (a ball rolls away) before the others hold it. A free hand comes in from backed off along the
// line from the object to the wrist, planned in SE(3) x joints. Validity is a
// HandValidityChecker (it owns its scene).
#pragma once

#include <ompl/base/SpaceInformation.h>

#include <memory>
#include <vector>

#include "candidate.h"
#include "ompl_space.h"
#include "problem.h"
#include "run_clock.h"
#include "scene.h"

namespace tvmmp::planner {

struct ApproachPath {
  std::vector<Eigen::VectorXd> q;       // joint waypoints, open pose to grasp
  std::vector<Eigen::Isometry3d> base;  // the wrist along them
};

// A fixed hand's path `path` (fingers one after the other) re-timed so that the fingers arrive
// together: each finger in turn moves along its own sub-path to the fraction `from` of its
// joint-space length, then all move together for the rest (`samples` steps, every finger at
// the same fraction of its own sub-path at each), ending at path.back().
std::vector<Eigen::VectorXd> Together(const geometry::Hand& hand, const std::vector<Eigen::VectorXd>& path, double from,
                                      int samples);
inline constexpr int kTogetherWaypoints = 20;

class ApproachPlanner {
 public:
  // `clock`: the run's clock; a query also stops when the run is out of time (nullptr: only at
  // its iteration budget and time cap).
  explicit ApproachPlanner(const GraspProblem& p, const RunClock* clock = nullptr);
  ~ApproachPlanner();
  // The path to grasp `c`, or false; a fixed hand's finger that found no way in *failed_finger.
  bool Plan(const Candidate& c, ApproachPath* out, int* failed_finger = nullptr);
  // A fixed hand's finger f alone from the hand at q to its joints in goal_q (the rest of the
  // hand still, at q): the waypoints after q appended to *path. `iterations` > 0: that budget
  // instead of ApproachOptions::iterations. `salt` != 0 varies the query's random sequence (the
  // run's seed and the finger fix it otherwise): queries that must be independent trials, such
  // as the placement library's reach checks, each pass their own.
  bool PlanFinger(int f, const Eigen::VectorXd& q, const Eigen::Isometry3d& base, const Eigen::VectorXd& goal_q,
                  std::vector<Eigen::VectorXd>* path, int iterations = 0, std::uint64_t salt = 0);

 private:
  struct FingerSpace {
    ompl::base::SpaceInformationPtr si;
    std::shared_ptr<HandValidityChecker> checker;
  };
  bool PlanFixed(const Candidate& c, ApproachPath* out, int* failed_finger);
  bool PlanFree(const Candidate& c, ApproachPath* out);
  // Every state of `path` (a fixed hand at `base`, interpolated as finely as the fingers' own
  // motion checks) but the last passes each finger's CheckMoving.
  bool TogetherIsFree(const Eigen::Isometry3d& base, const std::vector<Eigen::VectorXd>& path);
  const GraspProblem& p_;
  const RunClock* clock_;
  std::vector<FingerSpace> fingers_;  // fixed hands: one joint space per finger
  std::unique_ptr<Scene> together_scene_;
};

}  // namespace tvmmp::planner
