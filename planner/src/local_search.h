// Local search over finger placements: from the best distinct sampled candidates, coordinate
// ascent on TVMMP that replaces one finger's placement at a time (every entry of a fixed
// hand's library, or fresh placements for a free hand's wrist) and keeps the best replacement,
// sweep after sweep until none improves. Random sampling finds good placements for each finger
// but rarely the best combination of them (a fixed hand's 40 placements per finger make
// 40^F combinations); the ascent combines them.
#pragma once

#include <vector>

#include "candidate.h"
#include "problem.h"
#include "run_clock.h"

namespace tvmmp::planner {

// The improved candidates (valid ones, better than their starts), from up to
// SearchOptions::ascent_starts starts of `ranked` (best TVMMP first) whose contacts differ by
// more than RefineOptions::distinct. Deterministic for any thread count.
std::vector<Candidate> ImproveCandidates(const GraspProblem& p, const PlacementLibrary* library,
                                         const std::vector<const Candidate*>& ranked, int threads,
                                         const RunClock& clock);

}  // namespace tvmmp::planner
