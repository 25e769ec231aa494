#pragma once
// Front end -> EGO optimizer -> verification, as one run: what `sarbench plan/bench --optimizer ego` do.

#include <optional>

#include <nlohmann/json.hpp>

#include "sarbench/core/choices.hpp"
#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"

namespace sarbench::eval {

/// Why the verifier rejects a trajectory the optimizer returned as a success.
enum class Rejection {
  kCollides,        ///< not collision-free over the full length (inflated map, fine sampling)
  kInfeasible,      ///< beyond the velocity, acceleration or jerk limits with their tolerance
  kEndpointOffset,  ///< starts or ends farther than ego.endpoint_tolerance from the start or goal used
};
inline constexpr Choices<Rejection, 3> kRejections{{{{Rejection::kCollides, "collides"},
                                                     {Rejection::kInfeasible, "infeasible"},
                                                     {Rejection::kEndpointOffset, "endpoint_offset"}}}};

struct PipelineResult {
  bool polynomial_init = false;
  std::optional<planners::PlanResult> front;  ///< the front end's result (frontend initialisation)
  planners::trajopt::EgoResult ego;
  planners::trajopt::TrajectoryMetrics metrics;
  bool ran_optimizer = false;
  /// Collision-free over the full length (inflated map, fine sampling) and feasible within tolerance.
  bool success = false;
  /// Set when the verifier rejected the optimizer's success.
  std::optional<Rejection> rejection;
  /// The run's status: the rejection's name, or the optimizer's status (front_end_failed when the front end
  /// failed: see ego.status).
  std::string status() const {
    return rejection ? kRejections.name(*rejection) : planners::trajopt::to_string(ego.status);
  }
  /// Where the plan starts and ends: the problem's start and goal, or the voxels they were snapped to.
  maps::Vec3 start_used = maps::Vec3::Zero(), goal_used = maps::Vec3::Zero();
  bool start_snapped = false, goal_snapped = false;  ///< (polynomial initialisation; else see `front`)
  double front_s = 0;
  double total_s = 0;         ///< planning: front end + optimizer (verification excluded)
  double verification_s = 0;  ///< evaluate_trajectory
};

/// Runs `front` (nullptr: EGO's polynomial initialisation) on `problem` (its map, endpoints, snap radius
/// and seed) under `termination` (deadline and expansion budget), then the optimizer from start to goal at
/// rest under the same deadline, then verifies the trajectory every `verify_dt_s` seconds.
PipelineResult run_pipeline(planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                            const planners::PlanningProblem& problem, const maps::BitGrid& raw_occupied,
                            const planners::Termination& termination, double verify_dt_s = 0.01);

/// The same with a default problem (seed 1, no snapping) and only a time limit.
inline PipelineResult run_pipeline(planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                                   const maps::CollisionMap& map, const maps::BitGrid& raw_occupied,
                                   const maps::Vec3& start, const maps::Vec3& goal, double time_limit_s,
                                   double verify_dt_s = 0.01) {
  planners::PlanningProblem p;
  p.map = &map;
  p.start = start;
  p.goal = goal;
  return run_pipeline(front, ego, p, raw_occupied, planners::Termination::after_seconds(time_limit_s),
                      verify_dt_s);
}

/// Applies the "ego.name=value" entries of `settings` (others are skipped); UsageError for bad ones.
void apply_ego_settings(planners::trajopt::EgoOptimizer& ego, const std::vector<std::string>& settings);

/// JSON of a pipeline run; with `sample_rate_hz` > 0 the trajectory's control points and samples, with
/// `with_trajectory` its control points only.
nlohmann::json pipeline_json(const PipelineResult& r, double sample_rate_hz, bool with_trajectory = false);

/// {degree 3, knot_span_s, duration_s, control_points [[x, y, z], ...]}: what a uniform B-spline needs.
/// [x, y, z].
nlohmann::json vec3_json(const maps::Vec3& v);
nlohmann::json trajectory_json(const planners::trajopt::UniformBspline& b);
/// The B-spline of trajectory_json; InputError naming `where` for a malformed one.
planners::trajopt::UniformBspline trajectory_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace sarbench::eval
