#include "sarbench/maps/raycast.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace sarbench::maps {

bool traverse_segment(const GridGeometry& g, const Vec3& a, const Vec3& b,
                      const std::function<bool(const Index3&)>& visit) {
  const double res = g.resolution;
  const Vec3 pa = (a - g.origin) / res, pb = (b - g.origin) / res;  // in voxel units
  Index3 cur(static_cast<int>(std::floor(pa.x())), static_cast<int>(std::floor(pa.y())),
             static_cast<int>(std::floor(pa.z())));
  const Index3 end(static_cast<int>(std::floor(pb.x())), static_cast<int>(std::floor(pb.y())),
                   static_cast<int>(std::floor(pb.z())));
  const Vec3 d = pb - pa;
  std::array<int, 3> step{};
  std::array<double, 3> t_max{}, t_delta{};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0) {
      step[k] = 1;
      t_max[k] = (std::floor(pa[k]) + 1.0 - pa[k]) / d[k];
      t_delta[k] = 1.0 / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      t_max[k] = (pa[k] - std::floor(pa[k])) / -d[k];
      t_delta[k] = -1.0 / d[k];
    } else {
      step[k] = 0;
      t_max[k] = kInf;
      t_delta[k] = kInf;
    }
  }
  if (!visit(cur)) return false;
  const int max_steps = (end - cur).cwiseAbs().sum() + 4;
  constexpr double kTie = 1e-9;  // boundary crossings closer than this (in t) are simultaneous
  for (int n = 0; n < max_steps && cur != end; ++n) {
    const double t = std::min({t_max[0], t_max[1], t_max[2]});
    if (t > 1.0 + kTie) break;
    std::array<bool, 3> moving{};
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      moving[k] = t_max[k] <= t + kTie;
      count += moving[k];
    }
    if (count > 1) {
      // The segment passes through an edge or a corner: it touches every voxel around it. Visit the ones
      // reached by stepping any proper subset of the moving axes.
      for (int mask = 1; mask < 7; ++mask) {
        bool proper = true, any = false;
        Index3 q = cur;
        int bits = 0;
        for (int k = 0; k < 3; ++k) {
          if (mask & (1 << k)) {
            if (!moving[k]) proper = false;
            q[k] += step[k];
            any = true;
            ++bits;
          }
        }
        if (!proper || !any || bits == count) continue;
        if (!visit(q)) return false;
      }
    }
    for (int k = 0; k < 3; ++k)
      if (moving[k]) {
        cur[k] += step[k];
        t_max[k] += t_delta[k];
      }
    if (!visit(cur)) return false;
  }
  return true;
}

bool segment_free(const CollisionMap& map, const Vec3& a, const Vec3& b) {
  // Both ends in one voxel (as traverse_segment computes it): that voxel is the whole traversal. Most chords
  // of a finely sampled trajectory are such, and this skips the traversal's setup for them.
  const GridGeometry& g = map.geometry();
  // The same floor((p - origin) / resolution) as the traversal's.
  const Index3 ia = g.index_of(a), ib = g.index_of(b);
  if (ia == ib) return !map.blocked(ia);
  // Ends in neighbouring voxels (the other common chord): the traversal starts at ia and steps toward ib,
  // at most one voxel past it per axis (a crossing within its tie tolerance after b), so every voxel it
  // visits is in ib's 3 x 3 x 3 neighbourhood; if that is free, so is the segment.
  if ((ib - ia).cwiseAbs().maxCoeff() == 1 && map.blocked_around(ib.x(), ib.y(), ib.z()) == 0) return true;
  return traverse_segment(g, a, b, [&](const Index3& i) { return !map.blocked(i); });
}

std::optional<Index3> first_blocked(const CollisionMap& map, const Vec3& a, const Vec3& b) {
  std::optional<Index3> hit;
  traverse_segment(map.geometry(), a, b, [&](const Index3& i) {
    if (map.blocked(i)) {
      hit = i;
      return false;
    }
    return true;
  });
  return hit;
}

}  // namespace sarbench::maps
