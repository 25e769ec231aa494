#pragma once
// One benchmark run and its record. A run is (world, query, planner configuration, trial); every run is
// recorded, failures included (style lesson 10). Runs execute on worker threads (oneTBB); each run owns
// its planner and optimizer state, and its seed is derived from (suite seed, world, query, configuration,
// trial), so results do not depend on the thread count or order: only timings differ.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/core/choices.hpp"
#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/queries.hpp"
#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/sim/mission.hpp"

namespace sarbench::eval {

/// A planner configuration: a front end, its parameters, and optionally the EGO optimizer after it.
/// A configuration's optimizer: none (the front end's path is the result) or EGO's B-spline optimizer.
enum class OptimizerKind { kNone, kEgo };
inline constexpr Choices<OptimizerKind, 2> kOptimizerKinds{
    {{{OptimizerKind::kNone, "none"}, {OptimizerKind::kEgo, "ego"}}}};
/// EGO's initialisation: frontend (the front end's path) or polynomial (EGO's own; the front end is then
/// the segment search).
enum class EgoInit { kFrontEnd, kPolynomial };
inline constexpr Choices<EgoInit, 2> kEgoInits{
    {{{EgoInit::kFrontEnd, "frontend"}, {EgoInit::kPolynomial, "polynomial"}}}};
/// plan (one query, front end then optimizer) or mission (a closed-loop flight from the query's start to its
/// goal through the unknown world, replanning; needs the optimizer).
enum class RunMode { kPlan, kMission };
inline constexpr Choices<RunMode, 2> kRunModes{{{{RunMode::kPlan, "plan"}, {RunMode::kMission, "mission"}}}};
inline const char* to_string(OptimizerKind k) {
  return kOptimizerKinds.name(k);
}
inline const char* to_string(EgoInit i) {
  return kEgoInits.name(i);
}
inline const char* to_string(RunMode m) {
  return kRunModes.name(m);
}

struct PlannerConfig {
  std::string name;  ///< registry name of the front end
  /// The registry `name` (and the optimizer's segment search) come from; null: planners::default_registry().
  /// It must outlive every planner made from this configuration.
  const planners::PlannerRegistry* registry = nullptr;
  std::string label;                  ///< name in reports (unique within a suite)
  std::vector<std::string> settings;  ///< "name.param=value"
  OptimizerKind optimizer = OptimizerKind::kNone;
  EgoInit init = EgoInit::kFrontEnd;
  std::vector<std::string> ego_settings;  ///< "ego.name=value"
  std::string segment_search;             ///< empty: the optimizer's default (bidir_astar)
  RunMode mode = RunMode::kPlan;
  /// Work budget of this configuration's front end (its expansions counter: grid expansions, OMPL motion
  /// checks); -1: the suite's. A run bounded by work ends the same way on an idle and a loaded machine.
  std::int64_t expansion_budget = -1;

  const planners::PlannerRegistry& planner_registry() const {
    return registry ? *registry : planners::default_registry();
  }
  bool ego() const { return optimizer == OptimizerKind::kEgo; }
  bool polynomial() const { return init == EgoInit::kPolynomial; }
  bool mission() const { return mode == RunMode::kMission; }
};

/// Per-run limits and checks.
struct RunOptions {
  double time_limit_s = 10.0;
  std::int64_t expansion_budget = -1;  ///< -1: none
  double snap_radius_m = 0.0;
  /// Relative cost gap under which a run matches the reference cost (or the reference's printed
  /// rounding, whichever is larger).
  double optimal_tolerance = 1e-9;
  bool save_paths = false;
  /// Keep each optimized trajectory (degree, knot span, control points) in its run record, for `sarbench
  /// verify` to re-check against the world.
  bool save_trajectories = false;
};

/// Where a run sits in the run matrix.
struct RunKey {
  std::size_t index = 0;  ///< global index in the suite's run matrix
  int query = 0;
  int config = 0;
  int trial = 0;
};

/// The one construction path of a configuration's parts, used by bench, plan and mission alike.
/// The front end with its settings; UsageError for bad ones.
std::unique_ptr<planners::Planner> make_planner(const PlannerConfig& c);
/// The optimizer with its ego.* settings. With init polynomial the configuration's planner is the segment
/// search, with the planner's settings (a different segment_search is a UsageError); with init frontend the
/// segment search is `segment_search` (default bidir_astar) with its default parameters.
std::unique_ptr<planners::trajopt::EgoOptimizer> make_ego(const PlannerConfig& c);

/// Validates a configuration (planner name, parameters, optimizer settings); throws UsageError.
void validate_config(const PlannerConfig& c);

/// {label, planner, optimal, params{...}, optimizer{name, init, segment_search, params{...}} or null}.
nlohmann::json config_json(const PlannerConfig& c);

/// The seed of one run.
std::uint64_t run_seed(std::uint64_t suite_seed, const std::string& world, int query,
                       const std::string& label, int trial);

/// True if a solved cost matches the reference: within `relative` of it, or within the reference's
/// printed rounding.
bool matches_reference(double cost, double reference, double rounding, double relative);

/// JSON of one plan result (paths only with `with_path`).
nlohmann::json plan_result_json(const planners::PlanResult& r, bool with_path);

/// What a world's runs need.
struct WorldRuns {
  std::string world;  ///< the world's name in the suite
  const maps::CollisionMap* map = nullptr;
  const maps::BitGrid* raw_occupied = nullptr;  ///< uninflated occupancy (clearance, with the optimizer)
  const std::vector<Query>* queries = nullptr;
  const std::vector<PlannerConfig>* configs = nullptr;
  const maps::VoxelGrid* truth = nullptr;        ///< the world, every voxel known (missions)
  const sim::MissionOptions* mission = nullptr;  ///< (missions)
  double inflate_m = 0.0;  ///< the world's inflation (missions inflate the vehicle's map so)
  RunOptions options;
  std::uint64_t suite_seed = 1;
};

/// Runs `keys` of one world on `jobs` threads; `done` receives each run's record (called under a lock,
/// in completion order). Stops starting new runs once `stop` is set. Returns the number of runs done.
std::size_t run_world(const WorldRuns& w, const std::vector<RunKey>& keys, int jobs,
                      const std::function<void(nlohmann::json&&)>& done,
                      const std::atomic<bool>* stop = nullptr);

/// Runs one key and returns its record: {run, world, query, config, planner, trial, seed, start, goal,
/// status, success, message, metrics{...}, result{...}, optimizer{...} (with EGO), reference_cost,
/// relative_gap, matches_reference}. `metrics` is the flat numeric view summaries are built from.
nlohmann::json run_one(const WorldRuns& w, const RunKey& key, planners::Planner& planner,
                       planners::trajopt::EgoOptimizer* ego);

}  // namespace sarbench::eval
