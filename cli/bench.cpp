// sarbench bench: run a suite (a file, the built-in Table II suite, or one world from flags); every run
// is recorded, runs stream to a journal, shards and resumes join into one report.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/export.hpp"
#include "sarbench/eval/provenance.hpp"
#include "sarbench/eval/report.hpp"
#include "sarbench/eval/suite.hpp"
#include "sarbench/eval/sweep.hpp"

namespace sarbench::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int sig) {
  g_stop.store(true);
  std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

struct BenchArgs {
  std::string suite;    // file, or builtin:NAME
  std::string configs;  // comma-separated labels: run only these configurations of the suite
  bool print_suite = false;
  // One-off runs (one world from flags).
  WorldOptions world;
  QueryOptions queries;
  std::string planners = "astar,bidir_astar,dijkstra", ratio_baseline;
  std::vector<std::string> params;
  std::string optimizer = "none", init = "frontend", segment_search;
  bool mission = false;
  // Suite overrides and the run.
  std::uint64_t seed = 1;
  int trials = 1;
  double time_limit_s = 10.0;
  std::int64_t budget = -1;
  double snap_m = 0.0;
  bool save_paths = false, save_trajectories = false;
  int jobs = 1;
  std::string shard, journal, output, table2;
  bool resume = false, no_progress = false;
};

// Progress on stderr: a live line on a terminal, a plain line every 10 s otherwise.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(::isatty(2) != 0), t0_(Clock::now()) {}
  void operator()(const eval::SweepProgress& p) {
    if (!enabled_) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0_).count();
    const bool last = p.done == p.total;
    if (!started_) {  // resumed runs took no time here
      started_ = true;
      done_ = p.done;
    }
    if (p.done > done_) {  // a run finished: the time since the last one goes to its kind
      (p.finished_mission ? mission_ : plan_).add(el - event_, p.done - done_);
      done_ = p.done;
    }
    event_ = el;
    if (!last && el - last_ < (tty_ ? 0.2 : 10.0)) return;
    if (last && printed_last_) return;
    printed_last_ = last;
    last_ = el;
    const std::size_t here = p.done - p.resumed;
    const double rate = el > 0 ? static_cast<double>(here) / el : 0.0;
    const std::string eta = eta_text(p);
    const int width = 24;
    const int filled = p.total ? static_cast<int>(width * p.done / p.total) : width;
    std::string bar = tty_ ? "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " : "";
    std::fprintf(stderr, "%sbench: %s%zu/%zu runs (%.1f %%%s), %s, %.1f runs/s, %s%s", tty_ ? "\r\033[K" : "",
                 bar.c_str(), p.done, p.total,
                 100.0 * static_cast<double>(p.done) / static_cast<double>(std::max<std::size_t>(1, p.total)),
                 p.resumed ? (", " + std::to_string(p.resumed) + " resumed").c_str() : "", p.world.c_str(),
                 rate, eta.c_str(), tty_ && !last ? "" : "\n");
  }

 private:
  /// Seconds per run of one kind (plans, missions), from the time between finished runs.
  struct Cost {
    double seconds = 0;
    std::size_t runs = 0;
    void add(double s, std::size_t n) {
      seconds += s;
      runs += n;
    }
    double per_run() const { return runs ? seconds / static_cast<double>(runs) : 0.0; }
  };

  // The ETA prices the plans and the missions left at their own rates (a mission costs seconds, a plan
  // milliseconds); missions not yet timed are said to be left out.
  std::string eta_text(const eval::SweepProgress& p) const {
    const std::size_t left = p.total - p.done, missions = std::min(p.missions_left, left);
    const double eta = static_cast<double>(left - missions) * plan_.per_run() +
                       static_cast<double>(missions) * mission_.per_run();
    std::string text = fmt::format("ETA {:.0f} s", eta);
    if (missions > 0 && mission_.runs == 0) text += fmt::format(" + {} missions not yet timed", missions);
    return text;
  }

  using Clock = std::chrono::steady_clock;
  bool enabled_, tty_;
  Clock::time_point t0_;
  double last_ = -1e9, event_ = 0;
  bool printed_last_ = false, started_ = false;
  std::size_t done_ = 0;
  Cost plan_, mission_;
};

