// sarbench report: merge shards and journals, write Table II, export to Planner Arena / Google
// Benchmark formats, compare two reports.
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/export.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/report.hpp"

namespace sarbench::cli {
void register_report_command(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("report", "Work with benchmark reports: merge, table2, export, compare, diff");
  cmd->require_subcommand(1);

  struct MergeArgs {
    std::vector<std::string> inputs;
    std::string output;
    bool allow_partial = false;
  };
  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge =
      cmd->add_subcommand("merge", "Join shard reports and journals of one suite into one report");
  merge->add_option("inputs", m->inputs, "Reports (.json) and journals (.jsonl) of the same suite")
      ->required();
  merge->add_option("-o,--output", m->output, "Write the merged report here (atomically) instead of stdout");
  merge->add_flag("--allow-partial", m->allow_partial,
                  "Write the report even when runs are missing (matrix.complete false); without it an "
                  "incomplete sweep fails");
  merge->callback([m] {
    check_outputs({m->output});
    std::vector<std::string> warnings;
    eval::ReportInputs in = eval::merge_inputs(m->inputs, &warnings);
    for (const auto& w : warnings) spdlog::warn("{}", w);
    if (const std::string missing = eval::missing_runs(in); !missing.empty()) {
      if (!m->allow_partial)
        throw Failure{kExitFailed, "report merge",
                      missing +
                          ": finish those shards (bench --shard i/N --resume) and merge again, or give "
                          "--allow-partial"};
      spdlog::warn("{} (matrix.complete is false)", missing);
    }
    in.provenance = eval::provenance(process_argv());
    in.provenance["merged_from"] = m->inputs;
    write_json(m->output, eval::build_report(std::move(in)));
  });

  struct Table2Args {
    std::string input, output, csv;
  };
  auto t = std::make_shared<Table2Args>();
  CLI::App* table2 = cmd->add_subcommand(
      "table2", "Write the seed paper's Table II (Markdown, and CSV with --csv) from a report");
  table2->add_option("report", t->input, "Benchmark report or journal")->required();
  table2->add_option("-o,--output", t->output, "Markdown output (default stdout)");
  table2->add_option("--csv", t->csv, "Also write the CSV here");
  table2->callback([t] {
    check_outputs({t->output, t->csv});
    const nlohmann::json r = eval::read_report(t->input, eval::provenance(process_argv()));
    const std::string md = eval::table2_markdown(r);
    const std::string csv = eval::table2_csv(r);
    write_output(t->output, md);
    if (!t->csv.empty()) write_output(t->csv, csv);
  });

  struct ExportArgs {
    std::string input, plannerarena, gbench;
  };
  auto e = std::make_shared<ExportArgs>();
  CLI::App* exp =
      cmd->add_subcommand("export", "Export a report: Planner Arena SQLite database, Google Benchmark JSON");
  exp->add_option("report", e->input, "Benchmark report or journal")->required();
  exp->add_option("--plannerarena", e->plannerarena,
                  "SQLite database in OMPL's benchmark schema (Planner Arena)");
  exp->add_option("--gbench", e->gbench,
                  "Google Benchmark JSON (compare.py, github-action-benchmark, Bencher)");
  exp->callback([e] {
    if (e->plannerarena.empty() && e->gbench.empty())
      throw UsageError("report export", "give --plannerarena FILE and/or --gbench FILE");
    check_outputs({e->plannerarena, e->gbench});
    const nlohmann::json r = eval::read_report(e->input, eval::provenance(process_argv()));
    if (!e->plannerarena.empty()) eval::export_plannerarena(r, e->plannerarena);
    if (!e->gbench.empty()) write_json(e->gbench, eval::export_gbench(r));
  });

  struct CompareArgs {
    std::string a, b, output;
  };
  auto c = std::make_shared<CompareArgs>();
  CLI::App* cmp = cmd->add_subcommand("compare", "Side-by-side Markdown table of two reports");
  cmp->add_option("a", c->a, "First report")->required();
  cmp->add_option("b", c->b, "Second report")->required();
  cmp->add_option("-o,--output", c->output, "Markdown output (default stdout)");
  cmp->callback([c] {
    write_output(c->output, eval::compare_markdown(eval::read_report(c->a, eval::provenance(process_argv())),
                                                   eval::read_report(c->b, eval::provenance(process_argv())),
                                                   c->a, c->b));
  });

  struct DiffArgs {
    std::string a, b;
    std::size_t lines = 20;
  };
  auto d = std::make_shared<DiffArgs>();
  CLI::App* diff = cmd->add_subcommand(
      "diff", "Check that two reports agree in every deterministic field (timings and provenance aside)");
  diff->add_option("a", d->a, "First report or journal")->required();
  diff->add_option("b", d->b, "Second report or journal")->required();
  diff->add_option("--lines", d->lines, "Print at most this many differences")->capture_default_str();
  diff->callback([d] {
    const nlohmann::json prov = eval::provenance(process_argv());
    const eval::ReportDifferences r =
        eval::report_differences(eval::read_report(d->a, prov), eval::read_report(d->b, prov), d->lines);
    if (r.count == 0) {
      fmt::print("{} and {} agree in every deterministic field\n", d->a, d->b);
      return;
    }
    for (const auto& line : r.first) fmt::print("{}\n", line);
    if (r.count > r.first.size()) fmt::print("... and {} more\n", r.count - r.first.size());
    throw Failure{kExitFailed, "report diff",
                  std::to_string(r.count) + " differences between " + d->a + " (a) and " + d->b + " (b)"};
  });
}

}  // namespace sarbench::cli
