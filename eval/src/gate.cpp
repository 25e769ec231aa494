#include "sarbench/eval/gate.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/report.hpp"

namespace sarbench::eval {

namespace {

double summary_value(const nlohmann::json& s, const std::string& metric, bool* present) {
  *present = true;
  if (metric == "success_rate") return s["success_rate"].get<double>();
  if (!s["metrics"].contains(metric) || !s["metrics"][metric]["median"].is_number()) {
    *present = false;
    return std::nan("");
  }
  return s["metrics"][metric]["median"].get<double>();
}

std::string fmt(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

}  // namespace

GateRules default_gate_rules() {
  GateRules r;
  r.metrics.push_back({"success_rate", true, 0.0, 0.0});
  for (const char* m : {"cost", "length_m", "expansions", "iterations", "evaluations", "duration_s"})
    r.metrics.push_back({m, false, 0.0, 1e-9});
  return r;
}

GateRules parse_gate_rules(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected an object with metrics and ratios");
  for (const auto& [k, v] : j.items())
    if (k != "metrics" && k != "ratios" && k != "description")
      throw InputError(where + "." + k, "unknown key");
  GateRules r;
  const auto get_num = [&](const nlohmann::json& o, const char* key, double def, const std::string& path) {
    if (!o.contains(key)) return def;
    if (!o[key].is_number() || o[key].get<double>() < 0)
      throw InputError(path + "." + key, "expected a non-negative number");
    return o[key].get<double>();
  };
  if (j.contains("metrics")) {
    if (!j["metrics"].is_array()) throw InputError(where + ".metrics", "expected an array");
    for (std::size_t i = 0; i < j["metrics"].size(); ++i) {
      const auto& m = j["metrics"][i];
      const std::string path = where + ".metrics[" + std::to_string(i) + "]";
      if (!m.is_object() || !m.contains("metric") || !m["metric"].is_string())
        throw InputError(path, "expected {metric, direction, absolute_tolerance, relative_tolerance}");
      for (const auto& [k, v] : m.items())
        if (k != "metric" && k != "direction" && k != "absolute_tolerance" && k != "relative_tolerance")
          throw InputError(path + "." + k, "unknown key");
      GateMetricRule rule;
      rule.metric = m["metric"].get<std::string>();
      if (is_timing_key(rule.metric))
        throw InputError(path + ".metric",
                         "'" + rule.metric + "' is a timing: gate it as a ratio (ratios) instead");
      const std::string dir =
          m.value("direction", rule.metric == "success_rate" ? "higher_is_better" : "lower_is_better");
      if (dir != "higher_is_better" && dir != "lower_is_better")
        throw InputError(path + ".direction", "expected higher_is_better or lower_is_better");
      rule.higher_is_better = dir == "higher_is_better";
      rule.absolute_tolerance = get_num(m, "absolute_tolerance", 0.0, path);
      rule.relative_tolerance = get_num(m, "relative_tolerance", 0.0, path);
      r.metrics.push_back(rule);
    }
  }
  if (j.contains("ratios")) {
    if (!j["ratios"].is_array()) throw InputError(where + ".ratios", "expected an array");
    for (std::size_t i = 0; i < j["ratios"].size(); ++i) {
      const auto& m = j["ratios"][i];
      const std::string path = where + ".ratios[" + std::to_string(i) + "]";
      if (!m.is_object() || !m.contains("numerator") || !m.contains("denominator"))
        throw InputError(path, "expected {numerator, denominator, metric, relative_tolerance, world}");
      for (const auto& [k, v] : m.items())
        if (k != "numerator" && k != "denominator" && k != "metric" && k != "relative_tolerance" &&
            k != "world")
          throw InputError(path + "." + k, "unknown key");
      GateRatioRule rule;
      rule.numerator = m["numerator"].get<std::string>();
      rule.denominator = m["denominator"].get<std::string>();
      rule.metric = m.value("metric", "time_s");
      rule.world = m.value("world", "*");
      rule.relative_tolerance = get_num(m, "relative_tolerance", 1.0, path);
      r.ratios.push_back(rule);
    }
  }
  return r;
}

GateOutcome run_gate(const nlohmann::json& baseline, const nlohmann::json& current, const GateRules& rules) {
  return run_gate(baseline, std::vector<nlohmann::json>{current}, rules);
}

namespace {

// Every metric rule on every (world, configuration) of the baseline's summary.
void metric_checks(const nlohmann::json& baseline, const nlohmann::json& current, const GateRules& rules,
                   GateOutcome& out) {
  std::map<std::pair<std::string, std::string>, const nlohmann::json*> cur;
  for (const auto& s : current["summary"])
    cur[{s["world"].get<std::string>(), s["config"].get<std::string>()}] = &s;
  for (const auto& b : baseline["summary"]) {
    const std::string world = b["world"].get<std::string>(), config = b["config"].get<std::string>();
    const auto it = cur.find({world, config});
    for (const GateMetricRule& rule : rules.metrics) {
      GateCheck c{world, config, rule.metric, 0, 0, GateVerdict::kOk};
      bool have_b = false, have_c = false;
      c.baseline = summary_value(b, rule.metric, &have_b);
      if (!have_b) continue;  // the baseline has no such metric here: nothing to hold
      if (it == cur.end()) {
        c.verdict = GateVerdict::kMissing;
      } else {
        c.current = summary_value(*it->second, rule.metric, &have_c);
        const double tol = rule.absolute_tolerance + rule.relative_tolerance * std::abs(c.baseline);
        const double worse = rule.higher_is_better ? c.baseline - c.current : c.current - c.baseline;
        if (!have_c)
          c.verdict = GateVerdict::kMissing;
        else if (worse > tol)
          c.verdict = GateVerdict::kRegressed;
        else if (-worse > tol)
          c.verdict = GateVerdict::kImproved;
      }
      out.metrics_passed = out.metrics_passed && passes(c.verdict);
      out.passed = out.passed && passes(c.verdict);
      out.checks.push_back(c);
    }
  }
}

// A timing ratio: the median of the per-query ratios (both configurations timed on the same query, close
// together, so a change of machine load between them is rare), as the report's `ratios` give it; the ratio
// of the two medians where the report has no such entry.
double ratio_of(const nlohmann::json& report, const GateRatioRule& r, bool* found) {
  *found = false;
  if (report.contains("ratios") && report["ratios"].is_array())
    for (const auto& x : report["ratios"])
      if (x.value("world", "") == r.world && x.value("numerator", "") == r.numerator &&
          x.value("denominator", "") == r.denominator && x.value("metric", "") == r.metric &&
          x.contains("median") && x["median"].is_number()) {
        *found = true;
        return x["median"].get<double>();
      }
  const nlohmann::json *num = nullptr, *den = nullptr;
  for (const auto& s : report["summary"]) {
    if (s["world"] != r.world) continue;
    if (s["config"] == r.numerator) num = &s;
    if (s["config"] == r.denominator) den = &s;
  }
  if (!num || !den) return std::nan("");
  bool a = false, b = false;
  const double x = summary_value(*num, r.metric, &a), y = summary_value(*den, r.metric, &b);
  *found = a && b && y > 0;
  return *found ? x / y : std::nan("");
}

// Every ratio rule. Repetitions (several current reports of one build): the best of them counts, so a load
// spike during one repetition does not fail the gate, while a real slowdown shows in every repetition.
void ratio_checks(const nlohmann::json& baseline, const std::vector<nlohmann::json>& currents,
                  const GateRules& rules, GateOutcome& out) {
  for (const GateRatioRule& rule : rules.ratios) {
    GateCheck c{rule.world,      rule.numerator + "/" + rule.denominator, rule.metric + " ratio", 0, 0,
                GateVerdict::kOk};
    bool fb = false;
    c.baseline = ratio_of(baseline, rule, &fb);
    bool fc = false;
    c.current = std::nan("");
    for (const nlohmann::json& rep : currents) {
      bool f = false;
      const double v = ratio_of(rep, rule, &f);
      if (f && (!fc || v < c.current)) c.current = v;
      fc = fc || f;
    }
    c.repetitions = static_cast<int>(currents.size());
    if (!fb || !fc)
      c.verdict = GateVerdict::kMissing;
    else if (c.current > c.baseline * (1.0 + rule.relative_tolerance))
      c.verdict = GateVerdict::kRegressed;
    else if (c.current * (1.0 + rule.relative_tolerance) < c.baseline)
      c.verdict = GateVerdict::kImproved;
    out.timing_passed = out.timing_passed && passes(c.verdict);
    out.passed = out.passed && passes(c.verdict);
    out.checks.push_back(c);
  }
}

}  // namespace

GateOutcome run_gate(const nlohmann::json& baseline, const std::vector<nlohmann::json>& currents,
                     const GateRules& rules) {
  if (currents.empty()) throw UsageError("gate", "no current report");
  GateOutcome out;
  metric_checks(baseline, currents.front(), rules, out);
  ratio_checks(baseline, currents, rules, out);
  return out;
}

std::string gate_table(const GateOutcome& o, bool failures_only) {
  std::ostringstream os;
  os << "| world | configuration | check | baseline | current | verdict |\n|---|---|---|---|---|---|\n";
  for (const GateCheck& c : o.checks) {
    if (failures_only && passes(c.verdict)) continue;
    os << "| " << c.world << " | " << c.config << " | " << c.what << " | " << fmt(c.baseline) << " | "
       << (c.verdict == GateVerdict::kMissing && !std::isfinite(c.current) ? "-" : fmt(c.current)) << " | "
       << to_string(c.verdict) << " |\n";
  }
  return os.str();
}

}  // namespace sarbench::eval
