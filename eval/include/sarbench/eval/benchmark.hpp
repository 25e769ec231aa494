#pragma once
// The benchmark runner: every (query, planner configuration, trial) is one run; every run is recorded,
// failures included (style lesson 10). Runs execute on worker threads (oneTBB); each run owns its
// planner state and its seed is derived from (seed, query, configuration, trial), so results do not
// depend on the thread count or order. Only timings differ between runs.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/planners/planner.hpp"

namespace sarbench::eval {

struct PlannerConfig {
  std::string name;                   ///< registry name
  std::string label;                  ///< name in reports (defaults to name)
  std::vector<std::string> settings;  ///< "name.param=value"
};

struct BenchmarkOptions {
  std::vector<PlannerConfig> planners;
  double time_limit_s = 10.0;  ///< per run
  std::int64_t expansion_budget = -1;  ///< per run; -1 = none
  int trials = 1;
  int jobs = 1;
  std::uint64_t seed = 1;
  double snap_radius_m = 0.0;
  double optimal_tolerance = 1e-9;  ///< relative cost gap under which a run matches the reference cost
                                    ///< (or the reference's printed rounding, whichever is larger)
  bool save_paths = false;
  /// Front end into the EGO optimizer (`--optimizer ego`).
  bool ego = false;
  /// EGO's polynomial initialisation: each configuration's planner is then the segment search.
  bool polynomial_init = false;
  std::vector<std::string> ego_settings;  ///< "ego.name=value"
  std::string segment_search;             ///< empty: the optimizer's default (bidir_astar)
  const maps::BitGrid* raw_occupied = nullptr;  ///< uninflated occupancy for clearance (required with ego)
};

struct RunRecord {
  std::size_t index = 0;
  int query = 0;
  std::string planner;  ///< label
  int trial = 0;
  std::uint64_t seed = 0;
  maps::Vec3 start = maps::Vec3::Zero(), goal = maps::Vec3::Zero();  ///< the query's endpoints
  planners::PlanResult result;
  std::optional<PipelineResult> pipeline;  ///< with BenchmarkOptions::ego
  std::optional<double> reference_cost;
  double reference_rounding = 0.0;
};

/// True if a solved cost matches the reference: within `relative` of it, or within the reference's
/// printed rounding.
bool matches_reference(double cost, double reference, double rounding, double relative);

/// Progress callback: (runs done, runs total).
using ProgressFn = std::function<void(std::size_t, std::size_t)>;

/// Runs the matrix. Throws UsageError for unknown planners or parameters (before any run starts).
std::vector<RunRecord> run_benchmark(const maps::CollisionMap& map, const std::vector<Query>& queries,
                                     const BenchmarkOptions& options, const ProgressFn& progress = {});

/// The seed of one run.
std::uint64_t run_seed(std::uint64_t seed, int query, const std::string& label, int trial);

/// JSON of one plan result (paths only with `with_path`).
nlohmann::json plan_result_json(const planners::PlanResult& r, bool with_path);

/// Effective parameters of each configuration: [{label, planner, optimal, params{...}}].
nlohmann::json planner_configs_json(const BenchmarkOptions& options);

/// Runs and summaries: {"runs": [...], "summary": [...], "ratios": [...]}.
/// Summary per configuration: runs, solved, success_rate, time (median, p95, mean), expansions
/// (median), matched_reference (fraction of runs with a reference cost that matched it).
/// Ratios: per query, configuration / baseline in expansions and wall time; medians and geometric means.
nlohmann::json benchmark_results_json(const std::vector<RunRecord>& runs, const BenchmarkOptions& options,
                                      const std::string& ratio_baseline);

/// Median and quantiles (linear interpolation) of a sample; NaN for an empty sample.
double quantile(std::vector<double> v, double q);

}  // namespace sarbench::eval
