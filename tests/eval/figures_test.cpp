#include "sarbench/eval/figures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/report.hpp"

// The tidy data each figure draws: every panel has data, in the unit its axis names. The fixtures are
// small reports under tests/data/reports (bench_missions.json: tests/data/suites/mission_tiny.json, one
// plan and one closed-loop mission configuration on the same queries).
namespace sarbench::eval {
namespace {

nlohmann::json report(const char* name) {
  return read_json_file(std::string(SARBENCH_SOURCE_DIR) + "/tests/data/reports/" + name);
}

const nlohmann::json& config(const nlohmann::json& fig, const std::string& label, const char* key) {
  for (const auto& c : fig[key])
    if (c["label"] == label) return c;
  throw std::runtime_error("no " + label);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Median of the run metric `key` over the successful runs of `label`.
double run_metric(const nlohmann::json& r, const std::string& label, const char* key) {
  std::vector<double> v;
  for (const auto& run : r["runs"])
    if (run["config"] == label && run["success"].get<bool>()) v.push_back(run["metrics"][key].get<double>());
  return median(v);
}

TEST(Figures, Table2MissionRowsDrawTheMissionsNotOnlyThePaper) {
  const nlohmann::json r = report("bench_missions.json");
  const auto figs = figure_data("table2", r, "bm", "bench_missions.json");
  ASSERT_EQ(figs.size(), 1U);
  const auto& mission = config(figs[0], "bidir_astar mission", "rows");
  const auto& plan = config(figs[0], "bidir_astar+ego", "rows");
  // The mission row has its duration, hover, planning and speed; the plan row its plan times.
  for (const char* k :
       {"mission_duration_s", "hover_before_motion_s", "wall_planning_seconds", "average_speed_mps"})
    EXPECT_TRUE(mission[k].is_object()) << k;
  EXPECT_TRUE(mission["plan_time_s"].is_null());
  EXPECT_TRUE(plan["plan_time_s"].is_object());
  EXPECT_TRUE(plan["mission_duration_s"].is_null());
  // Seconds and metres per second, as the axes say: a 3 m mission lasts seconds at about 1 m/s.
  const double duration = mission["mission_duration_s"]["median"].get<double>();
  EXPECT_GT(duration, 1.0);
  EXPECT_LT(duration, 20.0);
  EXPECT_GT(mission["average_speed_mps"]["median"].get<double>(), 0.1);
  EXPECT_LT(mission["average_speed_mps"]["median"].get<double>(), 5.0);
}

TEST(Figures, PlannersFigureGivesMissionsTheirPlanningTimeAndDuration) {
  const nlohmann::json r = report("bench_missions.json");
  const auto figs = figure_data("planners", r, "bm", "bench_missions.json");
  ASSERT_FALSE(figs.empty());
  const auto& mission = config(figs[0], "bidir_astar mission", "configs");
  const auto& plan = config(figs[0], "bidir_astar+ego", "configs");
  EXPECT_EQ(mission["mode"], "mission");
  EXPECT_EQ(plan["mode"], "plan");
  // Every panel has data for both configurations (the path-length panel was empty for missions).
  for (const auto* c : {&mission, &plan})
    for (const char* k : {"time_s", "length_m", "duration_s"})
      EXPECT_FALSE((*c)[k].empty()) << (*c)["label"] << " " << k;
  // A mission's planning panel is its planning time, not the simulator's wall time (seconds, was drawn
  // as "planning time (ms)").
  const double median_t = median(mission["time_s"].get<std::vector<double>>());
  EXPECT_DOUBLE_EQ(median_t, run_metric(r, "bidir_astar mission", "wall_planning_seconds"));
  EXPECT_LT(median_t, run_metric(r, "bidir_astar mission", "time_s"));
}

TEST(Figures, AFrontEndOnlyPlanDrawsItsPathAndRefusesProfiles) {
  const nlohmann::json r = report("plan_ego.json");
  nlohmann::json front_only = r;
  front_only["result"] = r["result"]["front_end"];  // what `plan` writes without --optimizer
  const auto figs = figure_data("trajectory", front_only, "p", "p.json");
  ASSERT_EQ(figs.size(), 1U);
  EXPECT_FALSE(figs[0]["path"].empty());
  EXPECT_TRUE(figs[0]["samples"].empty());
  EXPECT_THROW(figure_data("profiles", front_only, "p", "p.json"), InputError);
}

// The bidir-bound figure reads an analyze-bidir report: analysed queries only, each search's expansions.
TEST(Figures, BidirBoundPlotsAnalysedQueries) {
  const nlohmann::json r = nlohmann::json::parse(R"({"kind": "bidir_bound", "world": {"name": "w"},
    "options": {"planners": ["astar", "mm"]},
    "queries": [{"status": "computed", "forward_candidates": 40, "vertex_cover": 12,
                 "planners": {"astar": {"expansions": 50, "cost": 3.0}, "mm": {"expansions": 70, "cost": 3.0}}},
                {"status": "too_large"}]})");
  const auto figs = figure_data("bidir-bound", r, "bb", "bb.json");
  ASSERT_EQ(figs.size(), 1U);
  EXPECT_EQ(figs[0]["searches"], nlohmann::json({"mm"}));
  ASSERT_EQ(figs[0]["points"].size(), 1U);
  EXPECT_EQ(figs[0]["points"][0]["bound"], 12);
  EXPECT_EQ(figs[0]["points"][0]["mm"], 70);
  EXPECT_THROW(figure_data("bidir-bound", report("plan_ego.json"), "p", "p.json"), InputError);
}

}  // namespace
}  // namespace sarbench::eval
