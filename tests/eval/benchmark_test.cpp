#include "sarbench/eval/benchmark.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/error.hpp"
#include "sarbench/maps/generators.hpp"

namespace sarbench::eval {
namespace {

struct Fixture {
  maps::VoxelGrid grid;
  maps::CollisionMap map;
  std::vector<Query> queries;
};

Fixture make() {
  maps::MazeOptions mo;
  mo.cells_x = 4;
  mo.cells_y = 4;
  mo.cells_z = 1;
  mo.resolution_m = 0.2;
  Fixture f{maps::generate_maze(mo), {}, {}};
  f.map = maps::CollisionMap(f.grid, {}, maps::UnknownPolicy::kFree);
  f.queries = random_queries(f.map, 12, 4, 1.0);
  f.queries.push_back(Query{maps::Vec3(-5, -5, -5), maps::Vec3(0.7, 0.7, 0.7), std::nullopt, 0});  // invalid start
  return f;
}

TEST(Benchmark, ResultsDoNotDependOnThreadCountAndFailuresAreRecorded) {
  const Fixture f = make();
  BenchmarkOptions o;
  o.planners = {{"astar", "astar", {}}, {"bidir_astar", "bidir_astar", {}}, {"dijkstra", "dijkstra", {}}};
  o.jobs = 1;
  const auto one = run_benchmark(f.map, f.queries, o);
  o.jobs = 2;
  const auto two = run_benchmark(f.map, f.queries, o);
  ASSERT_EQ(one.size(), 13U * 3);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].planner, two[i].planner);
    EXPECT_EQ(one[i].seed, two[i].seed);
    EXPECT_EQ(one[i].result.status, two[i].result.status);
    EXPECT_EQ(one[i].result.cost, two[i].result.cost);
    EXPECT_EQ(one[i].result.counters.expansions, two[i].result.counters.expansions);
  }
  const nlohmann::json j = benchmark_results_json(one, o, "astar");
  ASSERT_EQ(j["runs"].size(), 39U);
  EXPECT_EQ(j["runs"][36]["status"], "start_invalid");
  EXPECT_EQ(j["summary"][0]["runs"], 13);
  EXPECT_EQ(j["summary"][0]["statuses"]["start_invalid"], 1);
  // Optimal planners agree on every cost.
  for (std::size_t q = 0; q < 12; ++q) {
    EXPECT_NEAR(one[3 * q].result.cost, one[3 * q + 1].result.cost, 1e-9);
    EXPECT_NEAR(one[3 * q].result.cost, one[3 * q + 2].result.cost, 1e-9);
  }
  ASSERT_EQ(j["ratios"].size(), 2U);
  EXPECT_EQ(j["ratios"][0]["queries"], 12);
}

TEST(Benchmark, UnknownPlannerOrParameterFailsBeforeRunning) {
  const Fixture f = make();
  BenchmarkOptions o;
  o.planners = {{"nope", "nope", {}}};
  EXPECT_THROW(run_benchmark(f.map, f.queries, o), UsageError);
  o.planners = {{"astar", "astar", {"astar.bogus=1"}}};
  EXPECT_THROW(run_benchmark(f.map, f.queries, o), UsageError);
}

TEST(Benchmark, QuantilesInterpolate) {
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(Benchmark, RunSeedsAreStableAndDistinct) {
  EXPECT_EQ(run_seed(1, 2, "astar", 0), run_seed(1, 2, "astar", 0));
  EXPECT_NE(run_seed(1, 2, "astar", 0), run_seed(1, 2, "astar", 1));
  EXPECT_NE(run_seed(1, 2, "astar", 0), run_seed(1, 3, "astar", 0));
  EXPECT_NE(run_seed(1, 2, "astar", 0), run_seed(1, 2, "dijkstra", 0));
}

}  // namespace
}  // namespace sarbench::eval
