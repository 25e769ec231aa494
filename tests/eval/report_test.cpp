// Reports: the schema (golden output), gates, and the exports.
#include "sarbench/eval/report.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/export.hpp"
#include "sarbench/eval/gate.hpp"
#include "sarbench/sim/mission.hpp"
#include "tests/eval/report_inputs.hpp"
#include "tests/test_support.hpp"

namespace sarbench::eval {
namespace {

namespace fs = std::filesystem;

Suite golden_suite() {
  return parse_suite(nlohmann::json::parse(R"({
    "name": "golden", "seed": 11,
    "worlds": [{"name": "maze", "source": "maze:cells_x=3,cells_y=3,cells_z=1,resolution=0.2", "queries": {"random": 3, "min_distance_m": 1}}],
    "planners": [{"planner": "astar"}, {"planner": "bidir_astar"}, {"label": "dijkstra-budget", "planner": "dijkstra"}],
    "expansion_budget": 400
  })"),
                     "golden");
}

nlohmann::json make_report(const Suite& s) {
  return testing::report_of(s, run_sweep(s, {}));
}

TEST(Report, SchemaMatchesTheGoldenOutput) {
  const nlohmann::json r = strip_timings(make_report(golden_suite()));
  const fs::path golden = fs::path(SARBENCH_SOURCE_DIR) / "tests/data/golden/bench_report.json";
  if (std::getenv("SARBENCH_UPDATE_GOLDEN")) {
    fs::create_directories(golden.parent_path());
    std::ofstream(golden) << r.dump(1) << "\n";
  }
  std::ifstream in(golden);
  ASSERT_TRUE(in) << golden << " is missing (run with SARBENCH_UPDATE_GOLDEN=1 to create it)";
  const nlohmann::json expected = nlohmann::json::parse(in);
  EXPECT_EQ(r, expected)
      << "the report changed; if on purpose, bump schema_version when the shape changed, document "
         "it in docs/reports.md and regenerate with SARBENCH_UPDATE_GOLDEN=1";
  // The keys readers rely on.
  for (const char* k : {"schema_version", "kind", "suite", "suite_fingerprint", "matrix", "worlds", "runs",
                        "summary", "ratios"})
    EXPECT_TRUE(r.contains(k)) << k;
  EXPECT_EQ(r["schema_version"], kReportSchemaVersion);
  const auto& run = r["runs"][0];
  for (const char* k : {"run", "world", "query", "config", "planner", "trial", "seed", "start", "goal",
                        "status", "success", "message", "metrics", "result"})
    EXPECT_TRUE(run.contains(k)) << k;
  const auto& s = r["summary"][0];
  for (const char* k :
       {"world", "config", "runs", "successes", "success_rate", "success_ci95", "statuses", "metrics"})
    EXPECT_TRUE(s.contains(k)) << k;
  for (const char* k : {"n", "median", "p5", "p95", "mean", "median_ci95"})
    EXPECT_TRUE(s["metrics"]["cost"].contains(k)) << k;
}

TEST(Report, ReadersNameTheMissingOrMistypedField) {
  const test::TempDir tmp;
  const nlohmann::json good = make_report(golden_suite());
  const auto error_of = [&](const nlohmann::json& r) -> std::string {
    std::ofstream(tmp.file("r.json")) << r.dump();
    try {
      read_report(tmp.file("r.json"), nlohmann::json::object());
      (void)read_report_inputs(tmp.file("r.json"));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error_of(good), "no error");
  // Each once reached a const operator[] on a missing key (undefined behaviour) or a type_error.
  const std::vector<std::pair<nlohmann::json::json_pointer, std::string>> cases = {
      {"/matrix/runs_total"_json_pointer, "matrix.runs_total: missing"},
      {"/runs/1/metrics"_json_pointer, "runs[1].metrics: missing"},
      {"/runs/0/status"_json_pointer, "runs[0].status: missing"},
      {"/suite/planners/2/label"_json_pointer, "suite.planners[2].label: missing"},
      {"/suite/ratios"_json_pointer, "suite.ratios: missing"},
      {"/suite/seed"_json_pointer, "suite.seed: missing"},
      {"/worlds/0/name"_json_pointer, "worlds[0].name: missing"},
      {"/suite/planners/0/optimizer"_json_pointer, "suite.planners[0].optimizer: missing"},
      {"/summary/1/success_ci95"_json_pointer, "summary[1].success_ci95: missing"},
      {"/summary/0/metrics/cost/n"_json_pointer, "summary[0].metrics.cost.n: missing"}};
  for (const auto& [pointer, what] : cases) {
    nlohmann::json r = good;
    r[pointer.parent_pointer()].erase(pointer.back());
    EXPECT_EQ(error_of(r), what) << pointer;
  }
  nlohmann::json r = good;
  r["runs"][2]["success"] = "yes";
  EXPECT_EQ(error_of(r), "runs[2].success: expected true or false");
  r = good;
  r["summary"][0] = "x";  // gate and export indexed it as an object
  EXPECT_EQ(error_of(r), "summary[0]: expected an object");
  r = good;
  r["matrix"]["shards"] = {{2, 2}};
  EXPECT_EQ(error_of(r), "matrix.shards[0]: expected [index, count] with index < count");
  r = good;
  r["runs"][0]["run"] = -1;
  EXPECT_EQ(error_of(r), "runs[0].run: expected a non-negative integer");
  // A report without provenance or shard list (the golden file) reads as one unsharded run.
  r = good;
  r.erase("provenance");
  r["matrix"].erase("shards");
  std::ofstream(tmp.file("old.json")) << r.dump();
  const nlohmann::json read = read_report(tmp.file("old.json"), nlohmann::json::object());
  EXPECT_EQ(read["provenance"], nlohmann::json::object());
  EXPECT_EQ(read["matrix"]["shards"], nlohmann::json::array({{0, 1}}));
  EXPECT_EQ(read_report_inputs(tmp.file("old.json")).shards.size(), 1u);
  EXPECT_FALSE(table2_markdown(read).empty());
}

TEST(Report, DeeplyNestedJsonIsRefusedBeforeParsing) {
  // A million levels inside a valid report overflowed the stack in report merge and replay.
  const test::TempDir tmp;
  nlohmann::json r = make_report(golden_suite());
  r["deep"] = "@";
  std::string text = r.dump();
  text.replace(text.find("\"@\""), 3, std::string(300, '[') + std::string(300, ']'));
  std::ofstream(tmp.file("deep.json")) << text;
  try {
    (void)read_report_inputs(tmp.file("deep.json"));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "JSON nested deeper than 256 levels");
  }
}

TEST(Report, FailuresAreRunsAndBudgetsAreRecorded) {
  const nlohmann::json r = make_report(golden_suite());
  int budget = 0;
  for (const auto& run : r["runs"]) {
    if (run["config"] != "dijkstra-budget") continue;
    if (run["status"] == "budget_exhausted") {
      ++budget;
      EXPECT_FALSE(run["success"].get<bool>());
    }
  }
  EXPECT_GT(budget, 0);
  for (const auto& s : r["summary"]) {
    if (s["config"] == "dijkstra-budget") {
      EXPECT_LT(s["success_rate"].get<double>(), 1.0);
    }
  }
}

TEST(Report, TimingKeys) {
  for (const char* k :
       {"time_s", "front_end_time_s", "wall_seconds", "load_seconds", "times_s", "expansions_per_second"})
    EXPECT_TRUE(is_timing_key(k)) << k;
  for (const char* k : {"duration_s", "time_limit_s", "cost", "knot_span_s", "mission_speed"})
    EXPECT_FALSE(is_timing_key(k)) << k;
  const nlohmann::json j = {
      {"a", 1}, {"time_s", 2}, {"x", {{{"metric", "plan_time_s"}}, {{"metric", "cost"}}}}};
  EXPECT_EQ(strip_timings(j), nlohmann::json({{"a", 1}, {"x", {{{"metric", "cost"}}}}}));
}

TEST(Gate, PassesOnItselfAndFailsOnARegression) {
  const nlohmann::json base = make_report(golden_suite());
  GateOutcome same = run_gate(base, base, default_gate_rules());
  EXPECT_TRUE(same.passed) << gate_table(same, true);
  EXPECT_GT(same.checks.size(), 5U);
  nlohmann::json worse = base;
  for (auto& s : worse["summary"]) {
    if (s["config"] != "astar") continue;
    s["metrics"]["expansions"]["median"] = s["metrics"]["expansions"]["median"].get<double>() * 1.5;
    s["success_rate"] = 0.5;
  }
  const GateOutcome bad = run_gate(base, worse, default_gate_rules());
  EXPECT_FALSE(bad.passed);
  const std::string table = gate_table(bad, true);
  EXPECT_NE(table.find("| maze | astar | expansions |"), std::string::npos) << table;
  EXPECT_NE(table.find("| maze | astar | success_rate |"), std::string::npos) << table;
  EXPECT_EQ(table.find("bidir_astar"), std::string::npos) << table;
  // An improvement passes (and says so).
  nlohmann::json better = base;
  for (auto& s : better["summary"])
    if (s["config"] == "astar") s["metrics"]["expansions"]["median"] = 1.0;
  const GateOutcome good = run_gate(base, better, default_gate_rules());
  EXPECT_TRUE(good.passed);
  EXPECT_NE(gate_table(good, false).find("improved"), std::string::npos);
  // A configuration missing from the current report fails.
  nlohmann::json missing = base;
  missing["summary"].erase(missing["summary"].begin());
  EXPECT_FALSE(run_gate(base, missing, default_gate_rules()).passed);
}

TEST(Gate, TimingsOnlyAsRatiosWithATolerance) {
  EXPECT_THROW(
      parse_gate_rules(nlohmann::json::parse(R"({"metrics": [{"metric": "time_s"}]})"), "rules.json"),
      InputError);
  EXPECT_THROW(parse_gate_rules(nlohmann::json::parse(R"({"metrics": [{"metric": "cost", "tolerance": 1}]})"),
                                "rules.json"),
               InputError);
  const GateRules rules = parse_gate_rules(nlohmann::json::parse(R"({"ratios": [
      {"numerator": "bidir_astar", "denominator": "astar", "metric": "time_s", "relative_tolerance": 0.5, "world": "maze"}]})"),
                                           "rules.json");
  const nlohmann::json base = make_report(golden_suite());
  // An injected slowdown: every bidir_astar run's time multiplied by f, the report rebuilt from its runs
  // (summaries and per-query ratios as sarbench makes them).
  const auto slowed = [&](double f) {
    ReportInputs in;
    in.suite = base["suite"];
    in.fingerprint = base["suite_fingerprint"].get<std::string>();
    in.worlds = base["worlds"];
    in.runs_total = base["matrix"]["runs_total"].get<std::size_t>();
    for (nlohmann::json r : base["runs"]) {
      if (r["config"] == "bidir_astar") r["metrics"]["time_s"] = r["metrics"]["time_s"].get<double>() * f;
      in.runs.push_back(r);
    }
    return build_report(std::move(in));
  };
  EXPECT_TRUE(run_gate(base, slowed(1.4), rules).passed);
  const GateOutcome twice = run_gate(base, slowed(2.0), rules);
  EXPECT_FALSE(twice.passed);
  EXPECT_TRUE(twice.metrics_passed);  // timing only: worth a repetition (sarbench gate exits 4)
  EXPECT_FALSE(twice.timing_passed);
  // Repetitions: each ratio counts its best, so one slow repetition passes, a slowdown in every one fails.
  EXPECT_TRUE(run_gate(base, std::vector<nlohmann::json>{slowed(2.0), slowed(1.0)}, rules).passed);
  EXPECT_FALSE(
      run_gate(base, std::vector<nlohmann::json>{slowed(2.0), slowed(2.1), slowed(1.9)}, rules).passed);
}

