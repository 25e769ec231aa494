// A*, Dijkstra and bidirectional A* against an independent brute-force Dijkstra on many small random
// worlds, plus statuses, snapping, termination and the MovingAI optimal costs.
#include "sarbench/planners/grid_search.hpp"

#include <gtest/gtest.h>

#include <queue>

#include "sarbench/core/rng.hpp"
#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/maps_io/io.hpp"
#include "sarbench/planners/registry.hpp"
#include "tests/planners/grid_oracle.hpp"
#include "tests/test_support.hpp"

namespace sarbench::planners {
namespace {

using testing::brute_dijkstra;
using testing::legal;
using testing::random_world;

void expect_valid_path(const maps::CollisionMap& m, const PlanResult& r, const Index3& s, const Index3& t,
                       int conn, bool cc) {
  ASSERT_FALSE(r.voxels.empty());
  EXPECT_EQ(r.voxels.front(), s);
  EXPECT_EQ(r.voxels.back(), t);
  double cost = 0;
  for (std::size_t i = 1; i < r.voxels.size(); ++i) {
    ASSERT_TRUE(legal(m, r.voxels[i - 1], r.voxels[i], conn, cc)) << "illegal step " << i;
    cost += (r.voxels[i] - r.voxels[i - 1]).cast<double>().norm() * m.geometry().resolution;
  }
  EXPECT_NEAR(cost, r.cost, 1e-9 * std::max(1.0, cost));
  EXPECT_NEAR(r.length_m, r.cost, 1e-9 * std::max(1.0, cost));
}

std::vector<std::unique_ptr<Planner>> optimal_planners(int conn, bool cc) {
  std::vector<std::unique_ptr<Planner>> out;
  const std::vector<std::pair<std::string, std::string>> configs = {
      {"astar", ""},
      {"dijkstra", ""},
      {"astar", "astar.tie_break=low_g"},
      {"bidir_astar", ""},
      {"bidir_astar", "bidir_astar.alternation=smaller_open"},
      {"bidir_astar", "bidir_astar.alternation=lower_f"},
      {"mm", ""},
      {"mm", "mm.fraction=0.25"},
      {"mm", "mm.tie_break=low_g"},
      {"nbs", ""},
      {"dibbs", ""}};
  for (const auto& [name, setting] : configs) {
    auto p = default_registry().create(name);
    p->params().set("connectivity", std::to_string(conn), "test");
    p->params().set("corner_cutting", cc ? "true" : "false", "test");
    if (!setting.empty()) apply_setting(*p, setting);
    out.push_back(std::move(p));
  }
  return out;
}

class RandomWorlds : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(RandomWorlds, AllOptimalPlannersMatchBruteForceDijkstra) {
  const auto [conn, cc] = GetParam();
  auto planners = optimal_planners(conn, cc);
  int solved = 0, unsolvable = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const maps::VoxelGrid grid =
        random_world(seed, Index3(9 + seed % 5, 8, 5 + seed % 3), 0.05 + 0.07 * (seed % 10));
    const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
    Rng rng(seed * 77);
    for (int q = 0; q < 4; ++q) {
      const maps::GridGeometry& g = map.geometry();
      Index3 s, t;
      do {
        s = g.unlinear(static_cast<std::int64_t>(rng.below(g.num_voxels())));
        t = g.unlinear(static_cast<std::int64_t>(rng.below(g.num_voxels())));
      } while (map.blocked(s) || map.blocked(t));
      const double ref = brute_dijkstra(map, s, t, conn, cc);
      PlanningProblem prob;
      prob.map = &map;
      prob.start = g.center(s);
      prob.goal = g.center(t);
      for (auto& p : planners) {
        SCOPED_TRACE(p->spec().name + " " + p->params().values()["tie_break"] + " seed " +
                     std::to_string(seed));
        const PlanResult r = p->solve(prob, Termination());
        if (std::isinf(ref)) {
          EXPECT_EQ(r.status, PlanStatus::kNoPath) << r.message;
          continue;
        }
        ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
        EXPECT_NEAR(r.cost, ref, 1e-9 * std::max(1.0, ref));
        expect_valid_path(map, r, s, t, conn, cc);
      }
      (std::isinf(ref) ? unsolvable : solved)++;
    }
  }
  EXPECT_GT(solved, 150);  // the worlds are not all trivially blocked
  if (!cc) {
    EXPECT_GT(unsolvable, 0);  // some instances are disconnected (corner cutting connects them all)
  }
}

INSTANTIATE_TEST_SUITE_P(Connectivity, RandomWorlds,
                         ::testing::Values(std::make_tuple(26, false), std::make_tuple(26, true),
                                           std::make_tuple(18, false), std::make_tuple(6, false)));

TEST(GridSearch, WeightedAStarIsBoundedSuboptimalAndSaysSo) {
  auto p = default_registry().create("astar");
  apply_setting(*p, "astar.weight=2");
  EXPECT_FALSE(p->optimal_with_current_params());
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const maps::VoxelGrid grid = random_world(seed, Index3(14, 12, 6), 0.2);
    const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
    const maps::GridGeometry& g = map.geometry();
    const Index3 s(0, 0, 0), t(13, 11, 5);
    if (map.blocked(s) || map.blocked(t)) continue;
    const double ref = brute_dijkstra(map, s, t, 26, false);
    PlanningProblem prob{&map, g.center(s), g.center(t)};
    const PlanResult r = p->solve(prob, Termination());
    if (std::isinf(ref)) continue;
    ASSERT_TRUE(r.solved());
    EXPECT_GE(r.cost, ref - 1e-9);
    EXPECT_LE(r.cost, 2 * ref + 1e-9);
  }
}

