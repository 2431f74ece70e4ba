// The default plan-grasp run (the paper's hand, the ball, the lift task, seed 1, default
// options: 1500 candidates, all cores, 60 refinement evaluations), end to end without the file
// loading: time to the first valid grasp, candidates sampled per second, and the phases.
//   plan_grasp_benchmark [--benchmark_repetitions=3]
// A second case does the same for the Allegro hand lifting the box (free wrist), and three more
// for real hands on YCB scans (16k triangles; the Allegro hand's tips are 1398-triangle meshes,
// the Shadow hand's links all meshes): the apple with the Allegro hand, the sugar box with the
// Shadow hand (bare URDF), the soup can with the Barrett hand, and the sugar box with the LEAP
// hand (bare URDF: 12,524-triangle pads that touch with their whole tip link, geometry/tip.h).
#include <benchmark/benchmark.h>

#include <string>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/planner/planner.h"

namespace {

using namespace tvmmp;

const std::string kData = TVMMP_SOURCE_DIR;

void Plan(benchmark::State& state, const std::string& hand_name, const std::string& object_name) {
  const geometry::Hand hand = geometry::LoadHand(kData + "/configs/hands/" + hand_name);
  const planner::ObjectModel object =
      planner::LoadObject(kData + "/configs/objects/" + object_name + ".yaml", kData + "/configs/objects");
  const planner::Task task = planner::LoadTask(kData + "/configs/tasks/lift.yaml");
  planner::PlanResult r;
  double first = 0, sampling = 0, profile = 0, approach = 0, refinement = 0, total = 0, sampled = 0, scored = 0;
  for (auto _ : state) {
    r = planner::PlanGrasp(hand, object, task, planner::PlannerOptions{});
    if (!r.ok()) state.SkipWithError(r.reason.c_str());
    first += r.seconds_to_first_valid;
    sampling += r.timings["sampling"];
    profile += r.timings["profile"];
    approach += r.timings["approach"];
    refinement += r.timings.count("refinement") ? r.timings["refinement"] : 0.0;
    total += r.timings["total"];
    sampled += r.sampled;
    scored += r.scored;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["first_valid_s"] = first / n;
  state.counters["candidates_per_s"] = sampled / sampling;
  state.counters["scored"] = scored / n;
  state.counters["sampling_s"] = sampling / n;
  state.counters["profile_s"] = profile / n;
  state.counters["approach_s"] = approach / n;
  state.counters["refinement_s"] = refinement / n;
  state.counters["total_s"] = total / n;
  state.counters["min_tvmmp"] = r.min_tvmmp;
}

void BM_PlanGraspDefault(benchmark::State& state) { Plan(state, "paper_hand.yaml", "ball"); }
void BM_PlanGraspAllegroBox(benchmark::State& state) { Plan(state, "allegro_right.yaml", "box"); }
void BM_PlanGraspAllegroYcbApple(benchmark::State& state) { Plan(state, "allegro_right.yaml", "ycb_apple"); }
void BM_PlanGraspShadowYcbSugarBox(benchmark::State& state) {
  Plan(state, "shadow_hand/shadow_hand_right.urdf", "ycb_sugar_box");
}
void BM_PlanGraspBarrettYcbSoupCan(benchmark::State& state) { Plan(state, "barrett_bh8.yaml", "ycb_tomato_soup_can"); }
void BM_PlanGraspLeapYcbSugarBox(benchmark::State& state) {
  Plan(state, "leap_hand/leap_hand_right.urdf", "ycb_sugar_box");
}

BENCHMARK(BM_PlanGraspDefault)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PlanGraspAllegroBox)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PlanGraspAllegroYcbApple)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PlanGraspShadowYcbSugarBox)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PlanGraspBarrettYcbSoupCan)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_PlanGraspLeapYcbSugarBox)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