TEST(Export, PlannerArenaDatabaseHasOmplsTablesAndEveryRun) {
  const nlohmann::json r = make_report(golden_suite());
  const fs::path db_path = fs::temp_directory_path() / ("sarbench_pa_" + std::to_string(::getpid()) + ".db");
  export_plannerarena(r, db_path.string());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  const auto count = [&](const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
        << sql << ": " << sqlite3_errmsg(db);
    std::int64_t n = -1;
    if (sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return n;
  };
  for (const char* t : {"experiments", "plannerConfigs", "enums", "runs", "progress"})
    EXPECT_EQ(
        count(std::string("SELECT count(*) FROM sqlite_master WHERE type='table' AND name='") + t + "'"), 1)
        << t;
  EXPECT_EQ(count("SELECT count(*) FROM experiments"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM plannerConfigs"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM runs"), static_cast<std::int64_t>(r["runs"].size()));
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE solved = 1"),
            static_cast<std::int64_t>(
                std::count_if(r["runs"].begin(), r["runs"].end(),
                              [](const nlohmann::json& x) { return x["success"].get<bool>(); })));
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE time IS NULL"), 0);
  EXPECT_EQ(count("SELECT value FROM enums WHERE name='status' AND description='solved'"), 6);
  EXPECT_EQ(count("SELECT runcount FROM experiments"), 3);
  sqlite3_close(db);
  fs::remove(db_path);
  EXPECT_THROW(export_plannerarena(r, "/nonexistent-dir/x.db"), InputError);
}

