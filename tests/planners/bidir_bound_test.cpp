// The bidirectional lower bound against an independent oracle (the must-expand pairs built explicitly from
// plain Dijkstra distances, and their minimum vertex cover as a maximum matching, by Koenig's theorem), and
// as a lower bound on every optimal bidirectional search's expansions.
#include "sarbench/planners/bidir_bound.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "sarbench/planners/registry.hpp"
#include "tests/planners/grid_oracle.hpp"

namespace sarbench::planners {
namespace {

using testing::brute_distances;
using testing::random_world;

// Octile distance in voxels times the resolution (the searches' heuristic, written again).
double octile(const Index3& a, const Index3& b, double res) {
  Eigen::Vector3d d = (a - b).cast<double>().cwiseAbs();
  std::sort(d.data(), d.data() + 3);
  return (std::sqrt(3.0) * d[0] + std::sqrt(2.0) * (d[1] - d[0]) + (d[2] - d[1])) * res;
}

// Maximum bipartite matching (Kuhn's augmenting paths).
std::size_t max_matching(const std::vector<std::vector<std::size_t>>& adj, std::size_t right) {
  std::vector<std::ptrdiff_t> match(right, -1);
  std::size_t size = 0;
  for (std::size_t u = 0; u < adj.size(); ++u) {
    std::vector<char> seen(right, 0);
    const std::function<bool(std::size_t)> augment = [&](std::size_t x) {
      for (const std::size_t v : adj[x]) {
        if (seen[v]) continue;
        seen[v] = 1;
        if (match[v] < 0 || augment(static_cast<std::size_t>(match[v]))) {
          match[v] = static_cast<std::ptrdiff_t>(x);
          return true;
        }
      }
      return false;
    };
    size += augment(u);
  }
  return size;
}

TEST(BidirBound, EqualsTheMinimumVertexCoverOfTheMustExpandPairs) {
  int computed = 0;
  int ties = 0, dibbs_below = 0;  // queries where NBS's pairs with lb = C* take it past 2 VC
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const maps::VoxelGrid grid = random_world(seed, Index3(24 + seed % 4, 16, 5), 0.12 + 0.04 * (seed % 6));
    const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
    const maps::GridGeometry& g = map.geometry();
    Rng rng(seed * 31);
    Index3 s, t;
    do {
      s = g.unlinear(static_cast<std::int64_t>(rng.below(g.num_voxels())));
      t = g.unlinear(static_cast<std::int64_t>(rng.below(g.num_voxels())));
      s.x() = s.x() % 4;  // across the world: long enough for the two sides to meet in the middle
      t.x() = g.size.x() - 1 - t.x() % 4;
    } while (map.blocked(s) || map.blocked(t));
    const PlanningProblem prob{&map, g.center(s), g.center(t)};
    const BidirBound b = bidirectional_lower_bound(prob, {});
    const std::vector<double> ds = brute_distances(map, s, 26, false),
                              dt = brute_distances(map, t, 26, false);
    const double cstar = ds[static_cast<std::size_t>(g.linear(t))];
    if (std::isinf(cstar)) {
      EXPECT_EQ(b.status, BidirBoundStatus::kNoPath);
      continue;
    }
    ASSERT_EQ(b.status, BidirBoundStatus::kComputed) << b.message;
    EXPECT_NEAR(b.cost, cstar, 1e-9);
    const double tol = 1e-9 * std::max(1.0, cstar), eps = g.resolution;
    std::vector<std::size_t> fu, bv;  // candidate voxels (linear indices)
    for (std::int64_t i = 0; i < g.num_voxels(); ++i) {
      const Index3 v = g.unlinear(i);
      const auto k = static_cast<std::size_t>(i);
      if (ds[k] + octile(v, t, g.resolution) < cstar - tol) fu.push_back(k);
      if (dt[k] + octile(v, s, g.resolution) < cstar - tol) bv.push_back(k);
    }
    std::vector<std::vector<std::size_t>> adj(fu.size());
    for (std::size_t i = 0; i < fu.size(); ++i)
      for (std::size_t j = 0; j < bv.size(); ++j)
        if (ds[fu[i]] + dt[bv[j]] + eps < cstar - tol) adj[i].push_back(j);
    EXPECT_EQ(b.forward_candidates, static_cast<std::int64_t>(fu.size())) << "seed " << seed;
    EXPECT_EQ(b.backward_candidates, static_cast<std::int64_t>(bv.size())) << "seed " << seed;
    EXPECT_EQ(b.vertex_cover, static_cast<std::int64_t>(max_matching(adj, bv.size()))) << "seed " << seed;
    EXPECT_EQ(b.forward_in_cover + b.backward_in_cover, b.vertex_cover);
    // A lower bound on what the optimal searches expand: A* at least its forward candidates, the
    // bidirectional ones at least the cover.
    for (const std::string setting : {"astar", "bidir_astar", "mm", "mm.fraction=0.25", "nbs", "dibbs"}) {
      const std::string name = setting.substr(0, setting.find('.'));
      auto p = default_registry().create(name);
      if (setting != name) apply_setting(*p, setting);
      const PlanResult r = p->solve(prob, Termination());
      ASSERT_TRUE(r.solved());
      EXPECT_NEAR(r.cost, b.cost, 1e-9 * std::max(1.0, b.cost)) << setting << " seed " << seed;
      // DIBBS orders each side by 2g + h_to - h_from: it uses the heuristic toward its own start too, so it
      // is not a front-to-end search and the bound does not bind it (it goes below on some queries).
      if (name == "dibbs") {
        dibbs_below += r.counters.expansions < b.vertex_cover;
        continue;
      }
      EXPECT_GE(r.counters.expansions, name == "astar" ? b.forward_candidates : b.vertex_cover)
          << setting << " seed " << seed;
      // NBS expands both sides of at most one must-expand pair per cover vertex (Chen et al. 2017).
      if (name == "nbs") {
        const auto& nbs = dynamic_cast<const NbsPlanner&>(*p);
        EXPECT_LE(nbs.strict_expansions(), 2 * b.vertex_cover) << "seed " << seed;
        EXPECT_LE(nbs.strict_expansions(), r.counters.expansions);
        ties += r.counters.expansions > 2 * b.vertex_cover;
      }
    }
    ++computed;
  }
  EXPECT_GT(computed, 30);
  EXPECT_GT(ties, 0);
  EXPECT_GT(dibbs_below, 0);  // the strict count matters: ties at C* are frequent on these grids
}

TEST(BidirBound, StatusesForLargeAndInvalidQueries) {
  const maps::VoxelGrid grid = random_world(3, Index3(30, 30, 6), 0.05);
  const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  const maps::GridGeometry& g = map.geometry();
  Index3 s(0, 0, 0), t(29, 29, 5);
  while (map.blocked(s)) s.x()++;
  while (map.blocked(t)) t.x()--;
  BidirBoundOptions o;
  o.max_nodes = 50;
  const BidirBound small = bidirectional_lower_bound({&map, g.center(s), g.center(t)}, o);
  EXPECT_EQ(small.status, BidirBoundStatus::kTooLarge);
  EXPECT_NE(small.message.find("max_nodes"), std::string::npos);
  const BidirBound outside = bidirectional_lower_bound({&map, Vec3(-50, 0, 0), g.center(t)}, {});
  EXPECT_EQ(outside.status, BidirBoundStatus::kInvalid);
  EXPECT_FALSE(outside.message.empty());
}

}  // namespace
}  // namespace sarbench::planners
