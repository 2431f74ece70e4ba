// TVMMP of the paper's Case 2 grasp: spatial, 4 fingers x 4 joints, RE 25 + 1:40 ranges,
// 2 F-points, 2 S-points, 1 D-point, 1 REFS vertex, 4 non-zero RVDS vertices (4 LPs).
//   cold: a new workspace per evaluation (GLPK problem built from scratch)
//   warm: one workspace, each evaluation a grasp of the same structure with new numbers
#include <benchmark/benchmark.h>

#include <random>

#include "support/paper_hand.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/measure.h"

namespace {

using namespace tvmmp;

// Grasps of one structure with new numbers, as a planner produces them: the Case 2 grasp with
// every contact position moved by up to `move` m, every Jacobian entry scaled by up to
// +-`jac` (relative), mu and mg varied. Seeded; grasps that cannot hold the ball are dropped
// (the exact simplex confirms they are infeasible) so every evaluation timed is a full one.
std::vector<GraspSystem> Grasps(int n, double move, double jac) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<GraspSystem> out;
  for (int i = 0; static_cast<int>(out.size()) < n; ++i) {
    GraspSystem s = testing::PaperCase2(ContactState::kS, 0.0, 0.3 + 0.01 * (i % 16), 1.0 + 0.05 * (i % 16));
    for (Contact& c : s.contacts) {
      for (int k = 0; k < 3; ++k) c.position[k] += move * u(rng);
      for (int k = 0; k < c.jacobian.size(); ++k) c.jacobian.data()[k] *= 1.0 + jac * u(rng);
    }
    s.Finalize();
    if (ComputeTvmmp(s).status == LpStatus::kOptimal) out.push_back(s);
  }
  return out;
}

bool Check(benchmark::State& state, const MeasureResult& r) {
  if (r.status != LpStatus::kOptimal) {
    state.SkipWithError(("TVMMP not optimal: " + r.reason).c_str());
    return false;
  }
  return true;
}

void BM_MeasureCold(benchmark::State& state) {
  const auto grasps = Grasps(8, 0.002, 0.05);
  size_t i = 0;
  for (auto _ : state) {
    MeasureResult r = ComputeTvmmp(grasps[i++ % grasps.size()]);
    if (!Check(state, r)) break;
  }
  state.counters["lps"] = 4;
}
BENCHMARK(BM_MeasureCold)->Unit(benchmark::kMicrosecond);

// Arguments: contact moves in 0.1 mm, Jacobian change in percent.
void BM_MeasureWarm(benchmark::State& state) {
  const auto grasps = Grasps(16, 1e-4 * state.range(0), 0.01 * state.range(1));
  MeasureWorkspace ws;
  MeasureResult r;
  size_t i = 0;
  for (auto _ : state) {
    ws.Evaluate(grasps[i++ % grasps.size()], {}, &r);
    if (!Check(state, r)) break;
  }
  state.counters["rebuilds"] = ws.rebuilds();
}
BENCHMARK(BM_MeasureWarm)->Args({0, 0})->Args({20, 5})->Args({100, 20})->Unit(benchmark::kMicrosecond);

void BM_MeasureWarmRobust(benchmark::State& state) {
  const auto grasps = Grasps(16, 0.002, 0.05);
  MeasureWorkspace ws;
  MeasureResult r;
  MeasureOptions o;
  o.robust = true;
  size_t i = 0;
  for (auto _ : state) {
    ws.Evaluate(grasps[i++ % grasps.size()], o, &r);
    if (!Check(state, r)) break;
  }
}
BENCHMARK(BM_MeasureWarmRobust)->Unit(benchmark::kMicrosecond);

}  // namespace

// The shipped instance of the Case 2 grasp evaluated again and again on one workspace: the
// C++ side of tests/benchmarks/python_overhead.py (the same call from Python).
void BM_MeasureWarmInstance(benchmark::State& state) {
  const GraspSystem s = LoadInstance(std::string(TVMMP_SOURCE_DIR) + "/configs/instances/paper_case2_s.yaml");
  MeasureWorkspace ws;
  MeasureResult r;
  for (auto _ : state) {
    ws.Evaluate(s, {}, &r);
    if (!Check(state, r)) break;
  }
}
BENCHMARK(BM_MeasureWarmInstance)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