TEST(GridSearch, FirstMeetIsLabelledNotOptimal) {
  auto p = default_registry().create("bidir_astar");
  EXPECT_TRUE(p->optimal_with_current_params());
  apply_setting(*p, "bidir_astar.stop=first_meet");
  EXPECT_FALSE(p->optimal_with_current_params());
}

TEST(GridSearch, StatusesForInvalidEndpointsSnappingAndTermination) {
  maps::GridGeometry g;
  g.size = Index3(20, 20, 3);
  g.resolution = 1.0;
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  for (int y = 0; y < 20; ++y)
    for (int z = 0; z < 3; ++z) grid.set_state(Index3(10, y, z), maps::VoxelState::kOccupied);  // full wall
  grid.set_state(Index3(2, 2, 1), maps::VoxelState::kOccupied);
  const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  for (const std::string name : {"astar", "dijkstra", "bidir_astar", "kino_astar"}) {
    SCOPED_TRACE(name);
    auto p = default_registry().create(name);
    PlanningProblem prob{&map, Vec3(2.5, 2.5, 1.5), Vec3(5.5, 5.5, 1.5)};
    EXPECT_EQ(p->solve(prob, Termination()).status, PlanStatus::kStartInvalid);
    prob.start = Vec3(-3, 2, 1);
    EXPECT_EQ(p->solve(prob, Termination()).status, PlanStatus::kStartInvalid);
    prob.start = Vec3(1.5, 1.5, 1.5);
    prob.goal = Vec3(10.5, 5.5, 1.5);
    EXPECT_EQ(p->solve(prob, Termination()).status, PlanStatus::kGoalInvalid);
    prob.goal = Vec3(15.5, 5.5, 1.5);
    EXPECT_EQ(p->solve(prob, Termination()).status, PlanStatus::kNoPath);
  }
  auto a = default_registry().create("astar");
  PlanningProblem snap{&map, Vec3(2.5, 2.5, 1.5), Vec3(8.5, 15.5, 1.5)};
  snap.snap_radius_m = 1.5;
  const PlanResult r = a->solve(snap, Termination());
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_TRUE(r.start_snapped);
  EXPECT_FALSE(r.goal_snapped);
  EXPECT_NEAR((r.start_used - Vec3(2.5, 2.5, 1.5)).norm(), 1.0, 1e-12);
  PlanningProblem far{&map, Vec3(0.5, 0.5, 0.5), Vec3(9.5, 19.5, 2.5)};
  EXPECT_EQ(a->solve(far, Termination::after_expansions(5)).status, PlanStatus::kBudgetExhausted);
  auto b = default_registry().create("bidir_astar");
  EXPECT_EQ(b->solve(far, Termination::after_expansions(5)).status, PlanStatus::kBudgetExhausted);
}

