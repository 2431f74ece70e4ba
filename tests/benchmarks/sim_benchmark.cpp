// A planned grasp in MuJoCo (tvmmp::sim): the default plan-grasp job's ball lift, and the Allegro
// hand lifting the box and the mug (non-convex: 256 convex pieces), simulated with the default
// options (grasp, hold 2 s, task 1.5 s; the mug's decomposition made once, outside the timing).
//   sim_benchmark [--benchmark_repetitions=3]
// Counters: simulated seconds per wall second, and whether the grasp passed.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"
#include "tvmmp/sim/simulate.h"

namespace {

using namespace tvmmp;

const std::string kData = TVMMP_SOURCE_DIR;

void Simulate(benchmark::State& state, const std::string& hand_name, const std::string& object_name) {
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/" + hand_name + ".yaml");
  const planner::ObjectModel object =
      planner::LoadObject(kData + "/configs/objects/" + object_name + ".yaml", kData + "/configs/objects");
  const planner::Task task = planner::LoadTask(kData + "/configs/tasks/lift.yaml");
  const planner::PlanResult plan = planner::PlanGrasp(hand, object, task, planner::PlannerOptions{});
  if (!plan.ok()) {
    state.SkipWithError(plan.reason.c_str());
    return;
  }
  sim::SimOptions o;
  o.object_geometry = std::make_shared<const sim::ObjectGeometry>(sim::MakeObjectGeometry(object, o.model));
  double simulated = 0, wall = 0, passed = 0;
  for (auto _ : state) {
    const sim::SimReport r = sim::SimulateGrasp(hand, object, task, plan, o);
    simulated += r.simulated_seconds;
    wall += r.wall_seconds;
    passed += r.passed;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["realtime_factor"] = simulated / wall;
  state.counters["passed"] = passed / n;
}

void BM_BallLiftPaperHand(benchmark::State& state) { Simulate(state, "paper_hand", "ball"); }
void BM_BoxLiftAllegro(benchmark::State& state) { Simulate(state, "allegro_right", "box"); }
void BM_MugLiftAllegro(benchmark::State& state) { Simulate(state, "allegro_right", "mug"); }
BENCHMARK(BM_BallLiftPaperHand)->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK(BM_BoxLiftAllegro)->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK(BM_MugLiftAllegro)->Unit(benchmark::kSecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
