#pragma once
// The planning view of a world: one bit per voxel, "blocked" = occupied after inflation, or unknown
// when the unknown policy says so. Everything outside the bounds is blocked.

#include <cstdint>
#include <optional>
#include <string>

#include "sarbench/maps/bit_grid.hpp"
#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::maps {

enum class UnknownPolicy { kFree, kOccupied };
const char* to_string(UnknownPolicy p);
std::optional<UnknownPolicy> unknown_policy_from_string(const std::string& s);

enum class InflationKernel { kCube, kSphere };
const char* to_string(InflationKernel k);
std::optional<InflationKernel> inflation_kernel_from_string(const std::string& s);

struct InflationOptions {
  /// Robot radius in metres. Rounded UP to whole voxels: k = ceil(radius_m / resolution - 1e-9);
  /// EGO's 0.099 m at 0.1 m gives one voxel (0.1 m). The effective value is reported.
  double radius_m = 0.0;
  /// kCube dilates by a (2k+1)^3 cube, as EGO does; kSphere by the voxels within k voxels (Euclidean).
  InflationKernel kernel = InflationKernel::kCube;
};

class CollisionMap {
 public:
  CollisionMap() = default;
  /// Builds the planning view of `grid`. Unknown voxels are treated per `unknown`; inflation applies to
  /// occupied voxels (and to unknown ones under kOccupied).
  CollisionMap(const VoxelGrid& grid, const InflationOptions& inflation, UnknownPolicy unknown);
  /// Bit planes of the grid's geometry that building a collision map holds at its peak: its own, and a
  /// scratch plane while it inflates or marks unknown voxels blocked.
  static int construction_planes(const InflationOptions& inflation, UnknownPolicy unknown) {
    return inflation.radius_m > 0.0 || unknown == UnknownPolicy::kOccupied ? 2 : 1;
  }

  const GridGeometry& geometry() const { return geometry_; }
  bool blocked(const Index3& i) const { return !geometry_.in_bounds(i) || bits_.get(i); }
  bool blocked(int x, int y, int z) const {
    return x < 0 || y < 0 || z < 0 || x >= geometry_.size.x() || y >= geometry_.size.y() ||
           z >= geometry_.size.z() || bits_.get(x, y, z);
  }
  bool blocked_at(const Vec3& p) const { return blocked(geometry_.index_of(p)); }
  /// The 27 cells around (x, y, z) as a mask, bit (dx + 1) + 3 (dy + 1) + 9 (dz + 1) set when that cell is
  /// blocked (BitGrid::get3x3x3's order; cells out of bounds are blocked).
  std::uint32_t blocked_around(int x, int y, int z) const {
    const Index3& s = geometry_.size;
    if (x >= 1 && y >= 1 && z >= 1 && x + 1 < s.x() && y + 1 < s.y() && z + 1 < s.z())
      return bits_.get3x3x3(x, y, z);
    std::uint32_t m = 0;
    for (int dz = -1, bit = 0; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx, ++bit)
          if (blocked(x + dx, y + dy, z + dz)) m |= 1U << bit;
    return m;
  }

  int inflation_voxels() const { return inflation_voxels_; }
  double effective_inflation_m() const { return inflation_voxels_ * geometry_.resolution; }
  const InflationOptions& inflation() const { return inflation_; }
  UnknownPolicy unknown_policy() const { return unknown_; }
  const BitGrid& bits() const { return bits_; }
  std::int64_t blocked_count() const { return bits_.count(); }
  std::size_t memory_bytes() const { return bits_.memory_bytes(); }

 private:
  GridGeometry geometry_;
  BitGrid bits_;
  InflationOptions inflation_;
  UnknownPolicy unknown_ = UnknownPolicy::kFree;
  int inflation_voxels_ = 0;
};

/// Whole voxels a radius rounds up to at a resolution.
int inflation_voxels_for(double radius_m, double resolution);

/// Dilates `bits` in place by k voxels with the given kernel.
void dilate(BitGrid& bits, int k, InflationKernel kernel);

}  // namespace sarbench::maps