// Run seeds are 64-bit unsigned: the database holds each one exactly (no top bit cleared).
TEST(Export, PlannerArenaKeepsEverySeedExactly) {
  nlohmann::json r = make_report(golden_suite());
  const std::uint64_t big = 0xfedcba9876543210ULL;
  r["runs"][0]["seed"] = big;
  const fs::path db_path =
      fs::temp_directory_path() / ("sarbench_seed_" + std::to_string(::getpid()) + ".db");
  export_plannerarena(r, db_path.string());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT seed FROM runs ORDER BY id", -1, &st, nullptr), SQLITE_OK);
  std::vector<std::string> seeds;
  while (sqlite3_step(st) == SQLITE_ROW)
    seeds.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  sqlite3_close(db);
  fs::remove(db_path);
  ASSERT_EQ(seeds.size(), r["runs"].size());
  EXPECT_EQ(seeds[0], std::to_string(big));
  for (std::size_t i = 0; i < seeds.size(); ++i)
    EXPECT_EQ(seeds[i], std::to_string(r["runs"][i]["seed"].get<std::uint64_t>()));
}

TEST(Export, GoogleBenchmarkJsonAndTable2) {
  const nlohmann::json r = make_report(golden_suite());
  const nlohmann::json g = export_gbench(r);
  ASSERT_TRUE(g.contains("context"));
  std::size_t iterations = 0, medians = 0;
  for (const auto& b : g["benchmarks"]) {
    EXPECT_EQ(b["time_unit"], "ms");
    iterations += b["run_type"] == "iteration";
    medians += b.value("aggregate_name", "") == "median";
  }
  EXPECT_EQ(iterations, r["runs"].size());
  EXPECT_EQ(medians, 3U);
  const std::string md = table2_markdown(r);
  EXPECT_NE(md.find("| astar |"), std::string::npos) << md;
  EXPECT_NE(md.find("Bidirectional A* / A*"), std::string::npos) << md;
  const std::string csv = table2_csv(r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 configurations
  EXPECT_NE(csv.find("maze,dijkstra-budget,dijkstra,,3,"), std::string::npos) << csv;
  const std::string cmp = compare_markdown(r, r, "a", "b");
  EXPECT_NE(cmp.find("| maze | astar |"), std::string::npos) << cmp;
}

// Table II names the missions' settings from the suite's mission block, in this schema's nested form and in
// the flat form of schema 3 reports (results/table2.json); it used to read only the flat one and failed with
// a JSON type error on nested blocks.
TEST(Export, Table2NamesTheMissionSettingsOfEverySchema) {
  nlohmann::json r = make_report(golden_suite());
  r["suite"]["planners"][0]["mode"] = "mission";
  sim::MissionOptions m;
  m.sensor = sim::sensor_preset(sim::SensorPreset::kEgo);
  m.sensor.ray_step_deg = 3;
  m.map_update = sim::MapUpdate::kOctomap;
  r["suite"]["mission"] = sim::to_json(m);
  EXPECT_NE(table2_markdown(r).find("sensor ego (3 degree rays), map update octomap, tracking ideal"),
            std::string::npos)
      << table2_markdown(r);
  r["suite"]["mission"] = {{"sensor", "fastplanner"}, {"ray_step_deg", 1.5}, {"latency", "zero"}};
  EXPECT_NE(
      table2_markdown(r).find("sensor fastplanner (1.5 degree rays), map update first_hit, tracking ideal, "
                              "guide line, compute latency zero."),
      std::string::npos)
      << table2_markdown(r);
  r["suite"]["mission"] = {{"sensor", 7}};
  EXPECT_THROW(table2_markdown(r), InputError);
}

}  // namespace
}  // namespace sarbench::eval
