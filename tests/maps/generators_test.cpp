#include "sarbench/maps/generators.hpp"

#include <gtest/gtest.h>

#include <deque>

#include "sarbench/core/error.hpp"

namespace sarbench::maps {
namespace {

ForestOptions small_forest(std::uint64_t seed) {
  ForestOptions o;
  o.seed = seed;
  o.size_x_m = 12;
  o.size_y_m = 10;
  o.pillars = 20;
  o.hoops = 10;
  o.start_x_m = -5;
  o.goal_x_m = 5;
  return o;
}

TEST(Generators, SameSeedSameWorldDifferentSeedDifferentWorld) {
  EXPECT_EQ(generate_forest(small_forest(3)), generate_forest(small_forest(3)));
  EXPECT_FALSE(generate_forest(small_forest(3)) == generate_forest(small_forest(4)));
  PerlinOptions p;
  p.size_x_m = p.size_y_m = 8;
  EXPECT_EQ(generate_perlin(p), generate_perlin(p));
  MazeOptions m;
  EXPECT_EQ(generate_maze(m), generate_maze(m));
}

TEST(Generators, ForestGeometryAndClearZone) {
  const ForestOptions o = small_forest(9);
  const VoxelGrid g = generate_forest(o);
  EXPECT_EQ(g.geometry().size, Index3(120, 100, 30));
  EXPECT_NEAR(g.geometry().origin.x(), -6.0, 1e-12);
  EXPECT_GT(g.counts().occupied, 0);
  // Nothing within the clear radius minus the largest pillar half-width (and hoop radius) of the start.
  for (int z = 0; z < 30; ++z)
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 120; ++x) {
        const Vec3 c = g.geometry().center(Index3(x, y, z));
        if (std::hypot(c.x() - o.start_x_m, c.y() - o.start_y_m) < 0.7 && g.occupied(Index3(x, y, z)))
          FAIL() << "obstacle in the clear zone at " << c.transpose();
      }
}

// FNV-1a over the linear indices of the occupied voxels, in index order.
std::uint64_t occupied_hash(const VoxelGrid& g) {
  std::uint64_t h = 1469598103934665603ULL;
  const std::int64_t n = g.geometry().num_voxels();
  for (std::int64_t i = 0; i < n; ++i)
    if (g.occupied(g.geometry().unlinear(i))) {
      for (int b = 0; b < 8; ++b)
        h = (h ^ ((static_cast<std::uint64_t>(i) >> (8 * b)) & 0xff)) * 1099511628211ULL;
    }
  return h;
}

// The pillar spacing test uses a spatial hash since 2026-12-22; these worlds are the ones the scan over
// every accepted centre made (checked byte for byte on 13 specs up to 12800 pillars with `world convert`):
// the defaults, a saturated forest (most attempts rejected), spacing 0 and a spacing below a voxel.
TEST(Generators, ForestSpacingTestKeepsTheWorldsOfTheFullScan) {
  const struct {
    const char* spec;
    std::uint64_t hash;
  } cases[] = {
      {"forest:seed=1", 18345145686780443391ULL},
      {"forest:seed=11,pillars=5000,size_x=20,size_y=20,hoops=0", 5728593640783498985ULL},
      {"forest:seed=5,min_pillar_distance=0,size_x=20,size_y=20", 14162612340596100177ULL},
      {"forest:seed=9,min_pillar_distance=0.05,pillars=500,size_x=20,size_y=20", 1908497569590345662ULL}};
  for (const auto& c : cases) EXPECT_EQ(occupied_hash(generate_from_spec(c.spec)), c.hash) << c.spec;
}

TEST(Generators, ForestDefaultsMatchTheReferenceWorld) {
  const VoxelGrid g = generate_forest(ForestOptions{});
  EXPECT_EQ(g.geometry().size, Index3(400, 400, 30));
  EXPECT_DOUBLE_EQ(g.geometry().resolution, 0.1);
}

TEST(Generators, PerlinFillFraction) {
  PerlinOptions p;
  p.size_x_m = p.size_y_m = 10;
  const VoxelGrid g = generate_perlin(p);
  const double frac = double(g.counts().occupied) / double(g.geometry().num_voxels());
  EXPECT_NEAR(frac, 0.12, 1e-3);
}

TEST(Generators, MazeIsConnected) {
  MazeOptions m;
  m.cells_x = 5;
  m.cells_y = 4;
  m.cells_z = 2;
  const VoxelGrid g = generate_maze(m);
  const GridGeometry& geo = g.geometry();
  // Flood fill the free space from the first cell centre: every free voxel is reached (a perfect maze).
  std::vector<char> seen(static_cast<std::size_t>(geo.num_voxels()), 0);
  const Index3 start = geo.index_of(Vec3(0.7, 0.7, 0.7));
  ASSERT_FALSE(g.occupied(start));
  std::deque<Index3> q{start};
  seen[geo.linear(start)] = 1;
  std::int64_t reached = 1;
  const Index3 d6[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!q.empty()) {
    const Index3 c = q.front();
    q.pop_front();
    for (const Index3& d : d6) {
      const Index3 n = c + d;
      if (!geo.in_bounds(n) || g.occupied(n) || seen[geo.linear(n)]) continue;
      seen[geo.linear(n)] = 1;
      ++reached;
      q.push_back(n);
    }
  }
  EXPECT_EQ(reached, g.counts().free);
}

TEST(Generators, SpecParsingAndErrors) {
  ParamList params;
  const VoxelGrid g = generate_from_spec("forest:seed=5,pillars=3,hoops=0,size_x=6,size_y=6", &params);
  EXPECT_EQ(g.geometry().size, Index3(60, 60, 30));
  EXPECT_EQ(params.front().second, "forest");
  EXPECT_THROW(generate_from_spec("forest:bogus=1"), UsageError);
  EXPECT_THROW(generate_from_spec("forest:pillars=abc"), UsageError);
  EXPECT_THROW(generate_from_spec("forest:seed=-1"), UsageError);
  // Sizes whose voxel count does not fit an axis were cast to int (undefined behaviour).
  EXPECT_THROW(generate_from_spec("forest:size_x=1e300"), UsageError);
  EXPECT_THROW(generate_from_spec("perlin:size_y=1e12"), UsageError);
  EXPECT_THROW(generate_from_spec("forest:resolution=1e-300"), UsageError);
  EXPECT_TRUE(is_generator_spec("maze"));
  EXPECT_FALSE(is_generator_spec("maze.bt"));
}

}  // namespace
}  // namespace sarbench::maps
