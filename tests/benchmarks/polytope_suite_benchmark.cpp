// The velocity polytope on a randomized suite (testing::RandomPolytopeGrasp): 3 fingers of 1 to
// 3 joints each, so that S_ov spans k = 1 to 6 dimensions, with joint torques and speeds spread
// over 10^spread (S_ov up to about 1000 times longer than it is thick). Each instance at the
// tolerance 10^-exponent; the counters are the worst over the suite:
//   seconds        the slowest instance
//   excess         (reported support - true support) / (tol x |direction in z|) over 50 random
//                  directions per instance: at most 1 by the guarantee of polytope.h
//   shortfall      (true - reported support) / (tol x |direction in z|): at most 1 (S_ov within
//                  tol of the hull of the reported vertices)
//   facet_gap      |a facet's offset - the true support along its normal| / (tol x |normal in
//                  z|): the facets support S_ov (to round-off; at most 0.1)
//   support_rel    |reported - true| / |true| support
//   volume_exact   |face-lattice volume - the independent one| / volume: for k <= 4 FacetVolume
//                  (the reported facets' intersection), for k = 5, 6 with at most 3,000
//                  vertices VertexHullVolume (the hull of the reported vertices; FacetVolume's
//                  dual hull misplaces vertices there, and qhull takes minutes on more)
//   volume_bound   the largest volume_error_bound reported
//   vertex_excess  the worst excess of a reported vertex over a reported facet / tol (in z)
//   thin_facets    instances with a facet holding fewer than k vertices (must be 0)
//   aspect         the most elongated instance (condition number of the rounding map)
//   wrong_k        instances whose affine dimension differs from the F-points' (must be 0)
//   not_ok         instances whose status is not ok (limit, failed; must be 0)
// Arguments: instances, -log10 tolerance, seed, rounded (PolytopeOptions::rounded, 0 or 1). Every
// instance is printed when TVMMP_SUITE_VERBOSE is set. When TVMMP_SUITE_SAVE names a folder, every
// instance that is printed is also written there as suite_<i>.yaml (tvmmp-instance/1), to be run
// again alone with `tvmmp polytope --tolerance T [--rounded] suite_<i>.yaml`.
//   polytope_suite_benchmark --benchmark_filter=Suite/30/4/1/1
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "metric/polytope_checks.h"
#include "metric/test_instances.h"
#include "tvmmp/metric/instance_io.h"
#include "tvmmp/metric/polytope.h"

