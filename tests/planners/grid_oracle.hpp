#pragma once
// Oracles for the grid searches' tests, written independently of the engine: random worlds, the legality of
// a move, and a plain Dijkstra.

#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "sarbench/core/rng.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps/voxel_grid.hpp"

namespace sarbench::planners::testing {

using maps::Index3;
using maps::Vec3;

inline maps::VoxelGrid random_world(std::uint64_t seed, const Index3& size, double fill, double res = 0.5) {
  maps::GridGeometry g;
  g.origin = Vec3(-1.0, 2.0, 0.0);
  g.resolution = res;
  g.size = size;
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  Rng rng(seed);
  for (int z = 0; z < size.z(); ++z)
    for (int y = 0; y < size.y(); ++y)
      for (int x = 0; x < size.x(); ++x)
        if (rng.uniform() < fill) grid.set_state(Index3(x, y, z), maps::VoxelState::kOccupied);
  return grid;
}

// Is the move a -> b legal under the connectivity and corner rule? (written independently of the engine)
inline bool legal(const maps::CollisionMap& m, const Index3& a, const Index3& b, int conn, bool cc) {
  const Index3 d = b - a;
  if (d.cwiseAbs().maxCoeff() != 1) return false;
  const int nnz = (d.array() != 0).count();
  if ((conn == 6 && nnz > 1) || (conn == 18 && nnz > 2)) return false;
  if (m.blocked(b)) return false;
  if (cc) return true;
  for (int z = std::min(a.z(), b.z()); z <= std::max(a.z(), b.z()); ++z)
    for (int y = std::min(a.y(), b.y()); y <= std::max(a.y(), b.y()); ++y)
      for (int x = std::min(a.x(), b.x()); x <= std::max(a.x(), b.x()); ++x)
        if (m.blocked(Index3(x, y, z))) return false;
  return true;
}

// Distances from s to every voxel (infinity where unreachable), by a plain Dijkstra over legal().
inline std::vector<double> brute_distances(const maps::CollisionMap& m, const Index3& s, int conn, bool cc,
                                           const Index3* stop_at = nullptr) {
  const maps::GridGeometry& g = m.geometry();
  std::vector<double> dist(static_cast<std::size_t>(g.num_voxels()), std::numeric_limits<double>::infinity());
  using E = std::pair<double, std::int64_t>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> pq;
  dist[g.linear(s)] = 0;
  pq.push({0, g.linear(s)});
  while (!pq.empty()) {
    const auto [d, l] = pq.top();
    pq.pop();
    if (d > dist[l]) continue;
    const Index3 a = g.unlinear(l);
    if (stop_at && a == *stop_at) return dist;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Index3 b = a + Index3(dx, dy, dz);
          if (b == a || !g.in_bounds(b) || !legal(m, a, b, conn, cc)) continue;
          const double nd = d + (b - a).cast<double>().norm() * g.resolution;
          if (nd < dist[g.linear(b)]) {
            dist[g.linear(b)] = nd;
            pq.push({nd, g.linear(b)});
          }
        }
  }
  return dist;
}

inline double brute_dijkstra(const maps::CollisionMap& m, const Index3& s, const Index3& t, int conn,
                             bool cc) {
  return brute_distances(m, s, conn, cc, &t)[static_cast<std::size_t>(m.geometry().linear(t))];
}

}  // namespace sarbench::planners::testing
