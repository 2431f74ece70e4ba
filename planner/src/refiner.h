// The contact refiner: NLopt (BOBYQA) moves every fingertip contact in its tangent plane on the
// surface (IK of the hand to the moved contacts, the scene's checks, the physical contacts) to
// raise the minimum TVMMP along the trajectory.
#pragma once

#include "candidate.h"
#include "evaluator.h"
#include "run_clock.h"

namespace tvmmp::planner {

struct Refinement {
  Followed best;        // the best grasp seen (the start when nothing better was found)
  double before = 0.0;  // the start's minimum TVMMP
  double after = 0.0;   // the best's
  int evaluations = 0;  // objective evaluations, BOBYQA's and the line searches'
  int gradients = 0;    // gradients taken by the ascent
};

// Refines `start` within +-2 RefineOptions::step per contact coordinate, at most
// RefineOptions::evaluations objective evaluations per round, then by gradient ascent
// (RefineOptions::ascent_steps), stopping at the run's time limit.
Refinement Refine(Evaluator& ev, const Followed& start, const RunClock& clock);

}  // namespace tvmmp::planner
