#pragma once
// What a benchmark report turns into: the seed paper's Table II (Markdown and CSV), an SQLite database
// in OMPL's benchmark schema (Planner Arena), Google Benchmark JSON, and a side-by-side comparison.

#include <string>

#include <nlohmann/json.hpp>

namespace sarbench::eval {

/// The seed paper's Table II values (time s, speed m/s) for a front end registry name, if it has a row.
struct PaperRow {
  const char* name;
  double time_s;
  double speed_mps;
};
const PaperRow* paper_table2_row(const std::string& planner);

/// Markdown: per world (and pooled), each configuration's success rate (Wilson interval), front-end
/// search time, total planning time, trajectory duration, mean speed, mission times, and the paper's
/// values beside them; what each column measures; the bidirectional A* / A* ratios with intervals.
std::string table2_markdown(const nlohmann::json& report);
/// CSV, one row per (world, configuration), the same columns (times in seconds, medians).
std::string table2_csv(const nlohmann::json& report);

/// Writes `report` to an SQLite database at `path` in the schema OMPL 1.5's ompl_benchmark_statistics.py
/// produces (experiments, plannerConfigs, enums, runs, progress): one experiment per world, one
/// plannerConfig per configuration, one row of runs per run. Written to a temporary file and renamed.
/// Throws InputError on SQLite errors.
void export_plannerarena(const nlohmann::json& report, const std::string& path);

/// Google Benchmark JSON (context + benchmarks): per (world, configuration) one iteration entry per run
/// (real_time = the run's time_s in ms) and median/mean aggregates, with success and expansions counters;
/// readable by compare.py, github-action-benchmark and Bencher.
nlohmann::json export_gbench(const nlohmann::json& report);

/// Markdown table of two reports side by side, per (world, configuration) present in either.
std::string compare_markdown(const nlohmann::json& a, const nlohmann::json& b, const std::string& name_a,
                             const std::string& name_b);

}  // namespace sarbench::eval
