// The vehicle's map: the virtual ceiling, the update models, what counts as known and when it is stale.
#include "sarbench/sim/vehicle_map.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/error.hpp"

namespace sarbench::sim {
namespace {

using maps::Index3;
using maps::VoxelState;

maps::GridGeometry box() {
  maps::GridGeometry g;
  g.resolution = 0.1;
  g.size = Index3(20, 10, 30);
  return g;
}

TEST(VehicleMap, StartsUnknownBelowTheCeilingAndOccupiedAbove) {
  VehicleMap m(box(), 2.5);
  EXPECT_EQ(m.grid().state(Index3(3, 3, 24)), VoxelState::kUnknown);
  EXPECT_EQ(m.grid().state(Index3(3, 3, 25)), VoxelState::kOccupied);
  EXPECT_EQ(m.known(), 0);
  m.mark(Index3(3, 3, 26), false);  // above the ceiling: stays occupied
  EXPECT_EQ(m.grid().state(Index3(3, 3, 26)), VoxelState::kOccupied);
  EXPECT_EQ(m.known(), 0);
}

TEST(VehicleMap, FirstHitMarksAtOnceAndTracksStaleness) {
  VehicleMap m(box(), 2.5);
  m.clean();
  m.mark(Index3(1, 2, 3), true);
  EXPECT_EQ(m.grid().state(Index3(1, 2, 3)), VoxelState::kOccupied);
  EXPECT_TRUE(m.dirty());
  m.clean();
  m.mark(Index3(1, 2, 3), true);  // no change: not stale
  EXPECT_FALSE(m.dirty());
  m.mark_free(Index3(1, 2, 3));  // a ray through it frees it
  EXPECT_TRUE(m.seen_free(Index3(1, 2, 3)));
  EXPECT_EQ(m.known(), 1);
}

// EGO's log-odds: a voxel is updated once per frame however many rays cross it; three hits in three
// frames pass the 0.80 threshold, two do not.
TEST(VehicleMap, LogOddsUpdateOncePerFrame) {
  VehicleMap m(box(), 2.5, MapUpdate::kEgo);
  const Index3 i(4, 4, 4);
  for (int k = 0; k < 5; ++k) m.mark(i, true);  // one frame
  EXPECT_EQ(m.grid().state(i), VoxelState::kFree);
  m.begin_frame();
  m.mark(i, true);
  EXPECT_EQ(m.grid().state(i), VoxelState::kFree);
  m.begin_frame();
  m.mark(i, true);
  EXPECT_EQ(m.grid().state(i), VoxelState::kOccupied);
  EXPECT_THROW(kMapUpdates.parse("bayes", "map_update"), UsageError);
}

}  // namespace
}  // namespace sarbench::sim
