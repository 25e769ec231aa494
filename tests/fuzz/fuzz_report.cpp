// Benchmark reports and journals, read as `report merge` and `replay` read them; gate rules; work profiles.
#include "fuzz_support.hpp"
#include "sarbench/eval/gate.hpp"
#include "sarbench/eval/mission.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/eval/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string what = FUZZ_WHAT;
  const std::string path =
      sarbench::fuzz::write_input(data, size, what == "journal" ? "run.journal.jsonl" : "in.json");
  return sarbench::fuzz::run([&] {
    namespace eval = sarbench::eval;
    if (what == "report") {
      (void)eval::read_report_inputs(path);
    } else if (what == "journal") {
      (void)eval::read_journal(path);
    } else if (what == "gate_rules") {
      (void)eval::parse_gate_rules(eval::read_json_file(path), path);
    } else {
      eval::check_work_profile(eval::read_json_file(path), path);
    }
  });
}
