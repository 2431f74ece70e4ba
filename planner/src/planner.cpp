// PlanGrasp: the stages in order. Setup (problem.h), a fixed hand's placement library and the
// candidates (candidate_sampler.h), selection along the trajectory with the approach and the
// check (selection.h, approach.h), refinement from one or more starts (refiner.h), the result
// (result.h). EvaluateGrasp scores a given grasp the same way.
#include "tvmmp/planner/planner.h"

#include <ompl/util/Console.h>

#include <algorithm>
#include <ostream>
#include <thread>

#include "approach.h"
#include "candidate_sampler.h"
#include "evaluator.h"
#include "local_search.h"
#include "problem.h"
#include "refiner.h"
#include "result.h"
#include "run_clock.h"
#include "selection.h"
#include "tvmmp/error.h"
#include "tvmmp/planner/scoped_setting.h"

namespace tvmmp::planner {

using geometry::Hand;
using geometry::HandState;

namespace {

// OMPL's log level, silenced while a plan runs (OMPL's planners report every query at INFO).
struct OmplLogLevel {
  using Value = ompl::msg::LogLevel;
  static Value Get() { return ompl::msg::getLogLevel(); }
  static void Set(Value v) { ompl::msg::setLogLevel(v); }
};

// A progress line on options.progress once the run has taken more than a second.
void Progress(const GraspProblem& p, const RunClock& clock, const std::string& what) {
  if (p.options.progress && clock.Elapsed() > 1.0) *p.options.progress << "plan-grasp: " << what << "\n" << std::flush;
}

// The open pose must be free of the scene for a fixed hand's approach to start from it.
void CheckOpenPose(const GraspProblem& p) {
  if (p.free_hand) return;
  Evaluator ev(p);
  std::string detail;
  ev.scene().SetHand(geometry::ForwardKinematics(p.hand, p.hand.open_pose, p.hand.base_pose));
  if (ev.scene().Check(std::vector<bool>(p.hand.fingers.size(), false), &detail)) {
    throw Error("hand '" + p.hand.name + "': its open pose collides with the scene of task '" + p.task.name + "' (" +
                detail + "); move the object (task object.xy) or change the hand's open_pose");
  }
}

// A fixed hand's library; false (with the result's status and reason) when a finger has no
// placement.
bool Library(const GraspProblem& p, int threads, RunClock* clock, LibraryBuild* lib, PlanResult* r) {
  *lib = BuildLibrary(p, threads, *clock);
  clock->Lap("placements");
  for (size_t f = 0; f < p.hand.fingers.size(); ++f) {
    const std::string finger = p.hand.fingers[f].name;
    if (lib->touched[f] == 0) {
      r->status = PlanStatus::kUnreachable;
      r->reason = "hand '" + p.hand.name + "' cannot reach object '" + p.object.name + "' placed by task '" +
                  p.task.name + "'" + (p.task.source.empty() ? std::string() : " (" + p.task.source + ")") +
                  ": finger '" + finger + "' found no collision-free touch in " + std::to_string(lib->attempts) +
                  " attempts";
      return false;
    }
  }
  for (size_t f = 0; f < p.hand.fingers.size(); ++f) {
    if (lib->library[f].empty()) {
      r->reason = "finger '" + p.hand.fingers[f].name + "' cannot follow its contact along the trajectory of task '" +
                  p.task.name + "' from any of the " + std::to_string(lib->touched[f]) +
                  " places it touches (joint limits, or a link reaching the object)";
      return false;
    }
  }
  return true;
}

// The sampled candidates counted into the result; the valid ones, best TVMMP first.
std::vector<const Candidate*> Rank(const SampleSet& s, PlanResult* r) {
  std::vector<const Candidate*> valid;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    if (!s.done[i]) continue;
    ++r->sampled;
    const Candidate& c = s.candidates[i];
    r->whole_sampled += s.whole[i];
    r->whole_valid += s.whole[i] && !c.reject;
    if (!c.reject) {
      valid.push_back(&c);
    } else {
      ++r->rejected[*c.reject];
    }
  }
  r->scored = r->sampled;
  for (const auto& kv : r->rejected) r->scored -= IsBeforeScoring(kv.first) ? kv.second : 0;
  r->stopped_by = s.out_of_time ? StopReason::kTimeLimit : StopReason::kMaxCandidates;
  r->seconds_to_first_valid = s.first_valid;
  std::stable_sort(valid.begin(), valid.end(),
                   [](const Candidate* a, const Candidate* b) { return SortKey(a->tvmmp) > SortKey(b->tvmmp); });
  return valid;
}

// The local search's candidates among the ranked ones, best TVMMP first (ties: the sampled ones
// first).
void Merge(const std::vector<Candidate>& improved, std::vector<const Candidate*>* ranked) {
  for (const Candidate& c : improved) ranked->push_back(&c);
  std::stable_sort(ranked->begin(), ranked->end(),
                   [](const Candidate* a, const Candidate* b) { return SortKey(a->tvmmp) > SortKey(b->tvmmp); });
}

// Refinement from the chosen grasp and the selection's other starts; the best refined grasp that
// has an approach (and passes the check) replaces the chosen one.
void RefineSelected(const GraspProblem& p, ApproachPlanner* approach, RunClock* clock, Selection* sel, PlanResult* r) {
  Evaluator ev(p);
  r->refine_before = r->refine_after = MinOf(sel->grasp.profile);
  if (p.options.refine.evaluations <= 0) return;
  Progress(p, *clock, "refining the contacts from min TVMMP " + std::to_string(r->refine_before));
  std::vector<Refinement> refined;
  std::vector<Followed> starts{sel->grasp};
  starts.insert(starts.end(), sel->others.begin(), sel->others.end());
  for (const Followed& s : starts) {
    if (clock->OutOfTime()) break;
    refined.push_back(Refine(ev, s, *clock));
    r->refine_evaluations += refined.back().evaluations;
    r->refine_gradients += refined.back().gradients;
    ++r->refine_starts;
  }
  std::stable_sort(refined.begin(), refined.end(),
                   [](const Refinement& a, const Refinement& b) { return SortKey(a.after) > SortKey(b.after); });
  for (const Refinement& x : refined) {
    if (!(x.after > r->refine_before)) break;
    ApproachPath path;
    // The refined grasp needs its own approach and check; without them the chosen grasp stays.
    if (!approach->Plan(x.best.grasp, &path) || !Verify(p, ev, x.best, path, true, r)) continue;
    sel->grasp = x.best;
    sel->approach = path;
    r->refine_after = x.after;
    break;
  }
}

}  // namespace

