// The result's fields: what every run reports (seed, mass, friction, notes), the grasp's (joints,
// wrist, profile, scored system, required friction, contacts), and why no grasp was found.
#pragma once

#include <string>
#include <vector>

#include "candidate.h"
#include "evaluator.h"
#include "problem.h"

namespace tvmmp::planner {

PlanResult StartResult(const GraspProblem& p);
// status kOk and the grasp's fields at the start pose.
void FillGrasp(Evaluator& ev, const Followed& grasp, PlanResult* r);
// The squeeze targets (servo.h) of the grasp in *r at its start and at every waypoint, the
// holding forces of its contacts and the servo stiffness they assume.
void SetSqueeze(const GraspProblem& p, const Candidate& grasp, PlanResult* r);
// The smallest mu with which `grasp` holds every REFS vertex within the torque limits at every
// waypoint of `profile` (the most any waypoint needs; NaN: none up to 100 x the object's).
double RequiredFrictionAlong(const Evaluator& ev, const Candidate& grasp, const std::vector<ProfilePoint>& profile,
                             MeasureWorkspace* ws);
// The first rejection along the trajectory of the best grasps, for the no-grasp reason.
struct SelectionFailure {
  int profiled = 0, followed = 0;
  bool out_of_time = false;  // the time limit stopped the profiles
  std::string best_why;      // why the best-scored grasp did not follow, with where
};
// status and reason of a run that returns no grasp. `sampled` (optional): the candidates, so
// that a run whose touching candidates all failed to hold can say whether friction or the
// joints' operating ranges stopped them.
void NoGrasp(const GraspProblem& p, int valid, const SelectionFailure& s, PlanResult* r,
             const std::vector<Candidate>* sampled = nullptr);

}  // namespace tvmmp::planner
