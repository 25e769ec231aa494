#pragma once
// Private helpers shared by the loaders and writers.

#include <string>

#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps::internal {

/// The smallest grid whose voxel boundaries are whole multiples of `res` and which covers [lo, hi]; an
/// InputError at `where` when it would exceed GridGeometry::kMaxSize voxels along an axis.
GridGeometry aligned_geometry(const std::string& where, const Vec3& lo, const Vec3& hi, double res);

/// Checks the structure and data size of a PLY file completely (InputError otherwise), so that Open3D's
/// reader only sees consistent files.
void check_ply(const std::string& path);

void save_octomap_bt(const VoxelGrid& grid, const std::string& path);
void save_pcd(const VoxelGrid& grid, const std::string& path);
void save_movingai(const VoxelGrid& grid, const std::string& path);

}  // namespace sarbench::maps::internal