PlanResult PlanGrasp(const Hand& hand, const ObjectModel& object, const Task& task, const PlannerOptions& options) {
  RunClock clock(options.time_limit);
  const ScopedSetting<OmplLogLevel> quiet(ompl::msg::LOG_NONE);
  const GraspProblem p = MakeProblem(hand, object, task, options);
  PlanResult r = StartResult(p);
  CheckOpenPose(p);
  const int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  clock.Lap("setup");

  LibraryBuild lib;
  if (!p.free_hand && !Library(p, threads, &clock, &lib, &r)) {
    r.timings = clock.Timings("result");
    return r;
  }
  const SampleSet samples = SampleCandidates(p, p.free_hand ? nullptr : &lib.library, threads, clock);
  std::vector<const Candidate*> ranked = Rank(samples, &r);
  clock.Lap("sampling");
  const std::vector<Candidate> improved =
      ImproveCandidates(p, p.free_hand ? nullptr : &lib.library, ranked, threads, clock);
  Merge(improved, &ranked);
  clock.Lap("local_search");

  ApproachPlanner approach(p, &clock);
  Selection sel = SelectGrasp(p, ranked, threads, &approach, &clock, &r);
  if (!sel.found) {
    NoGrasp(p, static_cast<int>(ranked.size()), sel.failure, &r, &samples.candidates);
    r.timings = clock.Timings("result");
    return r;
  }
  RefineSelected(p, &approach, &clock, &sel, &r);
  clock.Lap("refinement");

  Evaluator ev(p);
  FillGrasp(ev, sel.grasp, &r);
  r.approach_path = sel.approach.q;
  r.approach_base = sel.approach.base;
  for (const Selection::Alternative& a : sel.alternatives) {
    PlanResult x = StartResult(p);
    FillGrasp(ev, a.grasp, &x);
    r.alternatives.push_back(
        {x.tvmmp, x.min_tvmmp, x.q, x.squeeze, x.base, x.contacts, x.profile, a.approach.q, a.approach.base});
  }
  r.timings = clock.Timings("result");
  return r;
}

