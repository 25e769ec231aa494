#pragma once
// Private helpers shared by the loaders and writers.

#include <string>

#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps::internal {

/// The smallest grid whose voxel boundaries are whole multiples of `res` and which covers [lo, hi].
GridGeometry aligned_geometry(const Vec3& lo, const Vec3& hi, double res);

void save_octomap_bt(const VoxelGrid& grid, const std::string& path);
void save_pcd(const VoxelGrid& grid, const std::string& path);
void save_movingai(const VoxelGrid& grid, const std::string& path);

}  // namespace sarbench::maps::internal