eval::Suite suite_from_flags(const BenchArgs& a) {
  eval::Suite s;
  s.name = "bench";
  eval::WorldSpec w = a.world.spec();
  w.name = std::filesystem::path(w.source).filename().string();
  w.inflation();  // validates --kernel and --unknown before anything runs
  w.unknown_policy();
  w.queries = a.queries.spec("bench");
  s.worlds.push_back(w);
  const eval::OptimizerKind optimizer =
      a.mission ? eval::OptimizerKind::kEgo : eval::kOptimizerKinds.parse(a.optimizer, "--optimizer");
  std::vector<std::string> ego_settings;
  for (const std::string& p : a.params) {
    const std::string prefix = p.substr(0, p.find('.'));
    if (prefix == "ego") {
      if (a.optimizer != "ego" && !a.mission)
        throw UsageError("--param " + p, "ego.* parameters need --optimizer ego (or --mission)");
      ego_settings.push_back(p);
    }
  }
  for (const std::string& name : split(a.planners)) {
    eval::PlannerConfig c;
    c.name = c.label = name;
    for (const std::string& p : a.params)
      if (p.rfind(name + ".", 0) == 0) c.settings.push_back(p);
    c.optimizer = optimizer;
    if (a.mission) c.mode = eval::RunMode::kMission;
    if (c.ego()) {
      c.init = eval::kEgoInits.parse(a.init, "--init");
      c.ego_settings = ego_settings;
      c.segment_search = a.segment_search;
    }
    eval::validate_config(c);
    s.configs.push_back(c);
  }
  for (const std::string& p : a.params) {
    const std::string prefix = p.substr(0, p.find('.'));
    bool used = prefix == "ego";
    for (const auto& c : s.configs) used = used || c.name == prefix;
    if (!used) throw UsageError("--param " + p, "names no planner of --planners");
  }
  if (!a.ratio_baseline.empty()) {
    bool found = false;
    for (const auto& c : s.configs) found = found || c.label == a.ratio_baseline;
    if (!found) throw UsageError("--ratio-baseline", "'" + a.ratio_baseline + "' is not one of --planners");
    for (const auto& c : s.configs)
      if (c.label != a.ratio_baseline)
        for (const char* m : {"time_s", "expansions", "length_m"})
          s.ratios.push_back({c.label, a.ratio_baseline, m});
  }
  return s;
}

/// --shard, or one unsharded run. Inside a Slurm array task the shard is not guessed from the array's
/// variables: a resubmitted index or a stepped array (--array=1, --array=0-6:2) would give the wrong count.
eval::Shard shard_of(const BenchArgs& a) {
  if (!a.shard.empty()) return eval::parse_shard(a.shard, "--shard");
  if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID"))
    spdlog::warn(
        "SLURM_ARRAY_TASK_ID is {} but --shard is not given: this task runs the whole suite (give --shard "
        "$SLURM_ARRAY_TASK_ID/N, as examples/slurm_sweep.sh does)",
        id);
  return {};
}

/// The CSV twin of the --table2 Markdown file: same folder and stem.
std::string table2_csv_path(const std::string& table2) {
  const std::filesystem::path p(table2);
  return (p.parent_path() / (p.stem().string() + ".csv")).string();
}

/// A duration for the log: milliseconds below a second, seconds above ("0.412 ms", "2.13 s").
std::string readable_seconds(double s) {
  return s < 1 ? fmt::format("{:.3g} ms", 1e3 * s) : fmt::format("{:.3g} s", s);
}

void log_summary(const nlohmann::json& report) {
  for (const auto& s : report["summary"]) {
    const auto& m = s["metrics"];
    const auto median = [&](const char* k) {
      return m.contains(k) && m[k]["median"].is_number() ? readable_seconds(m[k]["median"].get<double>())
                                                         : std::string("-");
    };
    // A mission's time_s is the simulator's wall time; its flight time is the simulated mission duration.
    const bool mission = m.contains("mission_duration_s") && m.contains("simulation_wall_seconds");
    const std::string times = mission ? "median mission duration " + median("mission_duration_s") +
                                            " (simulated in " + median("simulation_wall_seconds") + ")"
                                      : "median time " + median("time_s") +
                                            (m.contains("front_end_time_s") && !s["optimizer"].is_null()
                                                 ? ", front end " + median("front_end_time_s")
                                                 : "");
    spdlog::info(
        "{} / {}: {}/{} succeeded, {}{}", s["world"].get<std::string>(), s["config"].get<std::string>(),
        s["successes"].get<std::int64_t>(), s["runs"].get<std::int64_t>(), times,
        s.contains("matched_reference")
            ? fmt::format(", {:.4f} matched the reference cost", s["matched_reference"].get<double>())
            : std::string());
  }
}