PlanResult EvaluateGrasp(const Hand& hand, const ObjectModel& object, const Task& task, const Eigen::VectorXd& q,
                         const Eigen::Isometry3d& base, const std::vector<Eigen::Vector3d>& contacts,
                         const PlannerOptions& options) {
  RunClock clock(options.time_limit);
  if (q.size() != hand.num_dofs()) {
    throw Error("evaluate grasp: q has " + std::to_string(q.size()) + " entries, hand '" + hand.name + "' has " +
                std::to_string(hand.num_dofs()) + " joints");
  }
  if (!q.allFinite()) throw Error("evaluate grasp: q has a NaN or infinite entry");
  if (contacts.size() != hand.fingers.size()) {
    throw Error("evaluate grasp: " + std::to_string(contacts.size()) + " contact points for the " +
                std::to_string(hand.fingers.size()) + " fingers of hand '" + hand.name + "'");
  }
  for (size_t f = 0; f < contacts.size(); ++f) {
    if (!contacts[f].allFinite())
      throw Error("evaluate grasp: contact " + std::to_string(f) + " has a NaN or infinite coordinate");
  }
  const GraspProblem p = MakeProblem(hand, object, task, options);
  PlanResult r = StartResult(p);
  r.sampled = 1;
  Followed g;
  g.grasp.q = q;
  g.grasp.base = p.free_hand ? base : hand.base_pose;
  Evaluator ev(p);
  const HandState s = geometry::ForwardKinematics(hand, q, g.grasp.base);
  ev.scene().SetHand(s);
  std::string detail;
  Verdict why = ev.scene().Check(std::vector<bool>(hand.fingers.size(), true), &detail);
  // The physical contact of every tip (metric/spec.md section 9); the given points must be where the
  // tips touch.
  g.grasp.contacts.resize(contacts.size());
  for (size_t f = 0; f < contacts.size() && !why; ++f) {
    g.grasp.contacts[f].part = ev.Nearest(static_cast<int>(f), s).part;
    why = ev.Physical(static_cast<int>(f), s, &g.grasp.contacts[f]);
    const double off = (p.start * g.grasp.contacts[f].point - contacts[f]).norm();
    if (!why && off > 2e-3) {
      why = Rejection::kContactOutOfBand;
      detail = "finger '" + hand.fingers[f].name + "' touches the object " + std::to_string(off) +
               " m from the given contact point";
    } else if (why) {
      detail = "finger '" + hand.fingers[f].name + "'";
    }
  }
  if (!why) why = ev.Profile(g.grasp, &g.profile, &detail);
  if (why) {
    r.reason = std::string(ToString(*why)) + (detail.empty() ? "" : ": " + detail);
    ++r.rejected[*why];
  } else {
    r.scored = 1;
    FillGrasp(ev, g, &r);
  }
  r.timings = clock.Timings("evaluation");
  return r;
}

}  // namespace tvmmp::planner
