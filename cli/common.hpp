#pragma once
// Shared pieces of the sarbench subcommands: exit codes, output, world options.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "sarbench/core/choices.hpp"
#include "sarbench/eval/suite.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/maps_io/io.hpp"

namespace sarbench::cli {

/// Exit codes (README "Exit codes").
/// 4: `gate` failed on timing ratios only (every deterministic metric held): worth a repetition.
enum ExitCode : int { kExitOk = 0, kExitFailed = 1, kExitUsage = 2, kExitInput = 3, kExitTimingOnly = 4 };

/// Thrown by a subcommand to end with a code and a one-line message.
struct Failure {
  int code;
  std::string where;
  std::string what;
};

/// The process's argv, for provenance.
const std::vector<std::string>& process_argv();
void set_process_argv(int argc, char** argv);

/// Writes a report to `path` atomically, or to stdout when `path` is empty or "-".
void write_output(const std::string& path, const std::string& text);
void write_json(const std::string& path, const nlohmann::json& report);
/// The JSON report to `path` and the readable summary to stdout, or, when `path` is empty or "-", the
/// report to stdout and the summary to stderr.
void emit_report(const std::string& path, const nlohmann::json& report, const std::string& summary);
/// Checks every output of a command before it does any work (empty or "-": stdout), so that a bad second
/// path fails the command before the first output is written.
void check_outputs(const std::vector<std::string>& files, const std::vector<std::string>& folders = {});

/// Options every command that loads a world shares (the command-line form of eval::WorldSpec).
struct WorldOptions {
  std::string world;
  std::optional<double> resolution_m;
  double margin_m = 0.5;
  double inflate_m = 0.0;
  std::string kernel = "cube";
  std::string unknown = "free";
  double memory_budget_mib = 4096;

  eval::WorldSpec spec() const;  ///< without queries
  maps::LoadOptions load_options() const;
  maps::InflationOptions inflation() const;
  maps::UnknownPolicy unknown_policy() const;
};

/// An option naming one of `choices` (checked and listed by CLI11), stored into `target` as its enum value;
/// the help shows the current value of `target` as the default.
template <class E, std::size_t N>
CLI::Option* add_choice(CLI::App& cmd, const std::string& name, E& target, const Choices<E, N>& choices,
                        const std::string& description) {
  std::vector<std::string> names;
  for (const auto& e : choices.entries) names.emplace_back(e.name);
  return cmd
      .add_option_function<std::string>(
          name, [&target, &choices](const std::string& s) { target = choices.parse(s, ""); }, description)
      ->check(CLI::IsMember(names))
      ->default_str(choices.name(target));
}

/// The queries of a one-world command (the command-line form of eval::QuerySpec).
struct QueryOptions {
  std::string file;
  int map_id = -1;
  int random = 0, local = 0;
  double min_distance_m = 0.0, max_distance_m = 1e300;
  double length_m = 7.5, height_m = 1.0;
  int max = -1, stride = 1, sample = -1;

  /// The spec; UsageError naming `command` when none of --queries, --random-queries, --local-queries is
  /// given.
  eval::QuerySpec spec(const std::string& command) const;
};

/// Adds --queries, --map-id, --random-queries, --min-distance, --max-distance, --local-queries,
/// --query-length, --query-height, --max-queries, --query-stride and --query-sample (in `group` when not
/// empty).
void add_query_options(CLI::App& cmd, QueryOptions& q, const std::string& group = "");

/// Adds --resolution, --margin, --memory-budget (and, with `planning`, --inflate, --kernel, --unknown).
void add_world_options(CLI::App& cmd, WorldOptions& o, bool planning);

/// The world part of a report: geometry, counts, inflation, policy, load statistics, warnings.
nlohmann::json world_json(const maps::LoadedWorld& w, const maps::CollisionMap* map, const WorldOptions& o);

/// The non-empty items of a comma-separated list ("astar,,mm" -> astar, mm).
std::vector<std::string> split(const std::string& s);

/// Parses "x,y,z" (metres).
maps::Vec3 parse_vec3(const std::string& option, const std::string& text);

/// Logs the warnings of a load on stderr.
/// Logs the world's load and planning warnings (maps::planning_warnings) on stderr.
void log_warnings(const maps::LoadedWorld& w, maps::UnknownPolicy unknown);

// Subcommand registration, one per file.
void register_world_commands(CLI::App& app);
void register_planners_command(CLI::App& app);
void register_plan_command(CLI::App& app);
void register_bench_command(CLI::App& app);
void register_detect_eval_command(CLI::App& app);
void register_detect_command(CLI::App& app);
void register_dataset_command(CLI::App& app);
void register_report_command(CLI::App& app);
void register_gate_command(CLI::App& app);
void register_plot_command(CLI::App& app);
void register_mission_command(CLI::App& app);
void register_calibrate_command(CLI::App& app);
void register_replay_command(CLI::App& app);
void register_verify_command(CLI::App& app);
void register_analyze_command(CLI::App& app);

}  // namespace sarbench::cli
