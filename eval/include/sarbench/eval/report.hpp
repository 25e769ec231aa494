#pragma once
// Benchmark reports (kind "benchmark", schema_version 2; docs/reports.md): built from the run records
// alone, so that a sweep, its shards merged, and a resumed journal give the same report apart from
// timings and provenance.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/sweep.hpp"

namespace sarbench::eval {

// 3: suite.input (replay), endpoint offsets; 4: suite.mission holds every mission option (sim::to_json)
inline constexpr int kReportSchemaVersion = 4;

/// Everything a report is built from.
struct ReportInputs {
  nlohmann::json suite;  ///< suite_json(...)
  std::string fingerprint;
  nlohmann::json worlds = nlohmann::json::object();  ///< name -> info
  std::vector<nlohmann::json> runs;                  ///< records, any order (sorted by run index here)
  std::size_t runs_total = 0;
  std::vector<Shard> shards;  ///< the shards the runs come from
  nlohmann::json provenance;
  double wall_seconds = 0;
};

/// {schema_version, kind, provenance, suite, suite_fingerprint, matrix, worlds, wall_seconds, runs,
///  summary, ratios}.
nlohmann::json build_report(ReportInputs in);

/// Summaries per (world, configuration), and pooled over worlds (world "*"): runs, successes,
/// success_rate, success_ci95 (Wilson), statuses, matched_reference, and for every metric over the
/// successful runs {n, median, p5, p95, mean, min, max, median_ci95 (seeded bootstrap)}.
nlohmann::json summarize_runs(const nlohmann::json& suite, const std::vector<nlohmann::json>& runs);

/// Per-query ratios (numerator metric / denominator metric over the runs both configurations succeeded
/// on, matched by world, query and trial): pairs, median, geometric_mean, p5, p95, median_ci95; per world
/// and pooled ("*"). Every configuration against the first in time_s and expansions, plus the suite's.
nlohmann::json summarize_ratios(const nlohmann::json& suite, const std::vector<nlohmann::json>& runs);

/// Reads a report (.json) or a journal (.jsonl) as report inputs. Throws InputError.
ReportInputs read_report_inputs(const std::string& path);

/// Reads a benchmark report (kind and schema_version checked), or builds one from a journal (with
/// `provenance`). Throws InputError.
nlohmann::json read_report(const std::string& path, const nlohmann::json& provenance);

/// Joins reports and journals of one suite (same fingerprint) into one report's inputs; a run present
/// twice is kept once. Throws InputError when fingerprints differ or a run index has two different keys.
ReportInputs merge_inputs(const std::vector<std::string>& paths, std::vector<std::string>* warnings);

/// What `in` lacks of its sweep, in one line, or "" when every run is present: the count, and per shard
/// (when the inputs name one shard count N) how many of its runs are there, e.g. "103 of 410 runs are
/// missing: shard 1/4 has 50 of 103, shard 3/4 none".
std::string missing_runs(const ReportInputs& in);

/// True for the keys that hold wall-clock measurements (docs/reports.md: "time_s", "*_time_s", "*seconds",
/// "times_s", "*per_second", "peak_rss_bytes"): what differs between two runs of the same suite.
bool is_timing_key(const std::string& key);

/// The report without timings, provenance or anything else that differs between identical sweeps
/// (ratios of timing metrics included): two reports of the same suite compare equal after this.
nlohmann::json strip_timings(const nlohmann::json& report);

/// Where two reports differ once stripped of timings (strip_timings): `count` differences (JSON Patch
/// operations from a to b), the first `max_lines` of them as "PATH: A vs B", "PATH: only in a" or
/// "PATH: only in b".
struct ReportDifferences {
  std::size_t count = 0;
  std::vector<std::string> first;
};
ReportDifferences report_differences(const nlohmann::json& a, const nlohmann::json& b, std::size_t max_lines);

/// Reads a JSON file; throws InputError naming it.
nlohmann::json read_json_file(const std::string& path);

}  // namespace sarbench::eval
