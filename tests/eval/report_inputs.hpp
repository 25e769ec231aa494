#pragma once
// Test helper: a report built from a sweep's result, as `sarbench bench` builds it.

#include "sarbench/eval/report.hpp"

namespace sarbench::eval::testing {

inline nlohmann::json report_of(const Suite& s, const SweepResult& r, std::vector<Shard> shards = {{0, 1}}) {
  ReportInputs in;
  in.suite = suite_json(s);
  in.fingerprint = suite_fingerprint(s);
  in.worlds = r.worlds;
  in.runs = r.runs;
  in.runs_total = r.runs_total;
  in.shards = std::move(shards);
  in.provenance = {{"argv", {"test"}}, {"host", "h"}, {"date", "2026-01-01T00:00:00Z"}, {"cores", 2}};
  return build_report(std::move(in));
}

}  // namespace sarbench::eval::testing
