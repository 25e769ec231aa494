#pragma once
// Exact voxel traversal of a segment (Amanatides & Woo 1987, "A fast voxel traversal algorithm"),
// extended so that a segment passing exactly through an edge or corner also visits the voxels that
// share it: no segment can slip through a one-voxel wall.

#include <functional>

#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps/geometry.hpp"

namespace sarbench::maps {

/// Calls `visit(index)` for every voxel the closed segment a-b touches, in order from a to b, including
/// voxels outside the bounds. Stops early when `visit` returns false. Returns false if stopped early.
bool traverse_segment(const GridGeometry& g, const Vec3& a, const Vec3& b,
                      const std::function<bool(const Index3&)>& visit);

/// True if no voxel the segment touches is blocked (out of bounds counts as blocked).
bool segment_free(const CollisionMap& map, const Vec3& a, const Vec3& b);

/// First blocked voxel along a-b, if any.
std::optional<Index3> first_blocked(const CollisionMap& map, const Vec3& a, const Vec3& b);

}  // namespace sarbench::maps
