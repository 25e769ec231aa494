#include "sarbench/maps/distance_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "sarbench/core/rng.hpp"

namespace sarbench::maps {
namespace {

TEST(DistanceField, MatchesBruteForceOnRandomGrids) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    GridGeometry g;
    g.resolution = 0.2;
    g.size = Index3(17 + static_cast<int>(seed), 13, 9);
    BitGrid occ(g.size);
    for (int z = 0; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x)
          if (rng.uniform() < 0.02) occ.set(x, y, z, true);
    const double max_d = 1.5;
    const Index3 lo(3, 2, 1), hi(12, 10, 7);
    const DistanceField df(g, occ, lo, hi, max_d);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Index3 i(x, y, z);
          const double brute = nearest_occupied_distance_brute(g, occ, g.center(i), max_d);
          ASSERT_NEAR(df.at(i), brute, 1e-6) << "seed " << seed << " at " << x << "," << y << "," << z;
        }
  }
}

// The shell search gives the field's values exactly (the trajectory metrics rely on that), below any bound;
// on sparse and dense grids, at the faces of the grid, and with bounds between voxel distances.
TEST(DistanceField, ShellSearchGivesTheFieldsValuesBelowItsBound) {
  for (const double density : {0.003, 0.02, 0.2}) {
    Rng rng(11);
    GridGeometry g;
    g.resolution = 0.1;
    g.size = Index3(23, 19, 11);
    BitGrid occ(g.size);
    for (int z = 0; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x)
          if (rng.uniform() < density) occ.set(x, y, z, true);
    const double max_d = 1.0;
    const DistanceField df(g, occ, Index3::Zero(), g.size - Index3::Ones(), max_d);
    int below = 0;
    for (int z = 0; z < g.size.z(); ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x) {
          const Index3 i(x, y, z);
          for (const double bound : {max_d, 0.25, 0.1}) {
            const double expect = std::min(df.at(i), bound);
            ASSERT_EQ(nearest_occupied_distance(g, occ, i, bound), expect)
                << "density " << density << " at " << x << "," << y << "," << z << " bound " << bound;
            below += expect < bound;
          }
        }
    EXPECT_GT(below, 100);  // the bounds cut real distances, not only capped ones
  }
}

TEST(DistanceField, EmptyGridIsCapped) {
  GridGeometry g;
  g.size = Index3(5, 5, 5);
  const BitGrid occ(g.size);
  const DistanceField df(g, occ, Index3::Zero(), Index3::Constant(4), 0.3);
  EXPECT_DOUBLE_EQ(df.at(Index3(2, 2, 2)), 0.3);
  EXPECT_DOUBLE_EQ(nearest_occupied_distance(g, occ, Index3(2, 2, 2), 0.3), 0.3);
}

}  // namespace
}  // namespace sarbench::maps
