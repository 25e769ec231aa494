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

std::vector<nlohmann::json> run_all(const Fixture& f, const std::vector<PlannerConfig>& configs, int jobs,
                                    const RunOptions& options = {}) {
  WorldRuns w;
  w.options = options;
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
  c.optimizer = OptimizerKind::kEgo;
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
  a.optimizer = OptimizerKind::kEgo;
  a.init = EgoInit::kPolynomial;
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

PlannerConfig ego_config(const std::string& name, std::vector<std::string> settings = {}) {
  PlannerConfig c = config(name, std::move(settings));
  c.optimizer = OptimizerKind::kEgo;
  return c;
}

// The run's settings reach the front end before the optimizer as they do without it: the expansion budget,
// the snap radius and the seed (each changed, and the outcome seen to change).
TEST(Benchmark, EgoPipelineFrontEndGetsTheBudgetSnapRadiusAndSeed) {
  const Fixture f = make();
  RunOptions budget;
  budget.expansion_budget = 5;
  for (const auto& r : run_all(f, {ego_config("astar")}, 1, budget)) {
    EXPECT_FALSE(r["success"].get<bool>());
    if (r["query"] == 12) continue;  // the invalid start
    EXPECT_EQ(r["status"], "front_end_failed");
    EXPECT_EQ(r["result"]["status"], "budget_exhausted");
    EXPECT_LE(r["metrics"]["expansions"].get<std::int64_t>(), 5);
  }
  // A start inside a wall: refused without snapping, moved to a free voxel (and planned from) with it.
  Fixture g = make();
  maps::Vec3 blocked = maps::Vec3::Zero();
  for (int x = 0; x < g.grid.geometry().size.x(); ++x)
    if (g.map.blocked(maps::Index3(x, 5, 2)) && !g.map.blocked(maps::Index3(x + 2, 5, 2))) {
      blocked = g.grid.geometry().center(maps::Index3(x, 5, 2));
      break;
    }
  ASSERT_TRUE(g.map.blocked_at(blocked));
  g.queries = {Query{blocked, g.queries[0].goal, std::nullopt, 0}};
  EXPECT_EQ(run_all(g, {ego_config("astar")}, 1)[0]["status"], "front_end_failed");
  RunOptions snap;
  snap.snap_radius_m = 1.0;
  const auto snapped = run_all(g, {ego_config("astar")}, 1, snap)[0];
  EXPECT_TRUE(snapped["success"].get<bool>()) << snapped.dump().substr(0, 400);
  EXPECT_TRUE(snapped["result"]["start_snapped"].get<bool>());
  // With EGO's polynomial initialisation the snap radius applies too, and an endpoint that needs no snap
  // stays the query's own point.
  PlannerConfig poly = ego_config("astar");
  poly.init = EgoInit::kPolynomial;
  const auto poly_snapped = run_all(g, {poly}, 1, snap)[0];
  EXPECT_NE(poly_snapped["status"], "front_end_failed") << poly_snapped["message"];
  EXPECT_NE(poly_snapped["optimizer"]["start_used"], poly_snapped["start"]);
  EXPECT_EQ(poly_snapped["optimizer"]["goal_used"], poly_snapped["goal"]);
  // The seed: a sampling front end into EGO finds another path with another seed.
  planners::PlanningProblem prob;
  prob.map = &f.map;
  prob.start = f.queries[0].start;
  prob.goal = f.queries[0].goal;
  std::vector<std::vector<maps::Vec3>> paths;
  for (const std::uint64_t seed : {1, 7, 1}) {
    prob.seed = seed;
    auto front = make_planner(ego_config("ompl:RRT"));
    auto ego = make_ego(ego_config("ompl:RRT"));
    const PipelineResult r = run_pipeline(front.get(), *ego, prob, f.grid.occupied_bits(),
                                          planners::Termination::after_seconds(5));
    ASSERT_TRUE(r.front && r.front->solved());
    paths.push_back(r.front->waypoints);
  }
  EXPECT_NE(paths[0], paths[1]);
  EXPECT_EQ(paths[0], paths[2]);
}

// A trajectory planned from a front end's path starts exactly at the start and ends exactly at the goal
// (the clamped fit), and the verification says so.
TEST(Benchmark, EgoTrajectoriesStartAndEndExactlyAtTheQuery) {
  Fixture f = make();
  // Off the voxel centres (a grid front end's path joins centres), inside the same free voxels.
  const maps::Vec3 off(0.03, -0.02, 0.01);
  for (Query& q : f.queries)
    if (!f.map.blocked_at(q.start) && !f.map.blocked_at(q.goal) &&
        f.map.geometry().index_of(q.start + off) == f.map.geometry().index_of(q.start) &&
        f.map.geometry().index_of(q.goal + off) == f.map.geometry().index_of(q.goal)) {
      q.start += off;
      q.goal += off;
    }
  int checked = 0;
  for (const auto& r : run_all(f, {ego_config("astar"), ego_config("kino_astar")}, 1)) {
    if (!r["optimizer"].contains("metrics")) continue;
    const auto& m = r["optimizer"]["metrics"];
    EXPECT_LT(m["start_offset_m"].get<double>(), 1e-9) << r["config"] << " query " << r["query"];
    EXPECT_LT(m["goal_offset_m"].get<double>(), 1e-9) << r["config"] << " query " << r["query"];
    EXPECT_TRUE(m["endpoints_exact"].get<bool>());
    // ... at the query's own start and goal, not at their voxels' centres.
    EXPECT_EQ(r["optimizer"]["start_used"], r["start"]);
    EXPECT_EQ(r["optimizer"]["goal_used"], r["goal"]);
    ++checked;
  }
  EXPECT_GT(checked, 16);
}

// bench, plan and mission build a configured optimizer one way: with init polynomial the planner is the
// segment search (with its settings); with init frontend the segment search is bidir_astar unless chosen.
TEST(Benchmark, OneConstructionPathForTheConfiguredOptimizer) {
  PlannerConfig c = ego_config("astar", {"astar.tie_break=low_g"});
  c.init = EgoInit::kPolynomial;
  auto e = make_ego(c);
  EXPECT_EQ(e->options().segment_search, "astar");
  EXPECT_EQ(e->segment_search_planner().params().values().at("tie_break"), "low_g");
  const nlohmann::json j = config_json(c);
  EXPECT_EQ(j["optimizer"]["params"]["segment_search"], "astar");
  EXPECT_EQ(j["optimizer"]["segment_search_params"]["tie_break"], "low_g");
  c.segment_search = "dijkstra";
  EXPECT_THROW(validate_config(c), UsageError);  // with init polynomial the planner is the segment search
  PlannerConfig f = ego_config("astar", {"astar.tie_break=low_g"});
  EXPECT_EQ(make_ego(f)->options().segment_search, "bidir_astar");
  EXPECT_EQ(make_ego(f)->segment_search_planner().params().values().at("tie_break"), "high_g");
  f.segment_search = "astar";
  EXPECT_EQ(make_ego(f)->options().segment_search, "astar");
}

// SST runs with the radii it records: "auto" is 5 and 2 voxels, so setting those values by hand gives the
// same plan, and OMPL's own defaults (5 m, 3 m) give another.
TEST(Benchmark, SstRunsWithTheRecordedRadii) {
  maps::GridGeometry g;
  g.resolution = 0.1;
  g.size = maps::Index3(40, 40, 10);  // an open 4 x 4 x 1 m box: auto = 0.5 m and 0.2 m
  Fixture f{maps::VoxelGrid(g, maps::VoxelState::kFree), {}, {}};
  f.map = maps::CollisionMap(f.grid, {}, maps::UnknownPolicy::kFree);
  for (int i = 0; i < 3; ++i)
    f.queries.push_back(
        Query{maps::Vec3(0.25, 0.25 + i, 0.5), maps::Vec3(3.75, 3.75 - i, 0.5), std::nullopt, 0});
  const auto base = run_all(f, {config("ompl:SST")}, 1);
  const auto same =
      run_all(f, {config("ompl:SST", {"ompl:SST.selection_radius=0.5", "ompl:SST.pruning_radius=0.2"})}, 1);
  RunOptions short_limit;  // OMPL's radii may not find the goal region at all: stop those runs early
  short_limit.time_limit_s = 0.5;
  const auto ompl = run_all(
      f, {config("ompl:SST", {"ompl:SST.selection_radius=5", "ompl:SST.pruning_radius=3"})}, 1, short_limit);
  int differ = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    ASSERT_EQ(base[i]["status"], "solved");
    EXPECT_EQ(base[i]["status"], same[i]["status"]);
    EXPECT_EQ(base[i]["metrics"]["expansions"], same[i]["metrics"]["expansions"]);
    EXPECT_EQ(base[i]["metrics"]["length_m"], same[i]["metrics"]["length_m"]);
    differ += base[i]["metrics"]["expansions"] != ompl[i]["metrics"]["expansions"];
  }
  EXPECT_GT(differ, 0);
  EXPECT_EQ(config_json(config("ompl:SST"))["params"]["selection_radius"], "auto");
}

TEST(Benchmark, UnknownPlannerOrParameterFailsBeforeRunning) {
  EXPECT_THROW(validate_config(config("nope")), UsageError);
  EXPECT_THROW(validate_config(config("astar", {"astar.bogus=1"})), UsageError);
  PlannerConfig c = config("astar");
  c.ego_settings = {"ego.max_vel=3"};
  EXPECT_THROW(validate_config(c), UsageError);  // optimizer settings without the optimizer
  c.optimizer = OptimizerKind::kEgo;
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
