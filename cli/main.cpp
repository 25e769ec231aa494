// sarbench: the command-line front of the sarbench libraries. Each subcommand lives in its own file.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/suggest.hpp"
#include "sarbench/eval/version.hpp"

namespace {

int fail(int code, const std::string& where, const std::string& what) {
  std::cerr << "sarbench: error: " << where << ": " << what << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sarbench::cli;
  set_process_argv(argc, argv);
  auto logger = spdlog::stderr_color_mt("sarbench");
  logger->set_pattern("sarbench: %l: %v");
  spdlog::set_default_logger(logger);

  CLI::App app{
      "sarbench: benchmarks for the autonomy stack of a search-and-rescue UAV\n"
      "(planners into the EGO optimizer, worlds, detectors). Exit codes: 0 ok, 1 job failed, 2 usage, 3 bad "
      "input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("sarbench ") + sarbench::version() + " (git " +
                                        sarbench::git_commit() + ", " + sarbench::build_type() + ")");
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "Log debug messages on stderr");
  app.add_flag("-q,--quiet", quiet, "Log only errors on stderr");
  app.parse_complete_callback([&] {
    spdlog::set_level(quiet ? spdlog::level::err : verbose ? spdlog::level::debug : spdlog::level::info);
  });
  register_world_commands(app);
  register_planners_command(app);
  register_plan_command(app);
  register_bench_command(app);
  register_detect_eval_command(app);
  register_detect_command(app);
  register_dataset_command(app);
  register_report_command(app);
  register_gate_command(app);
  register_plot_command(app);
  register_mission_command(app);
  register_calibrate_command(app);
  register_replay_command(app);
  register_verify_command(app);
  register_analyze_command(app);

  // A misspelt command: CLI11 would only say that a subcommand is required. The top level takes flags only,
  // so the first other word is the command.
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
  const auto first_word = std::find_if(argv + 1, argv + argc, [](const char* arg) { return arg[0] != '-'; });
  if (first_word != argv + argc &&
      std::find(commands.begin(), commands.end(), *first_word) == commands.end()) {
    return fail(kExitUsage, *first_word,
                "not a command" + sarbench::did_you_mean(*first_word, commands) + " (see sarbench --help)");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(kExitUsage, "usage", std::string(e.what()) + " (see sarbench --help)");
  } catch (const Failure& f) {
    return fail(f.code, f.where, f.what);
  } catch (const sarbench::UsageError& e) {
    return fail(kExitUsage, e.where(), e.what());
  } catch (const sarbench::InputError& e) {
    return fail(kExitInput, e.where(), e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitInput, "memory",
                "out of memory (try a coarser --resolution or a smaller --memory-budget)");
  } catch (const std::exception& e) {
    return fail(kExitFailed, "internal", e.what());
  }
  return kExitOk;
}
