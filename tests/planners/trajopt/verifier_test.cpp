// The trajectory verifier: its chord check, point checks and limit checks against each other and against
// hand-computed cases.
#include "sarbench/planners/trajopt/verifier.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/rng.hpp"

namespace sarbench::planners::trajopt {
namespace {

using maps::Index3;

// 10 x 4 x 3 m at 0.1 m with a wall at x = 5 m, y from 0 to 2 m.
maps::CollisionMap wall_map() {
  maps::GridGeometry g;
  g.resolution = 0.1;
  g.size = Index3(100, 40, 30);
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  for (int y = 0; y < 20; ++y)
    for (int z = 0; z < 30; ++z) grid.set_state(Index3(50, y, z), maps::VoxelState::kOccupied);
  return maps::CollisionMap(grid, {}, maps::UnknownPolicy::kFree);
}

// A straight B-spline from a to b at constant speed (control points evenly spaced).
UniformBspline line(const Vec3& a, const Vec3& b, int n, double dt) {
  ControlPoints q(n, 3);
  for (int k = 0; k < n; ++k) q.row(k) = (a + (b - a) * (k - 1.0) / (n - 3.0)).transpose();
  return UniformBspline(q, dt);
}

TEST(Verifier, ChordsAndPointsFindTheWall) {
  const maps::CollisionMap map = wall_map();
  const UniformBspline through = line(Vec3(1, 1, 1), Vec3(9, 1, 1), 20, 0.3);
  const double hit = first_collision(through, map, 0.01);
  ASSERT_GT(hit, 0);
  EXPECT_NEAR(through.position(hit).x(), 5.0, 0.02);  // the wall's face
  EXPECT_NEAR(first_blocked_sample(through, map, 0.0, 0.01), hit, 0.011);
  EXPECT_EQ(first_blocked_sample(through, map, hit + 0.5, 0.01), -1);         // past the wall
  const UniformBspline around = line(Vec3(1, 3, 1), Vec3(9, 3, 1), 20, 0.3);  // beside the wall's end
  EXPECT_EQ(first_collision(around, map, 0.01), -1);
  EXPECT_EQ(first_blocked_sample(around, map, 0.0, 0.01), -1);
}

TEST(Verifier, LimitsByHullAndBySamples) {
  const maps::CollisionMap map = wall_map();
  const maps::BitGrid raw = maps::BitGrid(map.geometry().size);
  // 8 m in 17 knot spans of dt: 8 / (17 dt) m/s, 2.0 m/s at dt = 0.2353 s.
  const UniformBspline fast = line(Vec3(1, 3, 1), Vec3(9, 3, 1), 20, 8.0 / (17 * 2.5));
  const UniformBspline slow = line(Vec3(1, 3, 1), Vec3(9, 3, 1), 20, 8.0 / (17 * 1.5));
  VerificationLimits l;  // 2 m/s within 5 %
  EXPECT_FALSE(hull_within_limits(fast, l));
  EXPECT_TRUE(hull_within_limits(slow, l));
  const TrajectoryMetrics mf = evaluate_trajectory(fast, map, raw, l, 0.01, Vec3(1, 3, 1), Vec3(9, 3, 1));
  const TrajectoryMetrics ms = evaluate_trajectory(slow, map, raw, l, 0.01, Vec3(1, 3, 1), Vec3(9, 3, 1));
  EXPECT_FALSE(mf.feasible);
  EXPECT_TRUE(ms.feasible);
  EXPECT_TRUE(ms.collision_free_full);
  EXPECT_TRUE(ms.endpoints_exact);
  EXPECT_NEAR(ms.max_speed, 1.5, 1e-9);
  const DenseCheck d = check_dense(slow, map, raw, l, 0.01, Vec3(1, 3, 1), Vec3(9.1, 3, 1));
  EXPECT_TRUE(d.within_limits);
  EXPECT_FALSE(d.endpoints_ok);  // 0.1 m from the goal it was checked against
  EXPECT_NEAR(d.goal_offset_m, 0.1, 1e-9);
  EXPECT_FALSE(d.success());
}

// The chord check is the stricter one: a curve whose chords are free has every sampled position free, and a
// sampled position in the wall means a blocked chord. On random curves near the wall both verdicts occur.
TEST(Verifier, ChordVerdictsImplyPointVerdicts) {
  const maps::CollisionMap map = wall_map();
  const maps::BitGrid raw = maps::BitGrid(map.geometry().size);
  Rng rng(3);
  int free = 0, blocked = 0;
  for (int k = 0; k < 200; ++k) {
    ControlPoints q(8, 3);
    for (int i = 0; i < 8; ++i) q.row(i) << rng.uniform(2, 8), rng.uniform(0.5, 3.5), rng.uniform(0.5, 2.5);
    const UniformBspline b(q, 0.5);
    const TrajectoryMetrics m =
        evaluate_trajectory(b, map, raw, VerificationLimits{}, 0.01, b.position(0), b.position(b.duration()));
    const DenseCheck d =
        check_dense(b, map, raw, VerificationLimits{}, 0.005, b.position(0), b.position(b.duration()));
    EXPECT_TRUE(!m.collision_free_full || d.free_inflated) << k;
    EXPECT_EQ(m.collision_free_full, first_collision(b, map, 0.01) < 0) << k;
    (m.collision_free_full ? free : blocked) += 1;
  }
  EXPECT_GT(free, 20);
  EXPECT_GT(blocked, 20);
}

}  // namespace
}  // namespace sarbench::planners::trajopt
