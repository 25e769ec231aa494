// sarbench gate: fail (exit 1) when a current report regressed against a baseline.
#include <spdlog/spdlog.h>

#include <iostream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/gate.hpp"
#include "sarbench/eval/report.hpp"

namespace sarbench::cli {

void register_gate_command(CLI::App& app) {
  struct GateArgs {
    std::string baseline, rules;
    std::vector<std::string> current;
    bool all = false;
  };
  auto a = std::make_shared<GateArgs>();
  CLI::App* cmd = app.add_subcommand("gate",
                                     "Compare a report with a baseline: deterministic metrics within "
                                     "tolerances, timings only as ratios; exit 1 on a regression");
  cmd->add_option("--baseline", a->baseline, "Baseline benchmark report")->required();
  cmd->add_option("--current", a->current,
                  "Current benchmark report; repeat it for repetitions of the same build (each timing ratio "
                  "then counts its best repetition)")
      ->required();
  cmd->add_option("--rules", a->rules,
                  "Rules file (JSON; docs/reports.md \"Gates\"); default: deterministic metrics only");
  cmd->add_flag("--all", a->all, "Print every check, not only the failing ones");
  cmd->callback([a] {
    const nlohmann::json none = nlohmann::json::object();
    const nlohmann::json b = eval::read_report(a->baseline, none);
    std::vector<nlohmann::json> currents;
    for (const std::string& path : a->current) currents.push_back(eval::read_report(path, none));
    const nlohmann::json& c = currents.front();
    const eval::GateRules rules = a->rules.empty()
                                      ? eval::default_gate_rules()
                                      : eval::parse_gate_rules(eval::read_json_file(a->rules), a->rules);
    if (b.value("suite_fingerprint", "") != c.value("suite_fingerprint", ""))
      spdlog::warn("the reports come from different suites (fingerprints {} and {})",
                   b.value("suite_fingerprint", "?"), c.value("suite_fingerprint", "?"));
    for (std::size_t i = 1; i < currents.size(); ++i)
      if (currents[i].value("suite_fingerprint", "") != c.value("suite_fingerprint", ""))
        throw UsageError("--current " + a->current[i],
                         "a repetition of another suite than the first --current");
    const eval::GateOutcome o = eval::run_gate(b, currents, rules);
    std::size_t bad = 0;
    for (const auto& ch : o.checks) bad += !eval::passes(ch.verdict);
    if (!o.passed || a->all) std::cout << eval::gate_table(o, !a->all);
    std::cout << (o.passed ? "gate passed: " : "gate FAILED: ") << o.checks.size() << " checks, " << bad
              << " regressed or missing\n";
    if (!o.passed)
      throw Failure{o.metrics_passed ? kExitTimingOnly : kExitFailed, "gate",
                    std::to_string(bad) + " check(s) regressed or missing (table on stdout)" +
                        (o.metrics_passed ? "; timing ratios only (exit 4: repeat the run to confirm)" : "")};
  });
}

}  // namespace sarbench::cli
