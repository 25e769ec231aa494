// Benchmark reports and journals (read, merged, tabled and gated); gate rules; work profiles.
#include "fuzz_support.hpp"
#include "sarbench/eval/export.hpp"
#include "sarbench/eval/gate.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/eval/sweep.hpp"
#include "sarbench/sim/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string what = FUZZ_WHAT;
  const std::string path =
      sarbench::fuzz::write_input(data, size, what == "journal" ? "run.journal.jsonl" : "in.json");
  return sarbench::fuzz::run([&] {
    namespace eval = sarbench::eval;
    if (what == "report") {  // read as merge, table2 and gate read it
      eval::ReportInputs in = eval::read_report_inputs(path);
      (void)eval::build_report(std::move(in));
      const nlohmann::json r = eval::read_report(path, nlohmann::json::object());
      (void)eval::table2_markdown(r);
      (void)eval::run_gate(r, r, eval::default_gate_rules());
    } else if (what == "journal") {
      (void)eval::read_journal(path);
    } else if (what == "gate_rules") {
      (void)eval::parse_gate_rules(eval::read_json_file(path), path);
    } else {
      sarbench::sim::check_work_profile(eval::read_json_file(path), path);
    }
  });
}
