#include "sarbench/planners/kinodynamic_astar.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/rng.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/maps/generators.hpp"
#include "sarbench/maps/raycast.hpp"

namespace sarbench::planners {
namespace {

TEST(Obvp, RootsSolveTheQuartic) {
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const double rho = rng.uniform(0.1, 20), c3 = -rng.uniform(0, 50), c2 = rng.uniform(-100, 100),
                 c1 = -rng.uniform(0.01, 500);
    const auto roots = obvp_time_roots(rho, c3, c2, c1);
    ASSERT_FALSE(roots.empty());  // f(0) = c1 < 0 and f -> +inf: a positive root exists
    for (const double t : roots) {
      const double f = rho * t * t * t * t + c3 * t * t + c2 * t + c1;
      EXPECT_NEAR(f, 0.0, 1e-6 * (1 + std::abs(c1) + rho * t * t * t * t));
    }
  }
}

TEST(Obvp, CostIsTheMinimumOverTime) {
  const Vec3 p0(0, 0, 1), v0(1, 0, 0), p1(5, 3, 1), v1(0, 0, 0);
  double t_opt;
  const double c = obvp_cost(p0, v0, p1, v1, 10.0, 3.0, &t_opt);
  auto J = [&](double T) {
    const Vec3 dp = p1 - p0;
    return 12 * dp.dot(dp) / (T * T * T) - 12 * (v0 + v1).dot(dp) / (T * T) +
           4 * (v0.dot(v0) + v0.dot(v1) + v1.dot(v1)) / T + 10 * T;
  };
  EXPECT_NEAR(c, J(t_opt), 1e-9);
  for (double T = 5.0 / 1.5; T < 20; T += 0.01) EXPECT_LE(c, J(T) + 1e-9);
}

TEST(KinodynamicAStar, ForestTrajectoriesAreCollisionFreeAndWithinLimits) {
  maps::ForestOptions fo;
  fo.size_x_m = 20;
  fo.size_y_m = 20;
  fo.pillars = 60;
  fo.hoops = 30;
  fo.start_x_m = -8;
  fo.goal_x_m = 8;
  const maps::VoxelGrid grid = maps::generate_forest(fo);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  KinodynamicAStarPlanner planner;
  const KinodynamicOptions& o = planner.options();
  auto queries = eval::random_queries(map, 30, 5, 4.0);
  int solved = 0;
  for (auto& q : queries) {
    q.start.z() = q.goal.z() = 1.05;
    if (map.blocked_at(q.start) || map.blocked_at(q.goal)) continue;
    PlanningProblem prob{&map, q.start, q.goal};
    const PlanResult r = planner.solve(prob, Termination::after_seconds(5));
    if (!r.solved()) continue;
    ++solved;
    ASSERT_GE(r.trajectory.size(), 2U);
    EXPECT_NEAR((r.trajectory.front().p - q.start).norm(), 0.0, 1e-9);
    EXPECT_NEAR((r.trajectory.back().p - q.goal).norm(), 0.0, 1e-6);
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const StateSample& s = r.trajectory[i];
      EXPECT_FALSE(map.blocked_at(s.p)) << "sample " << i << " at " << s.p.transpose();
      if (i > 0) {
        EXPECT_TRUE(maps::segment_free(map, r.trajectory[i - 1].p, s.p)) << "chord " << i;
      }
      EXPECT_LE(s.v.cwiseAbs().maxCoeff(), o.max_vel_mps + 1e-6);
      EXPECT_LE(s.a.cwiseAbs().maxCoeff(), o.max_acc_mps2 + 1e-6);
    }
  }
  EXPECT_GE(solved, 20);
}

}  // namespace
}  // namespace sarbench::planners
