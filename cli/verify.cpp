// sarbench verify: re-check every trajectory a report stores (bench --save-trajectories) against the
// original world, independently of the optimizer's verification; exit 1 when a verdict differs.
#include <spdlog/spdlog.h>

#include "common.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/eval/verify.hpp"

namespace sarbench::cli {

void register_verify_command(CLI::App& app) {
  struct VerifyArgs {
    std::string report, output;
    eval::VerifyOptions o;
  };
  auto a = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Re-check a report's stored trajectories (bench --save-trajectories) against the original world: "
      "collisions (inflated and raw occupancy), limits, start and goal; exit 1 on a disagreement");
  cmd->add_option("report", a->report, "Benchmark report with stored trajectories")->required();
  cmd->add_option("--step", a->o.step_m, "Arc length between samples, metres")->capture_default_str();
  cmd->add_option("-o,--output", a->output, "Write the checks (JSON) here instead of stdout");
  cmd->callback([a] {
    const nlohmann::json report = eval::read_report(a->report, nlohmann::json::object());
    const eval::VerifyResult r = eval::verify_report(report, a->report, a->o);
    write_json(a->output, eval::verify_json(r));
    for (const auto& c : r.checks) {
      if (!c.agrees)
        spdlog::error(
            "run {} ({} / {}): recorded {}, re-checked {} (inflated map {}, limits {}, ends {} / {} m)",
            c.run, c.world, c.config, c.recorded_status, c.verified_success ? "success" : "failure",
            c.dense.free_inflated ? "free" : "hit", c.dense.within_limits ? "met" : "exceeded",
            c.dense.start_offset_m, c.dense.goal_offset_m);
    }
    if (r.disagreements)
      throw Failure{kExitFailed, "verify",
                    std::to_string(r.disagreements) + " of " + std::to_string(r.compared) +
                        " trajectories disagree with the report"};
    spdlog::info("verify: {} trajectories re-checked every {} m, {} compared, all agree", r.checks.size(),
                 r.step_m, r.compared);
  });
}

}  // namespace sarbench::cli
