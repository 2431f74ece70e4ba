#include "selection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <set>
#include <string>

#include "evaluator.h"
#include "parallel.h"
#include "result.h"

namespace tvmmp::planner {

namespace {

// Candidates [from, to) of `ranked` followed along the trajectory on `threads` threads: the
// profiles and, for those that failed, why and where.
// Candidates not started before the time limit are left out (`skipped`).
struct Batch {
  std::vector<std::vector<ProfilePoint>> profiles;
  std::vector<Verdict> why;
  std::vector<std::string> detail;
  std::vector<char> skipped;
  // The friction each followed grasp needs (RequiredFrictionAlong), only where no grasp of the
  // batch has a minimum TVMMP above 0: the second objective then. NaN: not computed, or none
  // holds.
  std::vector<double> need;
  int num_skipped() const { return static_cast<int>(std::count(skipped.begin(), skipped.end(), 1)); }
};
Batch Follow(const GraspProblem& p, const std::vector<const Candidate*>& ranked, int from, int to, int threads,
             const RunClock& clock) {
  Batch b;
  const int n = to - from;
  b.profiles.resize(n);
  b.why.resize(n);
  b.detail.resize(n);
  b.skipped.assign(n, 0);
  ParallelFor(
      threads, n, [&]() { return std::make_unique<Evaluator>(p); },
      [&](std::unique_ptr<Evaluator>& ev, int k) {
        if (clock.OutOfTime()) {
          b.skipped[k] = 1;
          return;
        }
        b.why[k] = ev->Profile(*ranked[from + k], &b.profiles[k], &b.detail[k]);
      });
  b.need.assign(n, std::numeric_limits<double>::quiet_NaN());
  bool moves = false;  // some followed grasp can move the object along the RVDS
  for (int k = 0; k < n; ++k) moves = moves || (!b.skipped[k] && !b.why[k] && SortKey(MinOf(b.profiles[k])) > 0);
  if (moves) return b;
  ParallelFor(
      threads, n, [&]() { return std::make_unique<Evaluator>(p); },
      [&](std::unique_ptr<Evaluator>& ev, int k) {
        if (b.skipped[k] || b.why[k] || clock.OutOfTime()) return;
        MeasureWorkspace ws;
        b.need[k] = RequiredFrictionAlong(*ev, *ranked[from + k], b.profiles[k], &ws);
      });
  return b;
}

// Ranks followed grasps: the larger minimum TVMMP first; among grasps whose minimum is 0, the
// smaller required friction first (those with none computed or none holding last).
bool Better(const Batch& b, int x, int y) {
  const double kx = SortKey(MinOf(b.profiles[x])), ky = SortKey(MinOf(b.profiles[y]));
  if (kx != ky) return kx > ky;
  if (kx > 0) return false;
  const double nx = b.need[x], ny = b.need[y];
  if (std::isnan(ny)) return !std::isnan(nx);
  return !std::isnan(nx) && nx < ny;
}

// The followed grasps of a batch, best minimum TVMMP first (ties keep the TVMMP order).
std::vector<int> Order(const Batch& b, PlanResult* r) {
  std::vector<int> order;
  for (int k = 0; k < static_cast<int>(b.why.size()); ++k) {
    if (b.skipped[k]) continue;
    if (!b.why[k]) {
      order.push_back(k);
    } else {
      ++r->rejected[*b.why[k]];
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return Better(b, x, y); });
  return order;
}

// Distinct refinement starts after the chosen one: the next best of the batch, each differing
// from the chosen and the starts taken by more than the options' distance.
std::vector<Followed> Others(const GraspProblem& p, const std::vector<const Candidate*>& ranked, int from,
                             const Batch& b, const std::vector<int>& order, int chosen) {
  std::vector<Followed> out;
  const RefineOptions& o = p.options.refine;
  std::vector<const Candidate*> taken{ranked[from + chosen]};
  for (int k : order) {
    if (static_cast<int>(out.size()) + 1 >= o.starts) break;
    const Candidate* c = ranked[from + k];
    if (!FarFromAll(*c, taken, o.distinct)) continue;
    taken.push_back(c);
    out.push_back({*c, b.profiles[k]});
  }
  return out;
}

}  // namespace

bool Verify(const GraspProblem& p, Evaluator& ev, const Followed& g, const ApproachPath& path, bool refined,
            PlanResult* r) {
  if (!p.options.verify) return true;
  PlanResult trial = *r;
  trial.approach_path = path.q;
  trial.approach_base = path.base;
  FillGrasp(ev, g, &trial);
  r->checks.push_back({MinOf(g.profile), refined, p.options.verify(trial)});
  if (!r->checks.back().verdict.passed) return false;
  r->check = static_cast<int>(r->checks.size()) - 1;
  return true;
}

Selection SelectGrasp(const GraspProblem& p, const std::vector<const Candidate*>& ranked, int threads,
                      ApproachPlanner* approach, RunClock* clock, PlanResult* r) {
  Selection sel;
  Evaluator ev(p);
  const int batch = p.options.search.profile_candidates, n = static_cast<int>(ranked.size());
  auto enough = [&]() { return sel.found && static_cast<int>(sel.alternatives.size()) + 1 >= p.options.num_grasps; };
  std::vector<const Candidate*> taken;    // the grasps returned so far
  std::set<std::pair<int, int>> blocked;  // finger placements found unreachable once
  bool checks_spent = false;
  for (int from = 0; from < n && !enough() && !checks_spent && (from == 0 || !clock->OutOfTime()); from += batch) {
    const int to = std::min(n, from + batch);
    const Batch b = Follow(p, ranked, from, to, threads, *clock);
    if (from == 0 && !b.skipped[0] && b.why[0])
      sel.failure.best_why = std::string(ToString(*b.why[0])) + " " + b.detail[0];
    sel.failure.profiled = to - b.num_skipped();
    if (b.num_skipped() > 0) {
      sel.failure.out_of_time = true;
      r->stopped_by = StopReason::kTimeLimit;
    }
    const std::vector<int> order = Order(b, r);
    sel.failure.followed += static_cast<int>(order.size());
    clock->Lap("profile");
    for (int k : order) {
      if (enough()) break;
      if (clock->OutOfTime()) {
        sel.failure.out_of_time = true;
        r->stopped_by = StopReason::kTimeLimit;
        break;
      }
      const Candidate& c = *ranked[from + k];
      if (!FarFromAll(c, taken, p.options.grasp_distance)) continue;
      bool skip = false;
      for (size_t f = 0; f < c.placement.size(); ++f)
        skip = skip || blocked.count({static_cast<int>(f), c.placement[f]});
      int failed = -1;
      ApproachPath path;
      if (skip || !approach->Plan(c, &path, &failed)) {
        if (failed >= 0 && failed < static_cast<int>(c.placement.size())) blocked.insert({failed, c.placement[failed]});
        ++r->rejected[Rejection::kNoApproachPath];
        continue;
      }
      clock->Lap("approach");
      const Followed g{c, b.profiles[k]};
      const bool passed = Verify(p, ev, g, path, false, r);
      if (p.options.verify) clock->Lap("verification");
      if (passed) taken.push_back(&c);
      if (passed && !sel.found) {
        sel.found = true;
        sel.grasp = g;
        sel.approach = path;
        sel.others = Others(p, ranked, from, b, order, k);
      } else if (passed) {
        sel.alternatives.push_back({g, path});
      } else {
        ++r->rejected[Rejection::kSimulationFailed];
      }
      if (static_cast<int>(r->checks.size()) >= p.options.verify_candidates) {
        checks_spent = true;
        break;
      }
    }
    clock->Lap("approach");
  }
  return sel;
}

}  // namespace tvmmp::planner
