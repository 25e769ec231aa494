#include "sarbench/maps/raycast.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sarbench/core/rng.hpp"

namespace sarbench::maps {
namespace {

GridGeometry geom() {
  GridGeometry g;
  g.origin = Vec3(-1, -2, 0.5);
  g.resolution = 0.25;
  g.size = Index3(20, 20, 20);
  return g;
}

std::vector<Index3> traverse(const GridGeometry& g, const Vec3& a, const Vec3& b) {
  std::vector<Index3> out;
  traverse_segment(g, a, b, [&](const Index3& i) {
    out.push_back(i);
    return true;
  });
  return out;
}

auto key = [](const Index3& i) { return std::make_tuple(i.x(), i.y(), i.z()); };

TEST(Raycast, CoversEverySampledVoxelAndIsConnected) {
  const GridGeometry g = geom();
  Rng rng(42);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 a = g.origin + Vec3(rng.uniform(), rng.uniform(), rng.uniform()).cwiseProduct(g.extent());
    const Vec3 b = g.origin + Vec3(rng.uniform(), rng.uniform(), rng.uniform()).cwiseProduct(g.extent());
    const auto cells = traverse(g, a, b);
    std::set<std::tuple<int, int, int>> visited;
    for (const auto& c : cells) visited.insert(key(c));
    // Brute force: dense sampling along the segment.
    const int n = 4000;
    for (int s = 0; s <= n; ++s) {
      const Vec3 p = a + (b - a) * (double(s) / n);
      ASSERT_TRUE(visited.count(key(g.index_of(p)))) << "trial " << trial << " sample " << s;
    }
    // Face-connected steps only (no diagonal jumps that could skip a wall) and ends where it should.
    for (std::size_t k = 1; k < cells.size(); ++k) ASSERT_LE((cells[k] - cells[k - 1]).cwiseAbs().sum(), 3);
    EXPECT_EQ(cells.front(), g.index_of(a));
    EXPECT_EQ(cells.back(), g.index_of(b));
  }
}

TEST(Raycast, ExactCornerCrossingVisitsTheTouchedNeighbours) {
  GridGeometry g;
  g.resolution = 1.0;
  g.size = Index3(4, 4, 1);
  // The diagonal through the corner (1, 1) touches voxels (1, 0) and (0, 1) as well.
  const auto cells = traverse(g, Vec3(0.5, 0.5, 0.5), Vec3(1.5, 1.5, 0.5));
  std::set<std::tuple<int, int, int>> v;
  for (const auto& c : cells) v.insert(key(c));
  EXPECT_TRUE(v.count({1, 0, 0}));
  EXPECT_TRUE(v.count({0, 1, 0}));
  EXPECT_TRUE(v.count({1, 1, 0}));
}

TEST(Raycast, NoTunnellingThroughOneVoxelWalls) {
  GridGeometry g;
  g.resolution = 0.1;
  g.size = Index3(30, 30, 30);
  VoxelGrid grid(g, VoxelState::kFree);
  for (int z = 0; z < 30; ++z)
    for (int y = 0; y < 30; ++y) grid.set_state(Index3(15, y, z), VoxelState::kOccupied);
  const CollisionMap map(grid, {}, UnknownPolicy::kFree);
  Rng rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec3 a(rng.uniform(0.0, 1.49), rng.uniform(0.0, 3.0), rng.uniform(0.0, 3.0));
    const Vec3 b(rng.uniform(1.61, 3.0), rng.uniform(0.0, 3.0), rng.uniform(0.0, 3.0));
    ASSERT_FALSE(segment_free(map, a, b));
  }
  EXPECT_TRUE(segment_free(map, Vec3(0.05, 0.05, 0.05), Vec3(1.45, 2.95, 2.95)));
  EXPECT_EQ(first_blocked(map, Vec3(0.05, 1.0, 1.0), Vec3(2.5, 1.0, 1.0))->x(), 15);
}

// segment_free's shortcuts (same voxel; neighbouring voxels with a free 3 x 3 x 3 around the end) against
// the plain traversal, on short chords of a cluttered map, many of them with ends on or within rounding of
// a voxel boundary (where the traversal may step one voxel past the end).
TEST(Raycast, SegmentFreeAgreesWithTheTraversalOnShortChords) {
  GridGeometry g;
  g.resolution = 0.1;
  g.size = Index3(24, 24, 24);
  VoxelGrid grid(g, VoxelState::kFree);
  Rng rng(11);
  for (int k = 0; k < 500; ++k)
    grid.set_state(Index3(static_cast<int>(rng.uniform(0, 24)), static_cast<int>(rng.uniform(0, 24)),
                          static_cast<int>(rng.uniform(0, 24))),
                   VoxelState::kOccupied);
  const CollisionMap map(grid, {}, UnknownPolicy::kFree);
  auto snap = [&](double v) {  // a coordinate on, or within rounding of, a voxel boundary, or left as is
    const double u = rng.uniform();
    const double on = std::round(v / g.resolution) * g.resolution;
    return u < 0.2 ? on : u < 0.3 ? std::nextafter(on, -1.0) : u < 0.4 ? on + 1e-12 : v;
  };
  int neighbours = 0, free_neighbours = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    Vec3 a = Vec3(rng.uniform(-0.05, 2.45), rng.uniform(-0.05, 2.45), rng.uniform(-0.05, 2.45));
    Vec3 b = a + Vec3(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15));
    for (int i = 0; i < 3; ++i) {
      a[i] = snap(a[i]);
      b[i] = snap(b[i]);
    }
    const bool expected = traverse_segment(g, a, b, [&](const Index3& i) { return !map.blocked(i); });
    ASSERT_EQ(segment_free(map, a, b), expected) << "trial " << trial;
    if ((g.index_of(b) - g.index_of(a)).cwiseAbs().maxCoeff() == 1) {
      ++neighbours;
      free_neighbours += expected;
    }
  }
  EXPECT_GT(neighbours, 50000);  // the shortcut's case is well covered, both ways
  EXPECT_GT(free_neighbours, 10000);
  EXPECT_GT(neighbours - free_neighbours, 10000);
}

}  // namespace
}  // namespace sarbench::maps
