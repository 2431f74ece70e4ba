// Candidate grasps: contact locations on the object's surface reached by IK, drawn through
// OMPL. Each thread owns a CandidateSampler: an OMPL SpaceInformation over the hand's
// configuration space with a registered valid-state sampler (wrist and finger placements) and a
// validity checker running the scene's grasp checks; the sampled state's contacts are then made
// physical and the grasp scored by TVMMP. Candidate i is drawn from a generator seeded by
// (seed, i) alone, so a run is the same for any thread count.
#pragma once

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/ValidStateSampler.h>

#include <memory>
#include <random>
#include <vector>

#include "candidate.h"
#include "evaluator.h"
#include "ompl_space.h"
#include "problem.h"
#include "run_clock.h"

namespace tvmmp::planner {

class CandidateSampler {
 public:
  // `library`: a fixed hand's placements per finger (nullptr for a free hand).
  CandidateSampler(const GraspProblem& p, const PlacementLibrary* library);

  // Candidate `index`: proposed (wrist, placements) by the registered valid-state sampler,
  // checked by the space's validity checker, its contacts made physical, scored. `whole`: a free
  // hand's grasp proposed whole (Reach for every finger) instead of finger by finger (Place).
  Candidate Sample(int index, bool whole = false);

  // Candidate c with finger f's placement replaced, checked and scored like a sample: by library
  // entry j (a fixed hand), or by a new placement for c's wrist drawn from a generator seeded by
  // (seed, tag) alone (a free hand; j unused).
  Candidate Variant(const Candidate& c, int f, int j, std::uint64_t tag);

  // A contact location for finger f with the rest of the hand at q_rest and the wrist at base:
  // random finger poses, the physical contact of the tip sphere of the pose closest to the
  // surface (from outside), IK (or closing) onto it, the finger's own checks. `attempts` tries;
  // among equally close poses, those pushing against `pushed` (the earlier fingers' inward
  // normals, object frame) are preferred. `placed` (optional, per finger): the fingers already
  // placed in q_rest, which finger f's bodies must not collide with.
  Verdict Place(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q_rest, std::mt19937_64& rng, int attempts,
                Placement* out, const Eigen::Vector3d& pushed = Eigen::Vector3d::Zero(),
                const std::vector<bool>* placed = nullptr);
  // Finger f closed from q_rest towards `target` (world) until its tip touches, then checked as
  // Place checks its touch (see Settle).
  Verdict Reach(int f, const Eigen::Isometry3d& base, const Eigen::VectorXd& q_rest, const Eigen::Vector3d& target,
                const std::vector<bool>* placed, Placement* out);
  // A free hand's whole grasp, pre-shaped (for hands whose fingers stand on the palm): the
  // wrist facing the object from a random direction a (above or beside it), on the axis through
  // the object's centre along a; every finger in one of the pre-shapes (a fixed seeded sample of
  // its joints) whose tip clears the object's silhouette about that axis, else one of the
  // widest; the palm clear of the object and as close as puts the shallowest tip at a random
  // level of the object. Into c->base and c->q, with the point on the axis at each tip's level
  // that each finger then closes towards. False when no such wrist in search.wrist_attempts
  // draws keeps the hand above the table.
  bool Straddle(std::mt19937_64& rng, Candidate* c, std::vector<Eigen::Vector3d>* targets) const;
  // Whether finger f of a fixed hand placed at `pl` follows its contact along the trajectory.
  bool Follows(int f, const Placement& pl);

  Evaluator& evaluator() { return ev_; }

 private:
  friend class GraspStateSampler;
  // The wrist and the placements of candidate `index`, before the whole-hand checks.
  Candidate Propose(int index, bool whole);
  // The physical contacts of a checked candidate and its TVMMP (or why not).
  void Score(Candidate* c);
  // Finger f touching at q_touch (part `part` of its tip): its checks, the contact into *out.
  Verdict Settle(int f, const Eigen::Isometry3d& base, Eigen::VectorXd q_touch, int part,
                 const std::vector<bool>* placed, Placement* out);
  Eigen::Isometry3d SampleWrist(std::mt19937_64& rng) const;
  Eigen::Isometry3d WristOnce(std::mt19937_64& rng) const;
  Eigen::Matrix3d Facing(const Eigen::Vector3d& a, double phi) const;

  const GraspProblem& p_;
  const PlacementLibrary* library_;
  std::vector<double> tip_extent_;  // per finger [m]: how far its tip's parts stand out of its sphere
  Evaluator ev_;
  ompl::base::SpaceInformationPtr si_;
  std::shared_ptr<HandValidityChecker> checker_;
  ompl::base::ValidStateSamplerPtr sampler_;
  std::unique_ptr<ompl::base::ScopedState<>> state_;
  int index_ = 0;
  bool whole_ = false;
  Candidate proposal_;
};

// Candidates 0..max_candidates-1 sampled on `threads` threads until the time limit, and further
// batches of as many while fewer than search.min_valid are valid (search.extra_batches at most).
// A free hand's are proposed two ways: max_candidates finger by finger, then
// search.whole_candidates whole; further batches share the budget by how many of the best valid
// candidates each kind gave; a hand whose fingers stand on the palm, still with nothing valid,
// then proposes search.rescue_candidates more whole.
struct SampleSet {
  std::vector<Candidate> candidates;
  std::vector<char> done;     // sampled before the time limit
  std::vector<char> whole;    // proposed as a whole grasp (a free hand)
  double first_valid = -1.0;  // [s] since the run's start
  bool out_of_time = false;
};
SampleSet SampleCandidates(const GraspProblem& p, const PlacementLibrary* library, int threads, const RunClock& clock);

// A fixed hand's placement library: rounds of attempts per finger (each seeded by its own
// index), a placement kept when its finger also follows it along the trajectory.
struct LibraryBuild {
  PlacementLibrary library;
  std::vector<int> touched;  // per finger: placements found, followable or not
  int attempts = 0;          // per finger, at most
};
LibraryBuild BuildLibrary(const GraspProblem& p, int threads, const RunClock& clock);

}  // namespace tvmmp::planner
