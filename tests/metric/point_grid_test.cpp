// PointGrid against a brute-force scan: every query finds a stored point within the radius
// exactly when one exists, in 3-D (mesh welding) and 6-D (polytope vertices), with points
// placed on and around cell walls where the neighbour search matters.
#include "tvmmp/metric/point_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace tvmmp {
namespace {

void CheckAgainstScan(int dim, unsigned seed) {
  const double radius = 0.1;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-1.0, 1.0), jitter(-1.5 * radius, 1.5 * radius);
  std::uniform_int_distribution<int> wall(-3, 3);
  std::vector<VectorXd> stored;
  PointGrid grid(radius);
  for (int i = 0; i < 400; ++i) {
    VectorXd p(dim);
    // Half the points sit near a wall of the 4-radius cells along every axis.
    for (int m = 0; m < dim; ++m) {
      p[m] = i % 2 ? box(rng) : 4.0 * radius * wall(rng) + 0.5 * jitter(rng);
    }
    grid.Insert(p, i);
    stored.push_back(p);
  }
  int hits = 0, misses = 0;
  for (int q = 0; q < 4000; ++q) {
    VectorXd y = stored[q % stored.size()];
    for (int m = 0; m < dim; ++m) y[m] += jitter(rng) / std::sqrt(static_cast<double>(dim));
    bool any = false;
    for (const VectorXd& p : stored) any |= (p - y).norm() <= radius;
    const int found = grid.Find(y);
    if (found >= 0) {
      EXPECT_LE((stored[found] - y).norm(), radius) << "query " << q;
    }
    EXPECT_EQ(found >= 0, any) << "dim " << dim << " query " << q;
    (any ? hits : misses) += 1;
  }
  // Both outcomes were exercised.
  EXPECT_GT(hits, 400);
  EXPECT_GT(misses, 400);
}

TEST(PointGrid, MatchesBruteForceIn3D) { CheckAgainstScan(3, 11); }
TEST(PointGrid, MatchesBruteForceIn6D) { CheckAgainstScan(6, 12); }

}  // namespace
}  // namespace tvmmp
