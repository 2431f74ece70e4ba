// Selection: the best-scored candidates followed along the trajectory (in parallel, a batch at a
// time, best first), then the approach planned to those that stay valid, best minimum TVMMP
// first, and the options' check (a simulation) made on each grasp with an approach.
#pragma once

#include <vector>

#include "approach.h"
#include "candidate.h"
#include "problem.h"
#include "result.h"
#include "run_clock.h"

namespace tvmmp::planner {

struct Selection {
  bool found = false;
  Followed grasp;         // the chosen grasp
  ApproachPath approach;  // its approach
  // Other grasps of the chosen one's batch that followed the trajectory, best first, whose
  // contacts differ from the chosen one's and from each other's by more than
  // RefineOptions::distinct: further refinement starts (at most RefineOptions::starts - 1).
  std::vector<Followed> others;
  // PlannerOptions::num_grasps > 1: the next grasps with an approach (and passing the check),
  // best first, each differing from the chosen one and from every earlier one by more than
  // PlannerOptions::grasp_distance.
  struct Alternative {
    Followed grasp;
    ApproachPath approach;
  };
  std::vector<Alternative> alternatives;
  SelectionFailure failure;
};

// `ranked`: the valid candidates, best TVMMP first. Counts rejections and checks into *r, and
// the stage durations ("profile", "approach", "verification") into the clock.
Selection SelectGrasp(const GraspProblem& p, const std::vector<const Candidate*>& ranked, int threads,
                      ApproachPlanner* approach, RunClock* clock, PlanResult* r);

// The options' check of a grasp as it would be returned; records it in r->checks. Whether it
// passed (true without a check).
bool Verify(const GraspProblem& p, Evaluator& ev, const Followed& g, const ApproachPath& path, bool refined,
            PlanResult* r);

}  // namespace tvmmp::planner
