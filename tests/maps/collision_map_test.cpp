#include "sarbench/maps/collision_map.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/rng.hpp"

namespace sarbench::maps {
namespace {

VoxelGrid random_grid(std::uint64_t seed, const Index3& size, double p) {
  GridGeometry g;
  g.resolution = 0.1;
  g.size = size;
  VoxelGrid grid(g, VoxelState::kFree);
  Rng rng(seed);
  for (int z = 0; z < size.z(); ++z)
    for (int y = 0; y < size.y(); ++y)
      for (int x = 0; x < size.x(); ++x)
        if (rng.uniform() < p) grid.set_state(Index3(x, y, z), VoxelState::kOccupied);
  return grid;
}

bool brute_inflated(const VoxelGrid& grid, const Index3& i, int k, bool sphere) {
  const Index3 s = grid.geometry().size;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx) {
        if (sphere && dx * dx + dy * dy + dz * dz > k * k) continue;
        const Index3 q = i + Index3(dx, dy, dz);
        if ((q.array() >= 0).all() && (q.array() < s.array()).all() && grid.occupied(q)) return true;
      }
  return false;
}

TEST(CollisionMap, EffectiveInflationRoundsUpToWholeVoxels) {
  EXPECT_EQ(inflation_voxels_for(0.099, 0.1), 1);  // EGO's default
  EXPECT_EQ(inflation_voxels_for(0.1, 0.1), 1);
  EXPECT_EQ(inflation_voxels_for(0.1000001, 0.1), 2);
  EXPECT_EQ(inflation_voxels_for(0.0, 0.1), 0);
  EXPECT_EQ(inflation_voxels_for(0.25, 0.1), 3);
}

class InflationVsBrute : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(InflationVsBrute, Matches) {
  const auto [k, sphere] = GetParam();
  const VoxelGrid grid = random_grid(11 + k, Index3(70, 9, 8), 0.01);
  InflationOptions o;
  o.radius_m = k * 0.1 - 0.001;
  o.kernel = sphere ? InflationKernel::kSphere : InflationKernel::kCube;
  const CollisionMap map(grid, o, UnknownPolicy::kFree);
  EXPECT_EQ(map.inflation_voxels(), k);
  EXPECT_NEAR(map.effective_inflation_m(), k * 0.1, 1e-12);
  const Index3 s = grid.geometry().size;
  for (int z = 0; z < s.z(); ++z)
    for (int y = 0; y < s.y(); ++y)
      for (int x = 0; x < s.x(); ++x)
        ASSERT_EQ(map.blocked(Index3(x, y, z)), brute_inflated(grid, Index3(x, y, z), k, sphere))
            << x << "," << y << "," << z;
}

INSTANTIATE_TEST_SUITE_P(Kernels, InflationVsBrute,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3), ::testing::Bool()));

TEST(CollisionMap, UnknownPolicyAndBounds) {
  GridGeometry g;
  g.size = Index3(4, 4, 4);
  VoxelGrid grid(g, VoxelState::kFree);
  grid.set_state(Index3(1, 1, 1), VoxelState::kUnknown);
  const CollisionMap free_map(grid, {}, UnknownPolicy::kFree);
  const CollisionMap occ_map(grid, {}, UnknownPolicy::kOccupied);
  EXPECT_FALSE(free_map.blocked(Index3(1, 1, 1)));
  EXPECT_TRUE(occ_map.blocked(Index3(1, 1, 1)));
  EXPECT_EQ(occ_map.blocked_count(), 1);
  EXPECT_TRUE(free_map.blocked(Index3(-1, 0, 0)));
  EXPECT_TRUE(free_map.blocked(Index3(0, 4, 0)));
}

// The 3 x 3 x 3 mask, inside the grid (the word-level read) and on and past its faces (cell by cell).
TEST(CollisionMap, BlockedAroundMatchesTheCells) {
  const VoxelGrid grid = random_grid(4, Index3(70, 5, 4), 0.3);  // rows longer than one 64-bit word
  const CollisionMap map(grid, {}, UnknownPolicy::kFree);
  int inside = 0;
  for (int z = -1; z <= 4; ++z)
    for (int y = -1; y <= 5; ++y)
      for (int x = -1; x <= 70; ++x) {
        std::uint32_t expect = 0;
        for (int dz = -1, bit = 0; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx, ++bit)
              if (map.blocked(x + dx, y + dy, z + dz)) expect |= 1U << bit;
        ASSERT_EQ(map.blocked_around(x, y, z), expect) << x << "," << y << "," << z;
        inside += x >= 1 && y >= 1 && z >= 1 && x < 69 && y < 4 && z < 3;
      }
  EXPECT_GT(inside, 200);
}

}  // namespace
}  // namespace sarbench::maps
