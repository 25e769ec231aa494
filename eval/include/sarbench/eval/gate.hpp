#pragma once
// Performance gates for CI: compare a current benchmark report with a baseline. Deterministic metrics
// (success rate, path cost, expansions, iterations, trajectory duration, ...) are compared per (world,
// configuration) within a stated tolerance; timings only as ratios between two configurations measured in
// the same report (absolute times on shared machines are noise), with a tolerance.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/core/choices.hpp"

namespace sarbench::eval {

struct GateMetricRule {
  std::string metric;  ///< success_rate, or a metric name of the summaries (its median is compared)
  bool higher_is_better = false;
  double absolute_tolerance = 0.0;
  double relative_tolerance = 0.0;  ///< of the baseline value
};

struct GateRatioRule {
  std::string numerator, denominator;  ///< configuration labels
  std::string metric = "time_s";
  double relative_tolerance = 1.0;  ///< the current ratio may exceed the baseline's by this share
  std::string world = "*";          ///< a world name, or * (pooled)
};

struct GateRules {
  std::vector<GateMetricRule> metrics;
  std::vector<GateRatioRule> ratios;
};

/// The default rules: success_rate (must not drop), and cost, length_m, expansions, iterations,
/// evaluations, duration_s medians (must not grow by more than 1e-9 relative); no timing ratios.
GateRules default_gate_rules();

/// Parses a rules file ({"metrics": [...], "ratios": [...]}); `where` names it in errors. Absolute
/// timings are refused as metrics (InputError).
GateRules parse_gate_rules(const nlohmann::json& j, const std::string& where);

/// A check's outcome: within tolerance, better or worse beyond it, or not measurable (absent from a report).
enum class GateVerdict { kOk, kImproved, kRegressed, kMissing };
inline constexpr Choices<GateVerdict, 4> kGateVerdicts{{{{GateVerdict::kOk, "ok"},
                                                         {GateVerdict::kImproved, "improved"},
                                                         {GateVerdict::kRegressed, "regressed"},
                                                         {GateVerdict::kMissing, "missing"}}}};
inline const char* to_string(GateVerdict v) {
  return kGateVerdicts.name(v);
}
/// Whether a verdict passes the gate (ok or improved).
inline bool passes(GateVerdict v) {
  return v == GateVerdict::kOk || v == GateVerdict::kImproved;
}

struct GateCheck {
  std::string world, config, what;  ///< what: the metric, or "num/den metric" for ratios
  double baseline = 0, current = 0;
  GateVerdict verdict = GateVerdict::kOk;
  int repetitions = 1;  ///< timing ratios: the current reports the best value was taken from
};

struct GateOutcome {
  std::vector<GateCheck> checks;
  bool passed = true;
  bool metrics_passed = true;  ///< the deterministic metrics
  bool timing_passed = true;   ///< the timing ratios (a failure there alone is worth a repetition)
};

GateOutcome run_gate(const nlohmann::json& baseline, const nlohmann::json& current, const GateRules& rules);
/// With repetitions of the current report (the same build, run again): deterministic metrics from the first,
/// each timing ratio the best over all of them. A ratio is the median of the per-query ratios (the report's
/// `ratios`), or the ratio of the medians where the report has none.
GateOutcome run_gate(const nlohmann::json& baseline, const std::vector<nlohmann::json>& currents,
                     const GateRules& rules);

/// A Markdown table of the checks (all of them, or only the failing ones with `failures_only`).
std::string gate_table(const GateOutcome& outcome, bool failures_only);

}  // namespace sarbench::eval
