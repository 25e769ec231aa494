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
  f.queries.push_back(
      Query{maps::Vec3(-5, -5, -5), maps::Vec3(0.7, 0.7, 0.7), std::nullopt, 0});  // invalid start
  return f;
}

std::vector<nlohmann::json> run_all(const Fixture& f, const std::vector<PlannerConfig>& configs, int jobs) {
  WorldRuns w;
  w.world = "maze";
  w.map = &f.map;
  w.raw_occupied = &f.grid.occupied_bits();
  w.queries = &f.queries;
  w.configs = &configs;
  std::vector<RunKey> keys;
  for (std::size_t q = 0; q < f.queries.size(); ++q)
    for (std::size_t c = 0; c < configs.size(); ++c)
      keys.push_back({keys.size(), static_cast<int>(q), static_cast<int>(c), 0});
  std::vector<nlohmann::json> out(keys.size());
  run_world(w, keys, jobs, [&](nlohmann::json&& r) {
    const auto i = r["run"].get<std::size_t>();
    out[i] = std::move(r);
  });
  return out;
}

PlannerConfig config(const std::string& name, std::vector<std::string> settings = {}) {
  PlannerConfig c;
  c.name = c.label = name;
  c.settings = std::move(settings);
  return c;
}

TEST(Benchmark, ResultsDoNotDependOnThreadCountAndFailuresAreRecorded) {
  const Fixture f = make();
  const std::vector<PlannerConfig> configs = {config("astar"), config("bidir_astar"), config("dijkstra")};
  const auto one = run_all(f, configs, 1);
  const auto two = run_all(f, configs, 3);
  ASSERT_EQ(one.size(), 13U * 3);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i]["config"], two[i]["config"]);
    EXPECT_EQ(one[i]["seed"], two[i]["seed"]);
    EXPECT_EQ(one[i]["status"], two[i]["status"]);
    EXPECT_EQ(one[i]["metrics"].value("cost", -1.0), two[i]["metrics"].value("cost", -1.0));
    EXPECT_EQ(one[i]["metrics"]["expansions"], two[i]["metrics"]["expansions"]);
  }
  EXPECT_EQ(one[36]["status"], "start_invalid");
  EXPECT_FALSE(one[36]["success"].get<bool>());
  EXPECT_FALSE(one[36]["metrics"].contains("cost"));
  // Optimal planners agree on every cost.
  for (std::size_t q = 0; q < 12; ++q) {
    EXPECT_NEAR(one[3 * q]["metrics"]["cost"].get<double>(), one[3 * q + 1]["metrics"]["cost"].get<double>(),
                1e-9);
    EXPECT_NEAR(one[3 * q]["metrics"]["cost"].get<double>(), one[3 * q + 2]["metrics"]["cost"].get<double>(),
                1e-9);
  }
}

TEST(Benchmark, EgoPipelineRecordsMissionMetrics) {
  const Fixture f = make();
  PlannerConfig c = config("bidir_astar");
  c.optimizer = "ego";
  const auto runs = run_all(f, {c}, 1);
  int ok = 0;
  for (const auto& r : runs) {
    if (!r["success"].get<bool>()) continue;
    ++ok;
    const auto& m = r["metrics"];
    EXPECT_GT(m["duration_s"].get<double>(), 0.0);
    EXPECT_NEAR(m["mission_time_s"].get<double>(),
                m["plan_time_s"].get<double>() + m["duration_s"].get<double>(), 1e-12);
    EXPECT_TRUE(r["optimizer"]["metrics"]["collision_free_full"].get<bool>());
  }
  EXPECT_GT(ok, 6);
}

// With EGO's polynomial initialisation the configuration's planner is the segment search, parameters
// included.
TEST(Benchmark, PolynomialInitSegmentSearchTakesThePlannersParameters) {
  const Fixture f = make();
  PlannerConfig a = config("bidir_astar");
  a.optimizer = "ego";
  a.init = "polynomial";
  PlannerConfig b = a;
  b.label = "lower_f";
  b.settings = {"bidir_astar.alternation=lower_f"};
  const auto runs = run_all(f, {a, b}, 1);
  std::int64_t searches[2] = {0, 0}, expansions[2] = {0, 0};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].contains("optimizer")) continue;
    searches[i % 2] += runs[i]["optimizer"]["counters"]["segment_searches"].get<std::int64_t>();
    expansions[i % 2] += runs[i]["optimizer"]["counters"]["segment_expansions"].get<std::int64_t>();
  }
  EXPECT_GT(searches[0], 12);
  EXPECT_NE(expansions[0], expansions[1]);  // the alternation rule reached the segment searches
}

TEST(Benchmark, UnknownPlannerOrParameterFailsBeforeRunning) {
  EXPECT_THROW(validate_config(config("nope")), UsageError);
  EXPECT_THROW(validate_config(config("astar", {"astar.bogus=1"})), UsageError);
  PlannerConfig c = config("astar");
  c.ego_settings = {"ego.max_vel=3"};
  EXPECT_THROW(validate_config(c), UsageError);  // optimizer settings without the optimizer
  c.optimizer = "ego";
  EXPECT_NO_THROW(validate_config(c));
  c.ego_settings = {"ego.bogus=3"};
  EXPECT_THROW(validate_config(c), UsageError);
}

TEST(Benchmark, RunSeedsAreStableAndDistinct) {
  EXPECT_EQ(run_seed(1, "w", 2, "astar", 0), run_seed(1, "w", 2, "astar", 0));
  EXPECT_NE(run_seed(1, "w", 2, "astar", 0), run_seed(1, "w", 2, "astar", 1));
  EXPECT_NE(run_seed(1, "w", 2, "astar", 0), run_seed(1, "w", 3, "astar", 0));
  EXPECT_NE(run_seed(1, "w", 2, "astar", 0), run_seed(1, "w", 2, "dijkstra", 0));
  EXPECT_NE(run_seed(1, "w", 2, "astar", 0), run_seed(1, "v", 2, "astar", 0));
  EXPECT_NE(run_seed(1, "w", 2, "astar", 0), run_seed(2, "w", 2, "astar", 0));
}

}  // namespace
}  // namespace sarbench::eval