namespace {

using namespace tvmmp;

// Joints per finger for each affine dimension k = 1 .. 6.
constexpr std::array<std::array<int, 3>, 6> kPatterns = {
    {{1, 1, 2}, {1, 2, 2}, {2, 2, 2}, {2, 2, 3}, {2, 3, 3}, {3, 3, 3}}};

void BM_Suite(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  PolytopeOptions o;
  o.tolerance = std::pow(10.0, -static_cast<double>(state.range(1)));
  const unsigned seed = static_cast<unsigned>(state.range(2));
  o.rounded = state.range(3) != 0;
  const bool verbose = std::getenv("TVMMP_SUITE_VERBOSE") != nullptr;
  const char* save = std::getenv("TVMMP_SUITE_SAVE");
  auto keep = [&](const GraspSystem& s, int i) {
    if (save != nullptr) SaveInstance(s, std::string(save) + "/suite_" + std::to_string(i) + ".yaml");
  };
  double incidence = 0;
  int thin_facets = 0;
  double worst_s = 0, excess = 0, shortfall = 0, facet_gap = 0, rel = 0, exact = 0, bound = 0, aspect = 0, total = 0;
  int wrong_k = 0, not_ok = 0, skipped = 0;
  for (auto _ : state) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PolytopeWorkspace ws;
    for (int i = 0; i < n; ++i) {
      const int k = 1 + i % 6;
      GraspSystem s;
      PolytopeResult r;
      double seconds = 0;
      for (int attempt = 0;; ++attempt) {  // an instance that cannot hold its weight: the next
        s = testing::RandomPolytopeGrasp(rng, kPatterns[k - 1], 3.0 * u(rng));
        const auto t0 = std::chrono::steady_clock::now();
        ws.Compute(s, o, &r);
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r.status != PolytopeStatus::kInfeasible) break;
        ++skipped;
      }
      total += seconds;
      worst_s = std::max(worst_s, seconds);
      const int expected = testing::ExpectedDimension(s);
      if (r.status != PolytopeStatus::kOk) {
        ++not_ok;
        std::printf("instance %d: %s: %s\n", i, ToString(r.status), r.reason.c_str());
        keep(s, i);
        continue;
      }
      wrong_k += r.affine_dimension != expected;
      const testing::SupportCheck c = testing::CheckSupports(s, r, rng, 50);
      excess = std::max(excess, c.excess);
      shortfall = std::max(shortfall, c.shortfall);
      rel = std::max(rel, c.relative);
      // Segments (k = 1) are exact and have no tolerance to measure in.
      const testing::FacetSupportCheck fs =
          r.affine_dimension >= 2 ? testing::CheckFacetSupports(s, r) : testing::FacetSupportCheck();
      facet_gap = std::max(facet_gap, fs.gap);
      double e = 0;
      if (r.affine_dimension >= 2) bound = std::max(bound, r.volume_error_bound);
      const testing::FacetIncidence fi = testing::CheckFacetIncidence(r);
      if (r.affine_dimension >= 2) {
        incidence = std::max(incidence, fi.worst_excess);
        thin_facets += fi.fewest_on_facet < r.affine_dimension;
      }
      if (r.affine_dimension >= 2 && (r.affine_dimension <= 4 || r.vertices.size() <= 3000)) {
        const double v = r.affine_dimension <= 4 ? testing::FacetVolume(r) : testing::VertexHullVolume(r);
        e = std::abs(v - r.relative_volume) / r.relative_volume;
        exact = std::max(exact, e);
      }
      aspect = std::max(aspect, r.stats.rounding_aspect);
      if (verbose || seconds > 10.0 || c.excess > 1.0 || c.shortfall > 1.0 || fs.gap > 0.1 || e > 1e-9 ||
          r.affine_dimension != expected || fi.worst_excess > 1e-4) {
        std::printf(
            "instance %3d: k %d (expected %d), %6.3f s, %5zu vertices, %4zu facets, %6d LPs, %d rounds, %d rebuilds, "
            "aspect %8.1f, "
            "excess %.3f, shortfall %.3f, volume %.6g (bound %.1e, facets %.1e)\n",
            i, r.affine_dimension, expected, seconds, r.vertices.size(), r.facets.size(), r.stats.lp_count,
            r.stats.rounds, r.stats.rebuilds, r.stats.rounding_aspect, c.excess, c.shortfall, r.relative_volume,
            r.volume_error_bound, e);
        keep(s, i);
      }
    }
  }
  state.counters["seconds"] = worst_s;
  state.counters["mean_s"] = total / n;
  state.counters["excess"] = excess;
  state.counters["shortfall"] = shortfall;
  state.counters["facet_gap"] = facet_gap;
  state.counters["support_rel"] = rel;
  state.counters["volume_exact"] = exact;
  state.counters["volume_bound"] = bound;
  state.counters["vertex_excess"] = incidence;
  state.counters["thin_facets"] = thin_facets;
  state.counters["aspect"] = aspect;
  state.counters["wrong_k"] = wrong_k;
  state.counters["not_ok"] = not_ok;
  state.counters["infeasible_redrawn"] = skipped;
}
// The mixed suite (testing::RandomMixedGrasp: 12 to 16 joints, F/N/S/D contacts, four-quadrant
// ranges, one or two REFS vertices). Arguments: instances, -log10 tolerance (0: tolerance 0,
// exact), seed, rounded. Counters: the slowest and mean seconds, the most vertices and facets,
// how many took over 10 s, how many were not ok (limit, failed), and the draws redrawn
// (infeasible or unbounded). TVMMP_SUITE_VERBOSE prints every instance, TVMMP_SUITE_SAVE keeps
// them as mixed_<i>.yaml.
void BM_Mixed(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  PolytopeOptions o;
  o.tolerance = state.range(1) == 0 ? 0.0 : std::pow(10.0, -static_cast<double>(state.range(1)));
  const unsigned seed = static_cast<unsigned>(state.range(2));
  o.rounded = state.range(3) != 0;
  const bool verbose = std::getenv("TVMMP_SUITE_VERBOSE") != nullptr;
  const char* save = std::getenv("TVMMP_SUITE_SAVE");
  double worst_s = 0, total = 0;
  int most_vertices = 0, most_facets = 0, over_10s = 0, not_ok = 0, redrawn = 0;
  for (auto _ : state) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PolytopeWorkspace ws;
    for (int i = 0; i < n; ++i) {
      GraspSystem s;
      PolytopeResult r;
      double seconds = 0;
      for (;;) {
        s = testing::RandomMixedGrasp(rng, 3.0 * u(rng), u(rng) < 0.3);
        const auto t0 = std::chrono::steady_clock::now();
        ws.Compute(s, o, &r);
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r.status != PolytopeStatus::kInfeasible && r.status != PolytopeStatus::kUnbounded) break;
        ++redrawn;
      }
      total += seconds;
      worst_s = std::max(worst_s, seconds);
      over_10s += seconds > 10.0;
      not_ok += r.status != PolytopeStatus::kOk;
      most_vertices = std::max(most_vertices, static_cast<int>(r.vertices.size()));
      most_facets = std::max(most_facets, static_cast<int>(r.facets.size()));
      if (verbose || seconds > 10.0 || r.status != PolytopeStatus::kOk) {
        std::printf(
            "mixed %3d: %s, k %d, %d joints, %7.3f s, %6zu vertices, %5zu facets, %6d LPs, %d rebuilds, "
            "aspect %8.1f, volume %.9g (bound %.1e)\n",
            i, ToString(r.status), r.affine_dimension, s.num_joints(), seconds, r.vertices.size(), r.facets.size(),
            r.stats.lp_count, r.stats.rebuilds, r.stats.rounding_aspect, r.relative_volume, r.volume_error_bound);
        if (save != nullptr) SaveInstance(s, std::string(save) + "/mixed_" + std::to_string(i) + ".yaml");
      }
    }
  }
  state.counters["seconds"] = worst_s;
  state.counters["mean_s"] = total / n;
  state.counters["vertices"] = most_vertices;
  state.counters["facets"] = most_facets;
  state.counters["over_10s"] = over_10s;
  state.counters["not_ok"] = not_ok;
  state.counters["redrawn"] = redrawn;
}

BENCHMARK(BM_Suite)
    ->Args({200, 6, 1, 1})
    ->Args({200, 4, 1, 1})
    ->Args({30, 4, 1, 1})
    ->Args({30, 4, 1, 0})
    ->Args({12, 6, 1, 1})
    ->Args({12, 6, 1, 0})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

// Slow: at 1e-4 unrounded the 40 instances took 739 s (14 over 10 s, up to 1.3 million
// vertices): run one at a time.
BENCHMARK(BM_Mixed)
    ->Args({40, 3, 1, 0})
    ->Args({40, 4, 1, 0})
    ->Args({40, 4, 1, 1})
    ->Args({40, 6, 1, 1})
    ->Args({40, 0, 1, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

BENCHMARK_MAIN();
