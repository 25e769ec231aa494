#include "sarbench/maps/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sarbench::maps {
namespace {

GridGeometry small() {
  GridGeometry g;
  g.origin = Vec3(-1, -1, 0);
  g.resolution = 0.5;
  g.size = Index3(4, 4, 2);
  return g;
}

TEST(GridGeometry, IndexCentreRoundTrip) {
  const GridGeometry g = small();
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const Index3 i(x, y, z);
        EXPECT_EQ(g.index_of(g.center(i)), i);
        EXPECT_EQ(g.unlinear(g.linear(i)), i);
      }
  EXPECT_FALSE(g.contains(Vec3(1.01, 0, 0)));
  EXPECT_TRUE(g.contains(Vec3(0.99, 0.99, 0.99)));
  EXPECT_FALSE(g.in_bounds(Index3(-1, 0, 0)));
}

TEST(GridGeometry, FloorIntIsStdFloor) {
  // Integers, their neighbours one ulp away, halves, and negatives: floor_int must be std::floor's value.
  for (int k = -1000; k <= 1000; ++k) {
    for (const double v : {static_cast<double>(k), std::nextafter(static_cast<double>(k), -1e9),
                           std::nextafter(static_cast<double>(k), 1e9), k + 0.5, k - 1e-12, k + 1e-12}) {
      ASSERT_EQ(GridGeometry::floor_int(v), static_cast<int>(std::floor(v))) << v;
    }
  }
  EXPECT_EQ(GridGeometry::floor_int(-0.0), 0);
  EXPECT_EQ(GridGeometry::floor_int(-1e-300), -1);
  EXPECT_EQ(GridGeometry::floor_int(2147483646.5), 2147483646);
  EXPECT_EQ(GridGeometry::floor_int(-2147483647.5), -2147483648);
}

TEST(VoxelGrid, StatesAndCounts) {
  VoxelGrid grid(small(), VoxelState::kFree);
  EXPECT_TRUE(grid.all_known());
  EXPECT_EQ(grid.memory_bytes(), BitGrid(small().size).memory_bytes());
  grid.set_state(Index3(1, 1, 0), VoxelState::kOccupied);
  grid.set_state(Index3(2, 1, 0), VoxelState::kUnknown);
  EXPECT_FALSE(grid.all_known());
  EXPECT_EQ(grid.state(Index3(1, 1, 0)), VoxelState::kOccupied);
  EXPECT_EQ(grid.state(Index3(2, 1, 0)), VoxelState::kUnknown);
  EXPECT_EQ(grid.state(Index3(3, 1, 0)), VoxelState::kFree);
  const VoxelCounts c = grid.counts();
  EXPECT_EQ(c.occupied, 1);
  EXPECT_EQ(c.unknown, 1);
  EXPECT_EQ(c.free, 30);
  EXPECT_TRUE(grid.occupied_at(small().center(Index3(1, 1, 0))));
  EXPECT_FALSE(grid.occupied_at(Vec3(100, 0, 0)));
}

TEST(VoxelGrid, EqualityIgnoresKnownPlaneRepresentation) {
  VoxelGrid a(small(), VoxelState::kFree), b(small(), VoxelState::kUnknown);
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) b.set_state(Index3(x, y, z), VoxelState::kFree);
  EXPECT_EQ(a, b);
  b.set_state(Index3(0, 0, 0), VoxelState::kUnknown);
  EXPECT_FALSE(a == b);
}

}  // namespace
}  // namespace sarbench::maps
