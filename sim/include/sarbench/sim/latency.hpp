#pragma once
// Compute latency of a replan: how long the vehicle waits for a plan. By default it is counted work x
// per-unit costs (a work profile), so that a mission's trace is the same on an idle and a loaded machine.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "sarbench/core/choices.hpp"

namespace sarbench::sim {

/// time = counted work x per-unit costs (`work`), measured wall time x factor (`wall`), zero, or a fixed
/// budget.
enum class LatencyMode { kWork, kWall, kZero, kBudget };
inline constexpr Choices<LatencyMode, 4> kLatencyModes{{{{LatencyMode::kWork, "work"},
                                                         {LatencyMode::kWall, "wall"},
                                                         {LatencyMode::kZero, "zero"},
                                                         {LatencyMode::kBudget, "budget"}}}};
inline const char* to_string(LatencyMode m) {
  return kLatencyModes.name(m);
}

struct LatencyModel {
  LatencyMode mode = LatencyMode::kWork;
  double wall_factor = 1.0;
  double budget_s = 0.1;
  /// Per-unit costs (seconds): per front end, a fixed cost and a cost per expansion; the optimizer's
  /// fixed cost, per cost evaluation and per segment-search expansion. Null: default_work_profile().
  nlohmann::json
      profile;  ///< {"name", "front_end": {planner: {fixed_s, per_expansion_s}}, "optimizer": {...}}
};

/// The profile shipped with sarbench: fitted by `sarbench calibrate results/table2.json` on the machine
/// in README "Missions" (2-core AMD EPYC VM).
nlohmann::json default_work_profile();

/// Throws InputError at `where` (the profile's file or suite field) unless `profile` is a complete work
/// profile: front_end with a default entry and optimizer, every coefficient a non-negative number.
void check_work_profile(const nlohmann::json& profile, const std::string& where);

/// A work profile fitted to a benchmark report's successful runs (least squares, coefficients clamped at
/// zero): each front end's search time on its expansions, the optimizer's time on its evaluations and
/// segment-search expansions. Throws InputError when the report has too few runs to fit.
nlohmann::json calibrate_work_profile(const nlohmann::json& report, const std::string& where);

/// What one replan did, as the latency model counts it.
struct PlanWork {
  bool front_end_ran = false;  ///< the front end searched (not EGO's polynomial initialisation)
  std::string front_end;       ///< its registry name (the profile's key)
  std::int64_t expansions = 0;
  bool optimizer_ran = false;  ///< false when the front end failed
  std::int64_t evaluations = 0, segment_expansions = 0;
  double wall_s = 0.0;  ///< measured wall time of the whole replan
};

/// The modelled latency of one replan, seconds.
double modelled_latency(const LatencyModel& m, const PlanWork& w);

}  // namespace sarbench::sim
