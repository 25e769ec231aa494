#pragma once
// The world model: a bounded occupancy grid with a state per voxel (free, occupied, unknown), stored as
// two bit planes (occupied, known). A grid whose every voxel is known stores no known plane at all, so a
// MovingAI map of 2.5e8 voxels takes 31 MB.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "sarbench/maps/bit_grid.hpp"
#include "sarbench/maps/geometry.hpp"

namespace sarbench::maps {

enum class VoxelState : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };
const char* to_string(VoxelState s);

struct VoxelCounts {
  std::int64_t free = 0;
  std::int64_t occupied = 0;
  std::int64_t unknown = 0;
};

class VoxelGrid {
 public:
  VoxelGrid() = default;
  /// All voxels start as `fill`.
  explicit VoxelGrid(const GridGeometry& geometry, VoxelState fill = VoxelState::kFree);

  const GridGeometry& geometry() const { return geometry_; }

  /// State of an in-bounds voxel. Out-of-bounds voxels are outside the world: callers decide
  /// (planners treat them as blocked).
  VoxelState state(const Index3& i) const {
    if (occupied_.get(i)) return VoxelState::kOccupied;
    if (all_known_ || known_.get(i)) return VoxelState::kFree;
    return VoxelState::kUnknown;
  }
  void set_state(const Index3& i, VoxelState s);
  bool occupied(const Index3& i) const { return occupied_.get(i); }
  /// True if p lies in an occupied voxel; false outside the bounds.
  bool occupied_at(const Vec3& p) const {
    const Index3 i = geometry_.index_of(p);
    return geometry_.in_bounds(i) && occupied_.get(i);
  }

  VoxelCounts counts() const;
  std::size_t memory_bytes() const { return occupied_.memory_bytes() + known_.memory_bytes(); }

  const BitGrid& occupied_bits() const { return occupied_; }
  BitGrid& occupied_bits() { return occupied_; }
  /// The known plane; empty when every voxel is known (see all_known()).
  const BitGrid& known_bits() const { return known_; }
  bool all_known() const { return all_known_; }
  /// Marks every voxel known (unknown voxels become free) and drops the known plane.
  void mark_all_known();
  /// Marks voxel i known without changing its occupancy.
  void set_known(const Index3& i);
  /// Marks bits [x0, x1) of row (y, z) known.
  void set_known_run(int x0, int x1, int y, int z);

  bool operator==(const VoxelGrid& o) const;

 private:
  void materialize_known();

  GridGeometry geometry_;
  BitGrid occupied_;
  BitGrid known_;
  bool all_known_ = true;
};

/// Bytes the two planes of a grid of this geometry need at most (for memory budgets); saturates at SIZE_MAX.
std::size_t grid_memory_bytes(const GridGeometry& g);
/// Bytes of one bit plane of g (rows padded to 64-bit words); SIZE_MAX when that overflows.
std::size_t bit_plane_bytes(const GridGeometry& g);

}  // namespace sarbench::maps