// The suite: from the flags (one-off), the built-in one, or a file, with the command line's overrides;
// `text` is the built-in suite's text while it still describes the suite.
eval::Suite bench_suite(BenchArgs& a, CLI::App& cmd, std::string& suite_text) {
  const bool one_off = !a.world.world.empty();
  if (one_off && !a.suite.empty()) throw UsageError("bench", "give a SUITE or --world, not both");
  eval::Suite suite;
  if (one_off) {
    // Missions fly a vehicle of known radius: without --inflate its map is inflated by that radius (as
    // sarbench mission does), not by 0.
    if (a.mission && cmd.count("--inflate") == 0) a.world.inflate_m = sim::MissionOptions{}.radius_m;
    suite = suite_from_flags(a);
  } else if (a.suite.empty() || a.suite.rfind("builtin:", 0) == 0) {
    const std::string name = a.suite.empty() ? "table2" : a.suite.substr(8);
    suite_text = eval::builtin_suite_text(name);
    suite = eval::builtin_suite(name);
  } else {
    suite = eval::load_suite_file(a.suite);
  }
  // Command-line overrides of the suite (one-off runs take them all from the flags).
  if (one_off || cmd.count("--seed")) suite.seed = a.seed;
  if (one_off || cmd.count("--trials")) suite.trials = a.trials;
  if (one_off || cmd.count("--time-limit")) suite.run.time_limit_s = a.time_limit_s;
  if (one_off || cmd.count("--budget")) suite.run.expansion_budget = a.budget;
  if (one_off || cmd.count("--snap-radius")) suite.run.snap_radius_m = a.snap_m;
  if (a.save_paths) suite.run.save_paths = true;
  if (a.save_trajectories) suite.run.save_trajectories = true;
  if (!a.configs.empty()) {
    if (one_off)
      throw UsageError("--configs", "selects configurations of a suite; with --world use --planners");
    suite = eval::select_configs(std::move(suite), split(a.configs), "--configs");
    suite_text.clear();  // the embedded text no longer describes the suite run
  }
  return suite;
}

// The report of a finished sweep: the suite, its worlds and runs, this shard, the provenance.
nlohmann::json bench_report(const eval::Suite& suite, const eval::SweepResult& r,
                            const eval::SweepOptions& so, int jobs) {
  eval::ReportInputs in;
  in.suite = eval::suite_json(suite);
  in.fingerprint = eval::suite_fingerprint(suite);
  in.worlds = r.worlds;
  in.runs = r.runs;
  in.runs_total = r.runs_total;
  in.shards.push_back(so.shard);
  in.provenance = eval::provenance(process_argv());
  in.provenance["jobs"] = jobs;
  in.wall_seconds = r.wall_seconds;
  return eval::build_report(std::move(in));
}

// Runs the sweep with SIGINT and SIGTERM stopping it between runs. A journal this run starts is removed
// again when the run ends in an input or usage error (a world that does not load, a bad query file): left
// behind, it would make the corrected rerun refuse to start.
eval::SweepResult sweep_with_signals(const eval::Suite& suite, eval::SweepOptions& so) {
  so.stop = &g_stop;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  const bool new_journal = !so.journal_path.empty() && !std::filesystem::exists(so.journal_path);
  try {
    eval::SweepResult r = eval::run_sweep(suite, so);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    return r;
  } catch (const InputError&) {
    if (new_journal) std::filesystem::remove(so.journal_path);
    throw;
  } catch (const UsageError&) {
    if (new_journal) std::filesystem::remove(so.journal_path);
    throw;
  }
}

int run_bench(BenchArgs& a, CLI::App& cmd) {
  std::string suite_text;
  const eval::Suite suite = bench_suite(a, cmd, suite_text);
  if (a.print_suite) {
    write_output(a.output, suite_text.empty() ? eval::dump_report(eval::suite_json(suite)) : suite_text);
    return kExitOk;
  }
  eval::SweepOptions so;
  so.jobs = a.jobs;
  so.shard = shard_of(a);
  so.resume = a.resume;
  const bool default_journal = a.journal.empty() && !a.output.empty() && a.output != "-";
  so.journal_path = default_journal ? a.output + ".journal.jsonl" : a.journal;
  if (a.resume && so.journal_path.empty())
    throw UsageError("--resume", "needs --journal or -o (the journal is OUT.journal.jsonl)");
  // Every output is checked before the first run: a bad --table2 must not be found after an hour's sweep.
  const std::string table2_csv = a.table2.empty() ? std::string() : table2_csv_path(a.table2);
  check_outputs({a.output, a.table2, table2_csv, so.journal_path});
  Progress progress(!a.no_progress);
  so.progress = [&](const eval::SweepProgress& p) { progress(p); };
  const eval::SweepResult r = sweep_with_signals(suite, so);
  if (r.interrupted) {
    throw Failure{130, "bench",
                  "interrupted after " + std::to_string(r.runs.size()) + " of " +
                      std::to_string(r.runs_in_shard) + " runs" +
                      (so.journal_path.empty()
                           ? " (no journal: give -o or --journal to resume)"
                           : "; the journal " + so.journal_path + " is consistent: rerun with --resume")};
  }
  if (r.resumed > 0)
    spdlog::info("{} of {} runs came from the journal {}", r.resumed, r.runs_in_shard, so.journal_path);
  const nlohmann::json report = bench_report(suite, r, so, a.jobs);
  write_json(a.output, report);
  if (!a.table2.empty()) {
    write_output(a.table2, eval::table2_markdown(report));
    write_output(table2_csv, eval::table2_csv(report));
  }
  if (default_journal) std::filesystem::remove(so.journal_path);  // the report holds every run now
  log_summary(report);
  return kExitOk;
}

}  // namespace

