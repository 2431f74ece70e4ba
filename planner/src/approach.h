// The approach from the open pose to a grasp, collision-free, by OMPL's RRT-Connect with seeded
// sampling and an iteration budget, then greedy shortcutting. A fixed hand's fingers share no
// joint, so they move one after the other, each planned in its own joint space with the others
// still (the earlier ones already at the grasp). A free hand comes in from backed off along the
// line from the object to the wrist, planned in SE(3) x joints. Validity is a
// HandValidityChecker (it owns its scene).
#pragma once

#include <memory>
#include <vector>

#include <ompl/base/SpaceInformation.h>

#include "candidate.h"
#include "ompl_space.h"
#include "problem.h"
#include "run_clock.h"

namespace tvmmp::planner {

struct ApproachPath {
  std::vector<Eigen::VectorXd> q;       // joint waypoints, open pose to grasp
  std::vector<Eigen::Isometry3d> base;  // the wrist along them
};

class ApproachPlanner {
 public:
  // `clock`: the run's clock; a query also stops when the run is out of time (nullptr: only at
  // its iteration budget and time cap).
  explicit ApproachPlanner(const GraspProblem& p, const RunClock* clock = nullptr);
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
  const GraspProblem& p_;
  const RunClock* clock_;
  std::vector<FingerSpace> fingers_;  // fixed hands: one joint space per finger
};

}  // namespace tvmmp::planner
