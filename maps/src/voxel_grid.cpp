#include "sarbench/maps/voxel_grid.hpp"

#include <limits>

namespace sarbench::maps {

const char* to_string(VoxelState s) {
  switch (s) {
    case VoxelState::kFree:
      return "free";
    case VoxelState::kOccupied:
      return "occupied";
    case VoxelState::kUnknown:
      return "unknown";
  }
  return "?";
}

VoxelGrid::VoxelGrid(const GridGeometry& geometry, VoxelState fill)
    : geometry_(geometry), occupied_(geometry.size, fill == VoxelState::kOccupied) {
  if (fill == VoxelState::kUnknown) {
    all_known_ = false;
    known_ = BitGrid(geometry.size, false);
  }
}

void VoxelGrid::materialize_known() {
  if (!all_known_) return;
  known_ = BitGrid(geometry_.size, true);
  all_known_ = false;
}

void VoxelGrid::set_state(const Index3& i, VoxelState s) {
  switch (s) {
    case VoxelState::kOccupied:
      occupied_.set(i, true);
      if (!all_known_) known_.set(i, true);
      break;
    case VoxelState::kFree:
      occupied_.set(i, false);
      if (!all_known_) known_.set(i, true);
      break;
    case VoxelState::kUnknown:
      materialize_known();
      occupied_.set(i, false);
      known_.set(i, false);
      break;
  }
}

void VoxelGrid::set_known(const Index3& i) {
  if (!all_known_) known_.set(i, true);
}

void VoxelGrid::set_known_run(int x0, int x1, int y, int z) {
  if (!all_known_) known_.set_run(x0, x1, y, z);
}

void VoxelGrid::mark_all_known() {
  all_known_ = true;
  known_ = BitGrid();
}

VoxelCounts VoxelGrid::counts() const {
  VoxelCounts c;
  const std::int64_t total = geometry_.num_voxels();
  c.occupied = occupied_.count();
  const std::int64_t known = all_known_ ? total : known_.count();
  c.unknown = total - known;
  c.free = known - c.occupied;
  return c;
}

bool VoxelGrid::operator==(const VoxelGrid& o) const {
  if (!(geometry_ == o.geometry_) || !(occupied_ == o.occupied_)) return false;
  if (all_known_ == o.all_known_) return all_known_ || known_ == o.known_;
  const BitGrid& k = all_known_ ? o.known_ : known_;
  return k.count() == geometry_.num_voxels();
}

std::size_t bit_plane_bytes(const GridGeometry& g) {
  if (g.size.minCoeff() <= 0) return 0;
  // Checked: sizes near 2^31 per axis wrap 64-bit arithmetic (and would pass any budget).
  const std::size_t row_bytes = 8 * ((static_cast<std::size_t>(g.size.x()) + 63) / 64);
  std::size_t plane = 0, bytes = 0;
  if (__builtin_mul_overflow(row_bytes, static_cast<std::size_t>(g.size.y()), &plane) ||
      __builtin_mul_overflow(plane, static_cast<std::size_t>(g.size.z()), &bytes))
    return std::numeric_limits<std::size_t>::max();
  return bytes;
}

std::size_t grid_memory_bytes(const GridGeometry& g) {
  const std::size_t plane = bit_plane_bytes(g);
  return plane > std::numeric_limits<std::size_t>::max() / 2 ? std::numeric_limits<std::size_t>::max()
                                                             : 2 * plane;
}

}  // namespace sarbench::maps
