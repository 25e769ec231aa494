#pragma once
// The true world's distance to the nearest occupied voxel centre: the collision and clearance metrics of a
// mission, and the sensor's ray tracer, read it.

#include <cstdint>
#include <vector>

#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::sim {

/// Flat arrays: exact (float) for the clearance metrics, and one byte per voxel in eighths of a voxel,
/// rounded down, for the ray tracer, which reads it about a million times per simulated second (a shorter
/// distance is always safe for sphere tracing, and the byte array of a forest world stays in cache).
class Clearance {
 public:
  explicit Clearance(const maps::VoxelGrid& truth);

  const maps::GridGeometry& geometry() const { return g_; }
  double at(const maps::Index3& i) const { return d_[index(i)]; }
  /// A lower bound of at(i), at most an eighth of a voxel below it; 0 exactly for occupied voxels.
  double lower_bound(const maps::Index3& i) const { return q_[index(i)] * unit_; }
  /// The distance at p's voxel; 0 outside the grid.
  double at_point(const maps::Vec3& p) const {
    const maps::Index3 i = g_.index_of(p);
    return g_.in_bounds(i) ? at(i) : 0.0;
  }

 private:
  std::size_t index(const maps::Index3& i) const {
    return (static_cast<std::size_t>(i.z()) * g_.size.y() + i.y()) * g_.size.x() + i.x();
  }
  maps::GridGeometry g_;
  double unit_ = 1.0;
  std::vector<float> d_;
  std::vector<std::uint8_t> q_;
};

}  // namespace sarbench::sim
