// sarbench bench: many queries, several planners, every run recorded.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/eval/benchmark.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

struct BenchArgs {
  WorldOptions world;
  std::string queries, planners = "astar,bidir_astar,dijkstra", output, ratio_baseline = "astar";
  int map_id = -1;
  int random_queries = 0;
  double min_distance_m = 0.0;
  int max_queries = -1;
  int query_stride = 1;
  std::vector<std::string> params;
  eval::BenchmarkOptions opt;
  bool no_progress = false;
  std::string optimizer = "none", init = "frontend";
  int local_queries = 0;
  double query_length_m = 7.5, query_height_m = 1.0;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Progress on stderr: a live line on a terminal, a plain line every 5 s otherwise.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(::isatty(2) != 0), t0_(Clock::now()) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!enabled_) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (done < total && el - last_ < (tty_ ? 0.2 : 5.0)) return;
    last_ = el;
    const double rate = el > 0 ? done / el : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : 0.0;
    std::fprintf(stderr, "%sbench: %zu/%zu runs (%.1f %%), %.1f runs/s, ETA %.0f s%s", tty_ ? "\r" : "", done, total,
                 100.0 * done / std::max<std::size_t>(1, total), rate, eta, tty_ ? (done == total ? "\n" : "") : "\n");
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_, tty_;
  Clock::time_point t0_;
  double last_ = -1e9;
};

