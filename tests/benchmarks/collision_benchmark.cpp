// Query rate of the collision world: a fingertip capsule against the shipped ball (20480
// triangles, BVH built once) at poses around it (apart, touching, penetrating), and against the
// table. The planner asks these thousands of times per second. And the object surface's own
// queries (closest point, "is the surface within d") on a YCB scan, the fingertip model's
// inner loop.
#include <benchmark/benchmark.h>

#include <random>

#include "tvmmp/geometry/collision.h"
#include "tvmmp/geometry/surface.h"

namespace {

using namespace tvmmp::geometry;

std::vector<Eigen::Isometry3d> Poses(double min_gap, double max_gap) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> gap(min_gap, max_gap);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < 256; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = (0.1 + 0.01 + gap(rng)) * dir;
    T.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    out.push_back(T);
  }
  return out;
}

// The ball (body 0) and a fingertip capsule, radius 1 cm, 5 cm between the cap centres (body 1).
void BallAndCapsule(CollisionWorld* w) {
  w->AddMesh(LoadMesh(std::string(TVMMP_SOURCE_DIR) + "/meshes/ball.obj"));
  LinkShape cap;
  cap.type = LinkShape::Type::kCapsule;
  cap.radius = 0.01;
  cap.length = 0.05;
  w->AddLink(cap);
}

// Arguments: gap range in 0.1 mm (min, max); negative is penetration.
void BM_CapsuleBall(benchmark::State& state) {
  CollisionWorld w;
  BallAndCapsule(&w);
  const int ball = 0, link = 1;
  const auto poses = Poses(1e-4 * state.range(0), 1e-4 * state.range(1));
  size_t i = 0;
  for (auto _ : state) {
    w.SetPose(link, poses[i++ % poses.size()]);
    benchmark::DoNotOptimize(w.Query(link, ball));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CapsuleBall)->Args({100, 500})->Args({0, 10})->Args({-40, -10})->Unit(benchmark::kMicrosecond);

void BM_CapsuleBallCollide(benchmark::State& state) {
  CollisionWorld w;
  BallAndCapsule(&w);
  const int ball = 0, link = 1;
  const auto poses = Poses(-0.004, 0.05);
  size_t i = 0;
  for (auto _ : state) {
    w.SetPose(link, poses[i++ % poses.size()]);
    benchmark::DoNotOptimize(w.Collide(link, ball));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CapsuleBallCollide)->Unit(benchmark::kMicrosecond);

// Points 0-15 mm outside the shipped YCB banana (16,384 triangles), off area-weighted surface
// samples along their normals: where a fingertip's sphere centre and its parts are asked about.
std::vector<Eigen::Vector3d> NearBanana(const Surface& s) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> gap(0.0, 0.015);
  std::vector<Eigen::Vector3d> out;
  for (const SurfacePoint& p : s.Sample(512, rng)) out.push_back(p.position + gap(rng) * p.face_normal);
  return out;
}

const Surface& Banana() {
  static const Surface s(LoadMesh(std::string(TVMMP_SOURCE_DIR) + "/meshes/ycb/banana.obj"));
  return s;
}

void BM_SurfaceClosest(benchmark::State& state) {
  const Surface& s = Banana();
  const auto points = NearBanana(s);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.Closest(points[i++ % points.size()]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SurfaceClosest)->Unit(benchmark::kMicrosecond);

// Argument: the distance asked [mm].
void BM_SurfaceWithin(benchmark::State& state) {
  const Surface& s = Banana();
  const auto points = NearBanana(s);
  const double d = 1e-3 * static_cast<double>(state.range(0));
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.Within(points[i++ % points.size()], d));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SurfaceWithin)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
