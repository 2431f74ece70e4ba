// TVMP and TVMM (Problem 1) of spatial grasps: 3, 4 or 5 of the paper's fingers (4 joints each,
// RE 25 + 1:40, gravity torques) standing around a ball of radius 0.1 m and holding it by their
// fingertips (F-points, mu 0.3), one REFS vertex (the weight, 1 N), friction pyramids of 8 or 16
// sides (testing::RingGrasp), and the paper's Case 2 grasp with all F-points lifted 2 cm.
// Arguments: fingers, pyramid sides, -log10 of the tolerance, rounded (PolytopeOptions::rounded,
// 0 or 1). Counters: LPs, vertices, facets,
// the volume TVMM (tvmm), rounds, simplex iterations of the gauge and support LPs and the
// seconds spent in the LP oracle, in the cuts of the outer approximation and in the volume.
//   polytope_benchmark --benchmark_filter=Ring/4/8/4/0
#include <benchmark/benchmark.h>

#include <cmath>

#include "support/paper_hand.h"
#include "tvmmp/metric/polytope.h"

namespace {

using namespace tvmmp;

// One polytope per iteration with tolerance 10^-exponent; the counters of the last one.
void Run(benchmark::State& state, const GraspSystem& s, int64_t exponent, bool rounded = false) {
  PolytopeOptions o;
  o.tolerance = std::pow(10.0, -static_cast<double>(exponent));
  o.rounded = rounded;
  PolytopeWorkspace ws;
  PolytopeResult r;
  for (auto _ : state) ws.Compute(s, o, &r);
  if (r.status != PolytopeStatus::kOk) {
    state.SkipWithError(("polytope " + std::string(ToString(r.status)) + ": " + r.reason).c_str());
    return;
  }
  state.counters["lps"] = r.stats.lp_count;
  state.counters["vertices"] = static_cast<double>(r.vertices.size());
  state.counters["facets"] = static_cast<double>(r.facets.size());
  state.counters["rounds"] = r.stats.rounds;
  state.counters["hull_confirmed"] = r.stats.hull_confirmed;
  state.counters["oracle_s"] = r.stats.oracle_seconds;
  state.counters["hull_s"] = r.stats.hull_seconds;
  state.counters["volume_s"] = r.stats.volume_seconds;
  state.counters["tvmm"] = r.volume;
  state.counters["gauge_its"] = r.stats.gauge_iterations;
  state.counters["support_its"] = r.stats.support_iterations;
}

void BM_Ring(benchmark::State& state) {
  Run(state, testing::RingGrasp(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))), state.range(2),
      state.range(3) != 0);
}
BENCHMARK(BM_Ring)
    ->ArgsProduct({{3, 4, 5}, {8, 16}, {3}, {0}})
    ->Args({3, 8, 4, 0})
    ->Args({3, 16, 4, 0})
    ->Args({4, 8, 4, 0})
    ->Args({4, 16, 4, 0})
    ->ArgsProduct({{4}, {8, 16}, {3, 4}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_PaperCase2AllF(benchmark::State& state) {
  Run(state, testing::PaperCase2(ContactState::kF, 0.02), state.range(0));
}
BENCHMARK(BM_PaperCase2AllF)->DenseRange(3, 5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
