// Replay: a report's recorded suite (suite.input) reruns its runs exactly, and every setting it records
// reaches the runs (change one in the record and the replay differs).
#include "sarbench/eval/replay.hpp"

#include <gtest/gtest.h>

#include "report_inputs.hpp"
#include "sarbench/core/error.hpp"

namespace sarbench::eval {
namespace {

Suite small_suite() {
  return parse_suite(nlohmann::json::parse(R"({
    "name": "replay", "seed": 5, "trials": 2,
    "worlds": [{"name": "maze", "source": "maze:cells_x=3,cells_y=3,cells_z=1,resolution=0.2",
                "queries": {"random": 3, "min_distance_m": 1}},
               {"name": "forest", "source": "forest:seed=2,pillars=30,hoops=5,size_x=10,size_y=10,start_x=-4,goal_x=4",
                "inflate_m": 0.099, "planners": ["astar+ego", "rrt"], "queries": {"local": 3, "length_m": 3}}],
    "planners": [{"planner": "astar", "params": {"weight": 1.5}},
                 {"label": "dijkstra-budget", "planner": "dijkstra", "expansion_budget": 300},
                 {"label": "astar+ego", "planner": "astar", "optimizer": "ego", "ego": {"max_vel": 1.5}},
                 {"label": "rrt", "planner": "ompl:RRT", "params": {"range": 0.7}}]
  })"),
                     "replay");
}

TEST(Replay, TheRecordedSuiteParsesBackToTheSameSuite) {
  const Suite s = small_suite();
  const Suite again = parse_suite(suite_input_json(s), "input");
  EXPECT_EQ(suite_fingerprint(again), suite_fingerprint(s));
  EXPECT_EQ(suite_json(again), suite_json(s));
}

TEST(Replay, AReportReplaysExactlyAndEveryRecordedSettingReachesTheRuns) {
  const Suite s = small_suite();
  const nlohmann::json report = testing::report_of(s, run_sweep(s, {}));
  const ReplayResult same = replay_report(report, "report", {}, {});
  EXPECT_TRUE(same.fingerprint_matches);
  EXPECT_EQ(same.compared, report["runs"].size());
  EXPECT_TRUE(same.differences.empty()) << same.differences.front().first;
  // A selection of runs.
  const ReplayResult some = replay_report(report, "report", {1, 4}, {});
  EXPECT_EQ(some.compared, 2U);
  EXPECT_THROW(replay_report(report, "report", {100000}, {}), UsageError);
  // Each setting, changed in the record, changes the replayed outcome: what is recorded is what runs.
  const auto differs = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json r = report;
    edit(r["suite"]["input"]);
    return !replay_report(r, "report", {}, {}).differences.empty();
  };
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["seed"] = 6; }));
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["planners"][0]["params"]["weight"] = "1"; }));
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["planners"][1]["expansion_budget"] = 20; }));
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["planners"][2]["ego"]["max_vel"] = "2"; }));
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["planners"][3]["params"]["range"] = "0.4"; }));
  EXPECT_TRUE(differs([](nlohmann::json& in) { in["worlds"][1]["inflate_m"] = 0.2; }));
}

TEST(Replay, AReportWithoutItsSuiteInputIsAnInputError) {
  nlohmann::json r = {
      {"kind", "benchmark"}, {"suite", nlohmann::json::object()}, {"runs", nlohmann::json::array()}};
  EXPECT_THROW(replay_suite(r, "old.json"), InputError);
}

}  // namespace
}  // namespace sarbench::eval
