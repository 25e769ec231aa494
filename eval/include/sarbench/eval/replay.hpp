#pragma once
// Replaying a benchmark report from the report alone: its suite.input is parsed back into the suite that
// ran, the selected runs are run again, and every deterministic field of each run (all but the timing
// keys, see is_timing_key) is compared with the record.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/sweep.hpp"

namespace sarbench::eval {

/// One run whose replay differs from its record.
struct RunDifference {
  std::size_t run = 0;
  std::string config, world;
  std::vector<std::string> fields;  ///< JSON pointers of the differing fields (at most 8)
  std::string first;                ///< the first difference, "pointer: recorded -> replayed"
};

struct ReplayResult {
  std::size_t compared = 0;
  std::vector<RunDifference> differences;
  bool fingerprint_matches = true;  ///< suite.input parses back to a suite with the recorded fingerprint
  std::string fingerprint;          ///< the re-parsed suite's
  double wall_seconds = 0;
  bool interrupted = false;  ///< options.stop was set: nothing was compared
};

/// The suite a benchmark report ran (from its suite.input). Throws InputError naming `where` when the
/// report has none (made before sarbench recorded it) or it does not parse.
Suite replay_suite(const nlohmann::json& report, const std::string& where);

/// Runs the report's runs again (all, or `runs`: run indices present in the report; others are a
/// UsageError naming `option`) with `options` (jobs, progress, stop) and compares them with the records.
ReplayResult replay_report(const nlohmann::json& report, const std::string& where,
                           std::vector<std::size_t> runs, SweepOptions options,
                           const std::string& option = "--runs");

/// {"kind": "replay", "compared", "differences": [...], "fingerprint_matches", ...}.
nlohmann::json replay_json(const ReplayResult& r);

}  // namespace sarbench::eval
