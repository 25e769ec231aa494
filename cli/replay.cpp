// sarbench replay: rerun a benchmark report (or some of its runs) from the report alone and compare every
// deterministic field of every run with its record; exit 1 listing the runs that differ.
#include <spdlog/spdlog.h>

#include <csignal>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/replay.hpp"
#include "sarbench/eval/report.hpp"

namespace sarbench::cli {
namespace {

std::vector<std::size_t> parse_runs(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t lo = 0, hi = 0;
    const auto dash = item.find('-');
    try {
      std::size_t used = 0;
      lo = std::stoull(item.substr(0, dash), &used);
      if (used != item.substr(0, dash).size()) throw std::invalid_argument(item);
      hi = lo;
      if (dash != std::string::npos) {
        hi = std::stoull(item.substr(dash + 1), &used);
        if (used != item.substr(dash + 1).size()) throw std::invalid_argument(item);
      }
    } catch (const std::logic_error&) {
      throw UsageError("--runs", "expected run indices and ranges like 17,203,40-49, got '" + item + "'");
    }
    if (hi < lo || hi - lo > 10000000) throw UsageError("--runs", "bad range '" + item + "'");
    for (std::size_t i = lo; i <= hi; ++i) out.push_back(i);
  }
  if (out.empty()) throw UsageError("--runs", "expected at least one run index");
  return out;
}

}  // namespace

void register_replay_command(CLI::App& app) {
  struct ReplayArgs {
    std::string report, runs, output;
    int jobs = 1;
  };
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Rerun a benchmark report's runs from the report alone (its recorded suite) and compare every "
      "deterministic field; exit 1 listing the runs that differ");
  cmd->add_option("report", a->report, "Benchmark report (sarbench bench -o, or report merge)")->required();
  cmd->add_option("--runs", a->runs, "Only these run indices, e.g. 17,203,40-49 (default: every run)");
  cmd->add_option("--jobs", a->jobs, "Worker threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("-o,--output", a->output, "Write the comparison (JSON) here instead of stdout");
  cmd->callback([a] {
    const std::vector<std::size_t> runs = a->runs.empty() ? std::vector<std::size_t>{} : parse_runs(a->runs);
    const nlohmann::json report = eval::read_report(a->report, nlohmann::json::object());
    eval::SweepOptions o;
    o.jobs = a->jobs;
    const eval::ReplayResult r = eval::replay_report(report, a->report, runs, o);
    if (!r.fingerprint_matches)
      spdlog::warn(
          "{}: the recorded suite parses to fingerprint {}, the report says {}: this sarbench's "
          "defaults differ from the one that made the report",
          a->report, r.fingerprint, report.value("suite_fingerprint", "?"));
    write_json(a->output, eval::replay_json(r));
    for (const auto& d : r.differences)
      spdlog::error(
          "run {} ({} / {}) differs: {}{}", d.run, d.world, d.config, d.first,
          d.fields.size() > 1 ? " (and " + std::to_string(d.fields.size() - 1) + " more fields)" : "");
    if (!r.differences.empty())
      throw Failure{kExitFailed, "replay",
                    std::to_string(r.differences.size()) + " of " + std::to_string(r.compared) +
                        " runs differ from the report"};
    spdlog::info("replay: {} runs identical to {} (timings aside)", r.compared, a->report);
  });
}

}  // namespace sarbench::cli
