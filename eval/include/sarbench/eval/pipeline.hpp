#pragma once
// Front end -> EGO optimizer -> verification, as one run: what `sarbench plan/bench --optimizer ego` do.

#include <optional>

#include <nlohmann/json.hpp>

#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"

namespace sarbench::eval {

struct PipelineResult {
  bool polynomial_init = false;
  std::optional<planners::PlanResult> front;  ///< the front end's result (frontend initialisation)
  planners::trajopt::EgoResult ego;
  planners::trajopt::TrajectoryMetrics metrics;
  bool ran_optimizer = false;
  /// Collision-free over the full length (inflated map, fine sampling) and feasible within tolerance.
  bool success = false;
  std::string status;  ///< front_end_failed, an EgoStatus name, or collides / infeasible after verification
  double front_s = 0;
  double total_s = 0;         ///< planning: front end + optimizer (verification excluded)
  double verification_s = 0;  ///< evaluate_trajectory
};

/// Runs `front` (nullptr: EGO's polynomial initialisation) and the optimizer from start to goal at rest,
/// then verifies the trajectory every `verify_dt_s` seconds.
PipelineResult run_pipeline(planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                            const maps::CollisionMap& map, const maps::BitGrid& raw_occupied,
                            const maps::Vec3& start, const maps::Vec3& goal, double time_limit_s,
                            double verify_dt_s = 0.01);

/// Applies the "ego.name=value" entries of `settings` (others are skipped); UsageError for bad ones.
void apply_ego_settings(planners::trajopt::EgoOptimizer& ego, const std::vector<std::string>& settings);

/// JSON of a pipeline run; with `sample_rate_hz` > 0 the trajectory's control points and samples.
nlohmann::json pipeline_json(const PipelineResult& r, double sample_rate_hz);

}  // namespace sarbench::eval
