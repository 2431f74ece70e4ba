#include "local_search.h"

#include <memory>

#include "candidate_sampler.h"
#include "parallel.h"

namespace tvmmp::planner {

namespace {

// Coordinate ascent from `start` (index `s` among the starts, for the free hand's seeds).
Candidate Ascend(CandidateSampler* sampler, const GraspProblem& p, const PlacementLibrary* library,
                 const Candidate& start, int s, const RunClock& clock) {
  const SearchOptions& o = p.options.search;
  const int F = static_cast<int>(p.hand.fingers.size());
  Candidate best = start;
  for (int sweep = 0; sweep < o.ascent_sweeps && !clock.OutOfTime(); ++sweep) {
    bool improved = false;
    for (int f = 0; f < F; ++f) {
      const int n = library != nullptr ? static_cast<int>((*library)[f].size()) : o.ascent_variants;
      Candidate round_best = best;
      for (int j = 0; j < n; ++j) {
        if (library != nullptr && j == best.placement[f]) continue;
        const std::uint64_t tag = (static_cast<std::uint64_t>(s) << 40) ^ (static_cast<std::uint64_t>(sweep) << 32) ^
                                  (static_cast<std::uint64_t>(f) << 24) ^ static_cast<std::uint64_t>(j);
        const Candidate v = sampler->Variant(best, f, j, tag);
        if (!v.reject && SortKey(v.tvmmp) > SortKey(round_best.tvmmp)) round_best = v;
      }
      if (SortKey(round_best.tvmmp) > SortKey(best.tvmmp)) {
        best = round_best;
        improved = true;
      }
    }
    if (!improved) break;
  }
  return best;
}

}  // namespace

std::vector<Candidate> ImproveCandidates(const GraspProblem& p, const PlacementLibrary* library,
                                         const std::vector<const Candidate*>& ranked, int threads,
                                         const RunClock& clock) {
  std::vector<const Candidate*> starts;
  for (const Candidate* c : ranked) {
    if (static_cast<int>(starts.size()) >= p.options.search.ascent_starts) break;
    if (FarFromAll(*c, starts, p.options.refine.distinct)) starts.push_back(c);
  }
  std::vector<Candidate> out(starts.size());
  ParallelFor(
      threads, static_cast<int>(starts.size()), [&]() { return std::make_unique<CandidateSampler>(p, library); },
      [&](std::unique_ptr<CandidateSampler>& sampler, int s) {
        out[s] = Ascend(sampler.get(), p, library, *starts[s], s, clock);
      });
  std::vector<Candidate> improved;
  for (size_t s = 0; s < out.size(); ++s) {
    if (SortKey(out[s].tvmmp) > SortKey(starts[s]->tvmmp)) improved.push_back(out[s]);
  }
  return improved;
}

}  // namespace tvmmp::planner
