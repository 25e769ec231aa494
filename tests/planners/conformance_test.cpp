// Every registered planner (grid and OMPL) passes the same checks on a small world (style lesson 8): a
// valid path whose every segment is free under the exact voxel traversal, the time budget honoured, and
// named statuses for an invalid start or goal. Plus the thin-wall test and OMPL seeding.
#include <gtest/gtest.h>

#include <chrono>

#include "sarbench/maps/raycast.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::planners {
namespace {

// 6 x 4 x 2 m at 0.1 m with two pillars between start and goal.
const maps::CollisionMap& small_world() {
  static const maps::VoxelGrid grid = [] {
    maps::GridGeometry g;
    g.resolution = 0.1;
    g.size = Index3(60, 40, 20);
    maps::VoxelGrid v(g, maps::VoxelState::kFree);
    for (int z = 0; z < 20; ++z)
      for (int y = 10; y < 30; ++y)
        for (int x = 28; x < 32; ++x)
          if (y < 18 || y > 22) v.set_state(Index3(x, y, z), maps::VoxelState::kOccupied);
    return v;
  }();
  static const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  return map;
}

void expect_free_path(const maps::CollisionMap& map, const PlanResult& r, const Vec3& s, const Vec3& g) {
  ASSERT_GE(r.waypoints.size(), 2U);
  EXPECT_LT((r.waypoints.front() - s).norm(), 0.09);
  EXPECT_LT((r.waypoints.back() - g).norm(), 0.09);
  for (std::size_t i = 1; i < r.waypoints.size(); ++i)
    ASSERT_TRUE(maps::segment_free(map, r.waypoints[i - 1], r.waypoints[i]))
        << "segment " << i << " collides";
}

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, ValidPathTimeBudgetAndStatuses) {
  const maps::CollisionMap& map = small_world();
  auto p = default_registry().create(GetParam());
  const Vec3 s(0.55, 2.05, 1.05), g(5.45, 2.05, 1.05);
  PlanningProblem prob{&map, s, g};
  prob.seed = 5;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = p->solve(prob, Termination::after_seconds(2.0));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall, 2.0 + 1.0);  // the budget, plus process start-up for the OMPL child
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  expect_free_path(map, r, s, g);
  prob.start = Vec3(2.95, 1.25, 1.05);  // inside a pillar
  EXPECT_EQ(p->solve(prob, Termination::after_seconds(1.0)).status, PlanStatus::kStartInvalid);
  prob.start = s;
  prob.goal = Vec3(9.0, 2.0, 1.0);  // outside the map
  EXPECT_EQ(p->solve(prob, Termination::after_seconds(1.0)).status, PlanStatus::kGoalInvalid);
}

// Every planner honours a work budget (its expansions counter: grid expansions, OMPL motion checks), and a
// run it ends is the same run every time: a budget-bound outcome does not depend on the machine's load.
TEST_P(Conformance, WorkBudgetEndsTheRunTheSameWayEveryTime) {
  const maps::CollisionMap& map = small_world();
  auto p = default_registry().create(GetParam());
  PlanningProblem prob{&map, Vec3(0.55, 1.25, 1.05), Vec3(5.45, 1.25, 1.05)};  // a pillar on the line
  prob.seed = 5;
  const Termination budget = Termination::after_seconds(30.0).set_budget(3);
  const PlanResult a = p->solve(prob, budget), b = p->solve(prob, budget);
  // OMPL tests its termination between iterations, so a lazy planner (SBL) may still connect in the
  // iteration that crosses the budget.
  if (!(GetParam() == "ompl:SBL" && a.status == PlanStatus::kSolved)) {
    EXPECT_EQ(a.status, PlanStatus::kBudgetExhausted) << a.message;
  }
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.counters.expansions, b.counters.expansions);
  EXPECT_EQ(a.waypoints, b.waypoints);
}

INSTANTIATE_TEST_SUITE_P(AllPlanners, Conformance, ::testing::ValuesIn(default_registry().names()),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           for (char& c : n)
                             if (c == ':') c = '_';
                           return n;
                         });

// A one-voxel wall across the map with a one-voxel gap offset from the straight line: no OMPL path may
// cross the wall anywhere but through the gap.
TEST(ThinWall, NoOmplPathCrossesTheWall) {
  maps::GridGeometry g;
  g.resolution = 0.1;
  g.size = Index3(40, 40, 3);
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  for (int y = 0; y < 40; ++y)
    for (int z = 0; z < 3; ++z)
      if (!(y == 31 && z == 1)) grid.set_state(Index3(20, y, z), maps::VoxelState::kOccupied);
  const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  const Vec3 s(0.55, 2.05, 0.15), goal(3.45, 2.05, 0.15);
  for (const std::string name :
       {"ompl:RRTConnect", "ompl:RRTstar", "ompl:BITstar", "ompl:PRM", "ompl:KPIECE1"}) {
    SCOPED_TRACE(name);
    auto p = default_registry().create(name);
    PlanningProblem prob{&map, s, goal};
    const PlanResult r = p->solve(prob, Termination::after_seconds(5.0));
    if (!r.solved()) continue;  // finding the gap is not required; crossing the wall is forbidden
    expect_free_path(map, r, s, goal);
    bool through_gap = false;
    for (std::size_t i = 1; i < r.waypoints.size(); ++i)
      maps::traverse_segment(g, r.waypoints[i - 1], r.waypoints[i], [&](const Index3& v) {
        if (v.x() == 20) {
          EXPECT_EQ(v, Index3(20, 31, 1));
          through_gap = true;
        }
        return true;
      });
    EXPECT_TRUE(through_gap);
  }
}

TEST(OmplSeeding, SameSeedSamePathDifferentSeedDifferentPath) {
  const maps::CollisionMap& map = small_world();
  auto p = default_registry().create("ompl:RRT");
  PlanningProblem prob{&map, Vec3(0.55, 2.05, 1.05), Vec3(5.45, 2.05, 1.05)};
  prob.seed = 42;
  const PlanResult a = p->solve(prob, Termination::after_seconds(2));
  const PlanResult b = p->solve(prob, Termination::after_seconds(2));
  prob.seed = 43;
  const PlanResult c = p->solve(prob, Termination::after_seconds(2));
  ASSERT_TRUE(a.solved() && b.solved() && c.solved());
  EXPECT_EQ(a.waypoints, b.waypoints);
  EXPECT_NE(a.waypoints, c.waypoints);
}

}  // namespace
}  // namespace sarbench::planners
