#pragma once
// The geometry of a bounded voxel grid: origin (the metric min corner), resolution and size.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace sarbench::maps {

using Vec3 = Eigen::Vector3d;
using Index3 = Eigen::Vector3i;

struct GridGeometry {
  /// The most voxels along one axis: 16.7 M (167 km at 1 cm). Index arithmetic stays far inside int, and
  /// loaders refuse larger grids with an input error instead of overflowing.
  static constexpr int kMaxSize = 1 << 24;

  Vec3 origin = Vec3::Zero();    ///< metric position of the min corner of voxel (0, 0, 0), metres
  double resolution = 0.1;       ///< voxel edge length, metres
  Index3 size = Index3::Zero();  ///< voxels along x, y, z

  std::int64_t num_voxels() const { return std::int64_t{size.x()} * size.y() * size.z(); }
  Vec3 extent() const { return size.cast<double>() * resolution; }
  Vec3 max_corner() const { return origin + extent(); }

  bool in_bounds(const Index3& i) const {
    return i.x() >= 0 && i.y() >= 0 && i.z() >= 0 && i.x() < size.x() && i.y() < size.y() && i.z() < size.z();
  }
  bool contains(const Vec3& p) const { return in_bounds(index_of(p)); }

  /// Voxel containing p (floor); may be out of bounds.
  Index3 index_of(const Vec3& p) const {
    const Vec3 q = (p - origin) / resolution;
    return Index3(floor_int(q.x()), floor_int(q.y()), floor_int(q.z()));
  }
  /// floor(v) as an int (v within the int range): the truncation, one less for negative non-integers. The
  /// same value as static_cast<int>(std::floor(v)) without std::floor's double result (a call or a longer
  /// sequence without SSE4.1; every collision query goes through index_of).
  static int floor_int(double v) {
    const int i = static_cast<int>(v);
    return i - (v < static_cast<double>(i));
  }
  /// Metric centre of voxel i.
  Vec3 center(const Index3& i) const {
    return origin + (i.cast<double>() + Vec3::Constant(0.5)) * resolution;
  }

  /// x-fastest linear index of an in-bounds voxel.
  std::int64_t linear(const Index3& i) const {
    return (std::int64_t{i.z()} * size.y() + i.y()) * size.x() + i.x();
  }
  Index3 unlinear(std::int64_t l) const {
    const std::int64_t sx = size.x(), sy = size.y();
    return Index3(static_cast<int>(l % sx), static_cast<int>((l / sx) % sy), static_cast<int>(l / (sx * sy)));
  }

  bool operator==(const GridGeometry& o) const {
    return origin == o.origin && resolution == o.resolution && size == o.size;
  }
};

/// Calls visit(q, dx, dy, dz) for every voxel q = c + (dx, dy, dz) at Chebyshev distance exactly k from c
/// (whole rows where |dz| or |dy| is k, the two ends of the others), in increasing (z, y, x) order; bounds
/// are the caller's. Nearest-voxel searches walk these shells outwards and stop once no farther shell can
/// hold a nearer voxel.
template <class Visit>
void for_each_in_shell(const Index3& c, int k, Visit&& visit) {
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy) {
      const int step = k == 0 || std::abs(dz) == k || std::abs(dy) == k ? 1 : 2 * k;
      for (int dx = -k; dx <= k; dx += step) visit(Index3(c.x() + dx, c.y() + dy, c.z() + dz), dx, dy, dz);
    }
}

}  // namespace sarbench::maps