// The shell search of nearest_free_voxel against a full scan of the cube in (z, y, x) order, at random points
// and at voxel centres and faces (where many candidates tie), on dense and sparse worlds.
TEST(GridSearch, NearestFreeVoxelMatchesAFullScan) {
  for (const double fill : {0.3, 0.8, 0.97}) {
    const maps::VoxelGrid grid = random_world(17, Index3(14, 13, 12), fill);
    const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
    const maps::GridGeometry& g = map.geometry();
    Rng rng(5);
    for (int trial = 0; trial < 400; ++trial) {
      Vec3 p = g.origin + Vec3(rng.uniform() * 14, rng.uniform() * 13, rng.uniform() * 12) * g.resolution;
      if (trial % 3 == 1) p = g.center(g.index_of(p));                                   // a voxel centre
      if (trial % 3 == 2) p = g.center(g.index_of(p)) + Vec3(0.5, 0, 0) * g.resolution;  // a face
      const double radius = (0.5 + rng.uniform() * 3) * g.resolution;
      const Index3 c = g.index_of(p);
      const int r = static_cast<int>(std::ceil(radius / g.resolution));
      std::optional<Index3> want;
      double want_d = radius + 1e-12;
      for (int z = c.z() - r; z <= c.z() + r; ++z)
        for (int y = c.y() - r; y <= c.y() + r; ++y)
          for (int x = c.x() - r; x <= c.x() + r; ++x) {
            const Index3 v(x, y, z);
            if (!map.blocked(v) && (g.center(v) - p).norm() < want_d) {
              want_d = (g.center(v) - p).norm();
              want = v;
            }
          }
      const auto got = nearest_free_voxel(map, p, radius);
      ASSERT_EQ(got.has_value(), want.has_value()) << "fill " << fill << " trial " << trial;
      if (want) {
        EXPECT_EQ(*got, *want) << "fill " << fill << " trial " << trial;
      }
    }
  }
}

TEST(GridSearch, MemoryGrowsWithTouchedNodesNotTheMap) {
  maps::GridGeometry g;
  g.size = Index3(1000, 1000, 250);  // 2.5e8 voxels, like BA3
  g.resolution = 1.0;
  const maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  auto p = default_registry().create("astar");
  PlanningProblem prob{&map, Vec3(10.5, 10.5, 10.5), Vec3(60.5, 40.5, 20.5)};
  const PlanResult r = p->solve(prob, Termination());
  ASSERT_TRUE(r.solved());
  // The block table costs 4 bytes per 512 voxels (2 MB here); node blocks only where the search went.
  EXPECT_LT(r.counters.peak_memory_bytes, 16 << 20);
}

TEST(MovingAi, SampledScenariosHaveTheOptimalCost) {
  SARBENCH_REQUIRE_DATA(data);
  for (const std::string map_name : {"Simple", "Complex", "DA1"}) {
    SCOPED_TRACE(map_name);
    const std::string base = data + "/worlds/movingai3d/" + map_name + ".3dmap";
    const maps::LoadedWorld w = maps::load_world(base);
    const maps::CollisionMap map(w.grid, {}, maps::UnknownPolicy::kFree);
    const auto queries = eval::load_3dscen(base + ".3dscen", w.grid.geometry());
    ASSERT_GT(queries.size(), 1000U);
    for (const std::string name : {"astar", "bidir_astar", "mm", "nbs", "dibbs", "dijkstra"}) {
      auto p = default_registry().create(name);
      if (name == "dijkstra" && map_name == "DA1") continue;  // seconds per query: the benchmark covers it
      const std::size_t stride = name == "dijkstra" ? 1000 : 250;
      for (std::size_t i = 0; i < queries.size(); i += stride) {
        PlanningProblem prob{&map, queries[i].start, queries[i].goal};
        const PlanResult r = p->solve(prob, Termination());
        ASSERT_TRUE(r.solved()) << name << " query " << i << ": " << r.message;
        // Relative error below 1e-9, or within the 8-decimal rounding of the printed reference.
        EXPECT_TRUE(
            eval::matches_reference(r.cost, *queries[i].reference_cost, queries[i].reference_rounding, 1e-9))
            << name << " query " << i << " cost " << r.cost << " reference " << *queries[i].reference_cost;
      }
    }
  }
}

}  // namespace
}  // namespace sarbench::planners
