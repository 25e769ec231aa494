#pragma once
// Pictures of a world for a person to look at: a horizontal slice or a top-down max projection, with axes in
// metres (world coordinates) and a colour key. PNG bytes are returned; OpenCV stays out of this header.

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

/// Where the map sits in the picture: voxel (x, y) covers the scale x scale pixels from column
/// map_left + x * scale and row map_top + (size_y - 1 - y) * scale (y up); the key's swatches are centred on
/// row key_row.
struct RenderLayout {
  int map_left = 0, map_top = 0, scale = 1, width = 0, height = 0, key_row = 0;
};

std::vector<unsigned char> render_png(const VoxelGrid& grid, const RenderOptions& options,
                                      RenderLayout* layout = nullptr);

}  // namespace sarbench::maps
