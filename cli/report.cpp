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
  CLI::App* cmd = app.add_subcommand("report", "Work with benchmark reports: merge, table2, export, compare");
  cmd->require_subcommand(1);

  struct MergeArgs {
    std::vector<std::string> inputs;
    std::string output;
  };
  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge =
      cmd->add_subcommand("merge", "Join shard reports and journals of one suite into one report");
  merge->add_option("inputs", m->inputs, "Reports (.json) and journals (.jsonl) of the same suite")
      ->required();
  merge->add_option("-o,--output", m->output, "Write the merged report here (atomically) instead of stdout");
  merge->callback([m] {
    std::vector<std::string> warnings;
    eval::ReportInputs in = eval::merge_inputs(m->inputs, &warnings);
    for (const auto& w : warnings) spdlog::warn("{}", w);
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
}

}  // namespace sarbench::cli
