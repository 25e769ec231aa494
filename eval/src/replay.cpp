#include "sarbench/eval/replay.hpp"

#include <algorithm>
#include <map>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/report.hpp"

namespace sarbench::eval {

Suite replay_suite(const nlohmann::json& report, const std::string& where) {
  if (!report.is_object() || !report.contains("suite") || !report["suite"].is_object() ||
      !report["suite"].contains("input"))
    throw InputError(where + ": suite.input",
                     "the report does not record its suite as input (made by an older sarbench, or not a "
                     "benchmark report): rerun its suite to get a replayable report");
  try {
    return parse_suite(report["suite"]["input"], where + ": suite.input");
  } catch (const UsageError& e) {
    throw InputError(where + ": suite.input: " + e.where(), e.what());
  }
}

ReplayResult replay_report(const nlohmann::json& report, const std::string& where,
                           std::vector<std::size_t> runs, SweepOptions options, const std::string& option) {
  const Suite suite = replay_suite(report, where);
  ReplayResult out;
  out.fingerprint = suite_fingerprint(suite);
  out.fingerprint_matches = report.value("suite_fingerprint", "") == out.fingerprint;
  if (!report.contains("runs") || !report["runs"].is_array())
    throw InputError(where + ": runs", "expected the report's array of runs");
  std::map<std::size_t, const nlohmann::json*> recorded;
  for (const auto& r : report["runs"]) {
    if (!r.is_object() || !r.contains("run") || !r["run"].is_number_unsigned())
      throw InputError(where + ": runs", "expected run records with a run index");
    recorded[r["run"].get<std::size_t>()] = &r;
  }
  std::sort(runs.begin(), runs.end());
  runs.erase(std::unique(runs.begin(), runs.end()), runs.end());
  for (const std::size_t i : runs)
    if (!recorded.count(i))
      throw UsageError(option, "run " + std::to_string(i) + " is not in the report (" +
                                   std::to_string(recorded.size()) + " runs)");
  if (runs.empty())
    for (const auto& [i, r] : recorded) runs.push_back(i);
  options.only_runs = runs;
  options.journal_path.clear();
  options.resume = false;
  options.shard = {};
  const SweepResult sr = run_sweep(suite, options);
  out.wall_seconds = sr.wall_seconds;
  out.interrupted = sr.interrupted;
  if (sr.interrupted) return out;
  std::map<std::size_t, const nlohmann::json*> again;
  for (const auto& r : sr.runs) again[r["run"].get<std::size_t>()] = &r;
  for (const std::size_t i : runs) {
    ++out.compared;
    const nlohmann::json before = strip_timings(*recorded[i]);
    const nlohmann::json after = again.count(i) ? strip_timings(*again[i]) : nlohmann::json(nullptr);
    if (before == after) continue;
    RunDifference d;
    d.run = i;
    d.config = recorded[i]->value("config", "");
    d.world = recorded[i]->value("world", "");
    for (const auto& op : nlohmann::json::diff(before, after)) {
      const std::string path = op.value("path", "");
      if (d.first.empty()) {
        const nlohmann::json::json_pointer ptr(path);
        const auto show = [&](const nlohmann::json& j) {
          return j.contains(ptr) ? j.at(ptr).dump() : std::string("(absent)");
        };
        d.first = path + ": " + show(before) + " -> " + show(after);
      }
      if (d.fields.size() < 8) d.fields.push_back(path);
    }
    out.differences.push_back(std::move(d));
  }
  return out;
}

nlohmann::json replay_json(const ReplayResult& r) {
  nlohmann::json diffs = nlohmann::json::array();
  for (const RunDifference& d : r.differences)
    diffs.push_back(
        {{"run", d.run}, {"world", d.world}, {"config", d.config}, {"fields", d.fields}, {"first", d.first}});
  return {{"kind", "replay"},
          {"compared", r.compared},
          {"identical", r.compared - r.differences.size()},
          {"differences", diffs},
          {"fingerprint_matches", r.fingerprint_matches},
          {"fingerprint", r.fingerprint},
          {"wall_seconds", r.wall_seconds}};
}

}  // namespace sarbench::eval