void register_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench",
                                     "Run a benchmark suite (default: the built-in Table II suite) or one "
                                     "world from flags; every run is recorded");
  cmd->add_option("suite", a->suite, "Suite file (JSON, comments allowed; docs/suites.md) or builtin:table2");
  cmd->add_flag("--print-suite", a->print_suite, "Print the suite (the built-in one as embedded) and exit");
  cmd->add_option(
      "--configs", a->configs,
      "Run only these configurations of the suite (comma-separated labels; e.g. grid front ends and "
      "OMPL ones in separate processes)");
  cmd->add_option("--jobs", a->jobs, "Worker threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", a->shard,
                  "Run slice i/N of the run matrix (runs with index % N == i); in a Slurm array: --shard "
                  "$SLURM_ARRAY_TASK_ID/N");
  cmd->add_option("--journal", a->journal,
                  "Stream finished runs to this JSON Lines file (default with -o: OUT.journal.jsonl, removed "
                  "when the report is written)");
  cmd->add_flag("--resume", a->resume,
                "Continue the journal of an interrupted sweep: completed runs are not repeated");
  cmd->add_option("-o,--output", a->output, "Write the JSON report here (atomically) instead of stdout");
  cmd->add_option("--table2", a->table2,
                  "Also write the Table II Markdown here (and the CSV beside it, .csv)");
  cmd->add_flag("--no-progress", a->no_progress, "No progress on stderr");
  cmd->add_option(
         "--seed", a->seed,
         "Suite seed (random queries, query samples and every run's seed); when given, overrides the "
         "suite's (a suite file's own seed wins over this default)")
      ->capture_default_str();
  cmd->add_option("--trials", a->trials, "Trials per query and planner; when given, overrides the suite's")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-limit", a->time_limit_s,
                  "Per-run wall-clock limit, seconds; when given, overrides the suite's")
      ->capture_default_str();
  cmd->add_option("--budget", a->budget,
                  "Per-run expansion budget (-1: none); when given, overrides the suite's")
      ->capture_default_str();
  cmd->add_option("--snap-radius", a->snap_m,
                  "Snap blocked endpoints within this radius, metres; when given, overrides the suite's")
      ->capture_default_str();
  cmd->add_flag("--save-paths", a->save_paths, "Keep every path in the report");
  cmd->add_flag(
      "--save-trajectories", a->save_trajectories,
      "Keep every optimized trajectory (control points, knot span) in the report, for sarbench verify");
  auto* one = "One-off runs (instead of a suite)";
  cmd->add_option("--world", a->world.world,
                  "World file or generator spec: run this one world with the flags below")
      ->group(one);
  add_query_options(*cmd, a->queries, one);
  cmd->add_option("--planners", a->planners, "Comma-separated planner names")
      ->capture_default_str()
      ->group(one);
  cmd->add_option("--param", a->params,
                  "Planner parameter planner.name=value, or ego.name=value (repeatable)")
      ->group(one);
  cmd->add_option("--ratio-baseline", a->ratio_baseline,
                  "Also summarise every planner's per-query ratios to this one (time, expansions, length); "
                  "ratios of time and expansions to the first of --planners are always there")
      ->group(one);
  cmd->add_option("--optimizer", a->optimizer, "none, or ego: every front end's path into the EGO optimizer")
      ->capture_default_str()
      ->group(one);
  cmd->add_option("--init", a->init,
                  "EGO initialisation: frontend (each planner's path) or polynomial (EGO's own; each planner "
                  "is then the segment search)")
      ->capture_default_str()
      ->check(CLI::IsMember({"frontend", "polynomial"}))
      ->group(one);
  cmd->add_flag(
         "--mission", a->mission,
         "Fly each query as a closed-loop mission (unknown world, depth camera, replanning; "
         "docs/missions.md) "
         "with every planner into EGO; without --inflate the map is inflated by the vehicle radius, 0.15 m")
      ->group(one);
  cmd->add_option("--segment-search", a->segment_search,
                  "EGO segment search with --init frontend (default bidir_astar)")
      ->group(one);
  add_world_options(*cmd, a->world, true);
  cmd->callback([a, cmd] {
    const int rc = run_bench(*a, *cmd);
    if (rc != kExitOk) throw Failure{rc, "bench", "failed"};
  });
}

}  // namespace sarbench::cli
