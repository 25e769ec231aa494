#include "sarbench/planners/trajopt/ego_optimizer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/maps/generators.hpp"

namespace sarbench::planners::trajopt {
namespace {

maps::VoxelGrid box_world(bool wall) {
  maps::GridGeometry g;
  g.origin = Vec3(-1, -4, 0);
  g.resolution = 0.1;
  g.size = maps::Index3(100, 80, 30);
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  if (wall)  // a wall across the straight line: x = 4, y in [-1.2, 0.4], full height
    for (int y = 28; y < 44; ++y)
      for (int z = 0; z < 30; ++z)
        for (int x = 49; x < 51; ++x) grid.set_state(maps::Index3(x, y, z), maps::VoxelState::kOccupied);
  return grid;
}

void use_reference_models(EgoOptimizer& ego) {
  ego.params().set("smoothness", "reference", "test");
  ego.params().set("feasibility", "reference", "test");
  ego.params().set("time_ratio_jerk", "false", "test");
}

TEST(EgoOptimizer, FreeSpaceStraightLineStaysStraightAndFeasible) {
  const maps::VoxelGrid grid = box_world(false);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  for (const bool reference : {false, true}) {
    EgoOptimizer ego;
    if (reference) use_reference_models(ego);
    const eval::PipelineResult r =
        eval::run_pipeline(nullptr, ego, map, grid.occupied_bits(), Vec3(0, 0, 1.5), Vec3(7, 0, 1.5), 1.0);
    ASSERT_TRUE(r.success) << r.status() << " " << r.ego.message;
    const UniformBspline& b = r.ego.trajectory;
    for (double t = 0; t <= b.duration(); t += 0.01) {
      EXPECT_LT(std::abs(b.position(t).y()), 1e-6);
      EXPECT_LT(std::abs(b.position(t).z() - 1.5), 1e-6);
    }
    EXPECT_LT((b.position(b.duration()) - Vec3(7, 0, 1.5)).norm(), 0.05);
    EXPECT_TRUE(r.metrics.feasible);
    EXPECT_EQ(r.ego.stats.rebounds, 0);
  }
}

TEST(EgoOptimizer, WallAcrossTheLineIsResolvedByRebound) {
  const maps::VoxelGrid grid = box_world(true);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  for (const std::string search : {"astar", "bidir_astar"}) {
    EgoOptimizer ego;
    use_reference_models(ego);
    ego.params().set("segment_search", search, "test");
    const eval::PipelineResult r =
        eval::run_pipeline(nullptr, ego, map, grid.occupied_bits(), Vec3(0, 0, 1.5), Vec3(7.5, 0, 1.5), 1.0);
    ASSERT_TRUE(r.success) << search << ": " << r.status() << " " << r.ego.message << " rebounds "
                           << r.ego.stats.rebounds << " restarts " << r.ego.stats.restarts << " searches "
                           << r.ego.stats.segment_searches << " evals " << r.ego.stats.evaluations << " cps "
                           << r.ego.stats.control_points << " Jc " << r.ego.stats.final_collision;
    EXPECT_TRUE(r.metrics.collision_free_full);
    EXPECT_GT(r.ego.stats.segment_searches, 0);
    EXPECT_GT(r.metrics.min_clearance_m, 0.0);
  }
}

TEST(EgoOptimizer, DeterministicAndStatusesForBlockedEndpoints) {
  const maps::VoxelGrid grid = box_world(true);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  EgoOptimizer a, b;
  use_reference_models(a);
  use_reference_models(b);
  EgoProblem p;
  p.map = &map;
  p.start = Vec3(0, 0.3, 1.2);
  p.goal = Vec3(7.5, -0.4, 1.4);
  const EgoResult ra = a.optimize(p, Termination::after_seconds(1)),
                  rb = b.optimize(p, Termination::after_seconds(1));
  EXPECT_EQ(ra.status, rb.status);
  ASSERT_EQ(ra.trajectory.size(), rb.trajectory.size());
  EXPECT_EQ(ra.trajectory.control_points(), rb.trajectory.control_points());
  EXPECT_EQ(ra.stats.evaluations, rb.stats.evaluations);
  p.goal = Vec3(4.0, 0.0, 1.0);  // inside the wall
  EXPECT_EQ(a.optimize(p, Termination()).status, EgoStatus::kEndpointInCollision);
}

// scripts/bench_ego's 300 local replanning queries of the seeded forest (200 pillars, defaults). Where EGO's
// polynomial initialisation fails in the optimizer, the path fallback plans again from the segment search's
// path and rescues most of them (counters over both attempts); where it succeeds nothing changes. The
// queries are drawn, not listed: which ones fail moves with the optimizer's last bits.
TEST(EgoOptimizer, PathFallbackRescuesFailedPolynomialPlans) {
  const maps::VoxelGrid grid = maps::generate_forest(maps::ForestOptions{});
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  int failed_without = 0, rescued = 0;
  EgoOptimizer without, with;
  without.params().set("path_fallback", "false", "test");
  for (const eval::Query& q : eval::random_local_queries(map, 300, 7, 7.5, 1.0)) {
    const eval::PipelineResult a =
        eval::run_pipeline(nullptr, without, map, grid.occupied_bits(), q.start, q.goal, 1.0);
    EXPECT_FALSE(a.ego.stats.path_fallback);
    if (a.success) {                     // then the fallback is not used and nothing changes
      if (failed_without > 0) continue;  // (checked on the queries before the first failure)
      const eval::PipelineResult b =
          eval::run_pipeline(nullptr, with, map, grid.occupied_bits(), q.start, q.goal, 1.0);
      EXPECT_FALSE(b.ego.stats.path_fallback);
      EXPECT_EQ(a.ego.trajectory.control_points(), b.ego.trajectory.control_points());
      continue;
    }
    ++failed_without;
    const eval::PipelineResult b =
        eval::run_pipeline(nullptr, with, map, grid.occupied_bits(), q.start, q.goal, 1.0);
    EXPECT_TRUE(b.ego.stats.path_fallback);
    EXPECT_GE(b.ego.stats.evaluations, a.ego.stats.evaluations);  // counted over both attempts
    if (b.success) {
      ++rescued;
      EXPECT_TRUE(b.metrics.collision_free_full);
      EXPECT_TRUE(b.metrics.feasible);
      EXPECT_GT(b.ego.stats.evaluations, a.ego.stats.evaluations);
    }
  }
  EXPECT_GE(failed_without, 4);
  EXPECT_GE(2 * rescued, failed_without);
}

// The preconditioner changes the path to the optimum, not the problem: with and without it the wall is
// passed by a collision-free, feasible trajectory of about the same duration, and with both cost models
// the preconditioned runs need fewer evaluations (the smoothness term's Hessian is what slows plain L-BFGS).
TEST(EgoOptimizer, PreconditionedRunsSolveTheSameProblemWithFewerEvaluations) {
  const maps::VoxelGrid grid = box_world(true);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  for (const bool reference : {false, true}) {
    std::vector<eval::PipelineResult> r;
    for (const char* mu : {"0", "1"}) {
      EgoOptimizer ego;
      if (reference) use_reference_models(ego);
      ego.params().set("precondition", mu, "test");
      r.push_back(eval::run_pipeline(nullptr, ego, map, grid.occupied_bits(), Vec3(0, 0, 1.5),
                                     Vec3(7.5, 0, 1.5), 1.0));
      ASSERT_TRUE(r.back().success) << "precondition " << mu << ": " << r.back().status() << " "
                                    << r.back().ego.message;
      EXPECT_GT(r.back().ego.stats.iterations, 0);
    }
    EXPECT_LT(r[1].ego.stats.evaluations, r[0].ego.stats.evaluations) << (reference ? "reference" : "paper");
    EXPECT_NEAR(r[1].metrics.duration_s, r[0].metrics.duration_s, 0.25 * r[0].metrics.duration_s);
  }
}

// A plan cut by the evaluation budget in its first L-BFGS run reports that run's iterations (they were
// dropped when the budget's exception left the run).
TEST(EgoOptimizer, BudgetExitCountsTheCutRunsIterations) {
  const maps::VoxelGrid grid = box_world(true);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  EgoOptimizer ego;
  use_reference_models(ego);
  ego.params().set("path_fallback", "false", "test");  // one attempt
  // Below the 4 evaluations a rebound needs: the first run is cut. Set by name, as a report records it.
  ego.params().set("max_evaluations", "3", "test");
  EgoProblem p;
  p.map = &map;
  p.start = Vec3(0, 0, 1.5);
  p.goal = Vec3(7.5, 0, 1.5);
  const EgoResult r = ego.optimize(p, Termination::after_seconds(1.0));
  EXPECT_EQ(r.status, EgoStatus::kOptimizerFailed) << r.message;
  EXPECT_EQ(r.stats.evaluations, 3);
  EXPECT_GE(r.stats.iterations, 1);
  EXPECT_GT(r.stats.rebound_s, 0.0);  // the phase the plan ended in is timed
  EXPECT_EQ(ego.params().values().at("max_evaluations"), "3");
}

// Every EgoOptions field that changes a plan is a parameter (settable by name, hence recorded).
TEST(EgoOptimizer, EveryOptionIsAParameter) {
  EgoOptimizer ego;
  for (const char* name :
       {"max_evaluations", "smooth_enough", "fitness_a2", "fitness_b2", "segment_snap", "endpoint_tolerance"})
    EXPECT_TRUE(ego.params().has(name)) << name;
  ego.params().set("fitness_a2", "12.5", "test");
  EXPECT_EQ(ego.options().fitness_a2, 12.5);
  ego.params().set("segment_snap", "0.25", "test");
  EXPECT_EQ(ego.options().segment_snap_m, 0.25);
}

// Options set directly (an embedding program) are checked by validate(), against the ranges the parameters
// declare; the typed choices set directly reach the run and the recorded parameters.
TEST(EgoOptimizer, OptionsValidateAndTypedChoicesReachTheRun) {
  EgoOptions o;
  std::string why;
  EXPECT_TRUE(o.validate(&why)) << why;
  o.max_vel = -1;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_EQ(why.substr(0, 34), "ego.max_vel: bad value '-1': expec");
  o = EgoOptions{};
  o.gtol_refine = std::nan("");
  EXPECT_FALSE(o.validate(&why));
  EXPECT_EQ(why.substr(0, 16), "ego.gtol_refine:");
  o = EgoOptions{};
  o.max_iterations = 0;
  EXPECT_FALSE(o.validate());

  const maps::VoxelGrid grid = box_world(true);
  const maps::CollisionMap map(grid, {0.099, maps::InflationKernel::kCube}, maps::UnknownPolicy::kFree);
  const auto plan = [&](EgoOptimizer& ego) {
    return eval::run_pipeline(nullptr, ego, map, grid.occupied_bits(), Vec3(0, 0, 1.5), Vec3(7.5, 0, 1.5),
                              1.0);
  };
  EgoOptimizer by_name, direct, paper;
  by_name.params().set("smoothness", "reference", "test");
  by_name.params().set("line_search", "more_thuente", "test");
  direct.options().smoothness = SmoothnessModel::kReference;
  direct.options().line_search = LineSearch::kMoreThuente;
  EXPECT_EQ(direct.params().values().at("smoothness"), "reference");
  EXPECT_EQ(direct.params().values().at("line_search"), "more_thuente");
  const eval::PipelineResult a = plan(by_name), b = plan(direct), c = plan(paper);
  EXPECT_EQ(a.ego.stats.evaluations, b.ego.stats.evaluations);
  EXPECT_EQ(a.ego.trajectory.control_points(), b.ego.trajectory.control_points());
  EXPECT_NE(a.ego.stats.evaluations, c.ego.stats.evaluations);  // the choice changed the run
}

TEST(EgoOptimizer, UnknownParameterIsAnError) {
  EgoOptimizer ego;
  EXPECT_THROW(ego.params().set("bogus", "1", "test"), std::exception);
  EXPECT_THROW(ego.params().set("smoothness", "fancy", "test"), std::exception);
}

}  // namespace
}  // namespace sarbench::planners::trajopt
