#pragma once
// The box world the simulator's tests fly and sense in.

#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::sim::test {

// A 20 x 10 x 3 m box at 0.1 m, free; optionally a wall across x = 10 m from y = 0 up to wall_to_y.
inline maps::VoxelGrid world(double wall_to_y = 0.0) {
  maps::GridGeometry g;
  g.resolution = 0.1;
  g.size = maps::Index3(200, 100, 30);
  maps::VoxelGrid w(g, maps::VoxelState::kFree);
  for (int x = 100; x < 103; ++x)
    for (int y = 0; y < static_cast<int>(wall_to_y / 0.1); ++y)
      for (int z = 0; z < 30; ++z) w.set_state(maps::Index3(x, y, z), maps::VoxelState::kOccupied);
  return w;
}

}  // namespace sarbench::sim::test
