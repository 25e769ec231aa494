#pragma once
// Pictures of a world for a person to look at: a horizontal slice or a top-down max projection, with a
// scale bar. PNG bytes are returned; OpenCV stays out of this header.

#include <optional>
#include <string>
#include <vector>

#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps {

struct RenderOptions {
  std::optional<double> z_m;  ///< slice height in metres; unset = top-down max projection
  int min_width_px = 800;  ///< voxels are scaled up by a whole factor until the image is at least this wide
  const CollisionMap* inflated = nullptr;  ///< when set, inflated-only voxels are drawn in a light tone
};

std::vector<unsigned char> render_png(const VoxelGrid& grid, const RenderOptions& options);

}  // namespace sarbench::maps
