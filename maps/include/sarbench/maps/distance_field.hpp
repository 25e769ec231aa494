#pragma once
// Exact Euclidean distance to the nearest occupied voxel over a region of a grid (Felzenszwalb &
// Huttenlocher 2012, "Distance transforms of sampled functions"), for evaluation and clearance metrics.
// EGO itself needs no distance field.

#include <vector>

#include "sarbench/maps/bit_grid.hpp"
#include "sarbench/maps/geometry.hpp"

namespace sarbench::maps {

class DistanceField {
 public:
  /// Distances for the voxels in [lo, hi] (inclusive indices, clamped to the grid) of the occupancy plane
  /// `occupied` on geometry `g`. Occupied voxels up to `max_distance_m` outside the region are included, so
  /// every distance below max_distance_m is exact; larger ones are reported as max_distance_m.
  /// Distances are between voxel centres, in metres (0 at an occupied voxel).
  DistanceField(const GridGeometry& g, const BitGrid& occupied, const Index3& lo, const Index3& hi,
                double max_distance_m);

  /// Distance at voxel i (must be in the region).
  double at(const Index3& i) const;
  bool in_region(const Index3& i) const;
  double max_distance() const { return max_distance_m_; }

 private:
  GridGeometry g_;
  Index3 lo_, hi_;    // computed box (region plus margin), inclusive
  Index3 rlo_, rhi_;  // requested region, inclusive
  double max_distance_m_;
  std::vector<float> sq_;  // squared distance in voxels
};

/// Distance between the centre of voxel v and the nearest occupied voxel centre in metres if it is below
/// bound_m, else bound_m: the value DistanceField::at gives (the root of the integer squared distance in
/// voxels times the resolution), without a field. Searches cubic shells of growing radius and stops when
/// no farther shell can hold a nearer voxel, so a small bound costs a few hundred voxel reads.
double nearest_occupied_distance(const GridGeometry& g, const BitGrid& occupied, const Index3& v,
                                 double bound_m);

/// Distance from p to the nearest occupied voxel centre by brute force over a cube of half-width
/// max_distance_m (reference implementation for tests and single queries).
double nearest_occupied_distance_brute(const GridGeometry& g, const BitGrid& occupied, const Vec3& p,
                                       double max_distance_m);

}  // namespace sarbench::maps