void run_bench(BenchArgs& a) {
  const maps::LoadedWorld w = maps::load_world(a.world.world, a.world.load_options());
  log_warnings(w.report);
  const maps::CollisionMap map(w.grid, a.world.inflation(), a.world.unknown_policy());
  std::vector<eval::Query> queries;
  nlohmann::json qinfo;
  if (!a.queries.empty()) {
    queries = eval::load_queries(a.queries, w.grid.geometry(), a.map_id);
    qinfo = {{"file", a.queries}, {"map_id", a.map_id}};
  } else if (a.local_queries > 0) {
    queries = eval::random_local_queries(map, a.local_queries, a.opt.seed, a.query_length_m, a.query_height_m);
    qinfo = {{"local", a.local_queries}, {"seed", a.opt.seed}, {"length_m", a.query_length_m}, {"height_m", a.query_height_m}};
  } else if (a.random_queries > 0) {
    queries = eval::random_queries(map, a.random_queries, a.opt.seed, a.min_distance_m);
    qinfo = {{"random", a.random_queries}, {"seed", a.opt.seed}, {"min_distance_m", a.min_distance_m}};
  } else {
    throw UsageError("bench", "give --queries FILE or --random-queries N");
  }
  std::vector<eval::Query> picked;
  for (std::size_t i = 0; i < queries.size(); i += static_cast<std::size_t>(a.query_stride)) {
    if (a.max_queries >= 0 && static_cast<int>(picked.size()) >= a.max_queries) break;
    picked.push_back(queries[i]);
  }
  qinfo["count"] = picked.size();
  qinfo["stride"] = a.query_stride;
  if (a.optimizer != "none" && a.optimizer != "ego") throw UsageError("--optimizer", "expected none or ego");
  a.opt.ego = a.optimizer == "ego";
  a.opt.polynomial_init = a.init == "polynomial";
  a.opt.raw_occupied = &w.grid.occupied_bits();
  for (const std::string& name : split(a.planners)) {
    eval::PlannerConfig c{name, name, {}};
    for (const std::string& s : a.params)
      if (s.rfind(name + ".", 0) == 0) c.settings.push_back(s);
    a.opt.planners.push_back(c);
  }
  for (const std::string& s : a.params) {
    const std::string prefix = s.substr(0, s.find('.'));
    if (prefix == "ego") {
      if (!a.opt.ego) throw UsageError("--param " + s, "ego.* parameters need --optimizer ego");
      a.opt.ego_settings.push_back(s);
      continue;
    }
    bool used = false;
    for (const auto& c : a.opt.planners) used = used || c.name == prefix;
    if (!used) throw UsageError("--param " + s, "names no planner of --planners");
  }
  const nlohmann::json configs = eval::planner_configs_json(a.opt);  // validates before running
  Progress progress(!a.no_progress);
  const auto t0 = std::chrono::steady_clock::now();
  const auto runs = eval::run_benchmark(map, picked, a.opt, [&](std::size_t d, std::size_t t) { progress(d, t); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {{"schema_version", 1},
                           {"kind", "benchmark"},
                           {"provenance", eval::provenance(process_argv())},
                           {"world", world_json(w, &map, a.world)},
                           {"queries", qinfo},
                           {"options",
                            {{"time_limit_s", a.opt.time_limit_s},
                             {"expansion_budget", a.opt.expansion_budget},
                             {"trials", a.opt.trials},
                             {"jobs", a.opt.jobs},
                             {"seed", a.opt.seed},
                             {"snap_radius_m", a.opt.snap_radius_m},
                             {"optimal_tolerance", a.opt.optimal_tolerance}}},
                           {"planners", configs},
                           {"optimizer", a.opt.ego ? nlohmann::json{{"name", "ego"}, {"init", a.init},
                                                                    {"settings", a.opt.ego_settings},
                                                                    {"segment_search", a.opt.polynomial_init ? "the configuration's planner" : (a.opt.segment_search.empty() ? "bidir_astar" : a.opt.segment_search)}}
                                                   : nlohmann::json(nullptr)},
                           {"wall_seconds", wall}};
  report.update(eval::benchmark_results_json(runs, a.opt, a.ratio_baseline));
  write_json(a.output, report);
  for (const auto& s : report["summary"]) {
    if (s.contains("optimizer"))
      spdlog::info("{} into EGO: {}/{} succeeded, median optimizer {:.3f} ms, median plan {:.3f} ms", s["planner"].get<std::string>(),
                   s["solved"].get<std::int64_t>(), s["runs"].get<std::int64_t>(),
                   1e3 * s["optimizer"]["time_s"]["median"].get<double>(), 1e3 * s["optimizer"]["plan_time_s"]["median"].get<double>());
    spdlog::info("{}: {}/{} solved, median {:.3g} ms, median {} expansions{}", s["planner"].get<std::string>(),
                 s["solved"].get<std::int64_t>(), s["runs"].get<std::int64_t>(),
                 1e3 * s["time_s"]["median"].get<double>(), s["expansions"]["median"].get<double>(),
                 s.contains("matched_reference")
                     ? fmt::format(", {:.4f} matched the reference cost", s["matched_reference"].get<double>())
                     : std::string());
  }
}

}  // namespace

void register_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Run many queries with several planners; every run is recorded");
  cmd->add_option("--world", a->world.world, "World file or generator spec")->required();
  cmd->add_option("--queries", a->queries, "Query file: MovingAI .3dscen (voxel coordinates, optimal costs) or CSV in metres");
  cmd->add_option("--map-id", a->map_id, "forest_gen CSV: keep only the rows of this map_id (-1: all)")->capture_default_str();
  cmd->add_option("--random-queries", a->random_queries, "Generate N random queries between free voxels");
  cmd->add_option("--min-distance", a->min_distance_m, "Random queries: minimum start-goal distance, metres")
      ->capture_default_str();
  cmd->add_option("--max-queries", a->max_queries, "Use at most this many queries (-1: all)")->capture_default_str();
  cmd->add_option("--query-stride", a->query_stride, "Use every k-th query of the file")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--planners", a->planners, "Comma-separated planner names")->capture_default_str();
  cmd->add_option("--param", a->params, "Planner parameter planner.name=value (repeatable)");
  cmd->add_option("--jobs", a->opt.jobs, "Worker threads")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--time-limit", a->opt.time_limit_s, "Per-run wall-clock limit, seconds")->capture_default_str();
  cmd->add_option("--budget", a->opt.expansion_budget, "Per-run expansion budget (-1: none)")->capture_default_str();
  cmd->add_option("--trials", a->opt.trials, "Trials per query and planner")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->opt.seed, "Seed of the random queries and of every run's seed")->capture_default_str();
  cmd->add_option("--snap-radius", a->opt.snap_radius_m, "Snap blocked endpoints within this radius, metres")
      ->capture_default_str();
  cmd->add_option("--ratio-baseline", a->ratio_baseline, "Planner the per-query ratios are computed against")
      ->capture_default_str();
  cmd->add_flag("--save-paths", a->opt.save_paths, "Keep every path in the report");
  cmd->add_option("--optimizer", a->optimizer, "none, or ego: every front end's path into the EGO optimizer")
      ->capture_default_str();
  cmd->add_option("--init", a->init,
                  "EGO initialisation: frontend (each planner's path) or polynomial (EGO's own; each planner is then "
                  "the segment search)")
      ->capture_default_str()
      ->check(CLI::IsMember({"frontend", "polynomial"}));
  cmd->add_option("--segment-search", a->opt.segment_search, "EGO segment search with --init frontend (default bidir_astar)");
  cmd->add_option("--local-queries", a->local_queries, "Generate N local queries (EGO replanning): free start, goal --query-length away");
  cmd->add_option("--query-length", a->query_length_m, "Local queries: start-goal distance, metres")->capture_default_str();
  cmd->add_option("--query-height", a->query_height_m, "Local queries: height, metres")->capture_default_str();
  cmd->add_flag("--no-progress", a->no_progress, "No progress lines on stderr");
  add_world_options(*cmd, a->world, true);
  cmd->add_option("-o,--output", a->output, "Write the JSON report here (atomically) instead of stdout");
  cmd->callback([a] { run_bench(*a); });
}

}  // namespace sarbench::cli
