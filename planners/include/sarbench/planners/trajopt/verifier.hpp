#pragma once
// The trajectory verifier: what every consumer of a trajectory checks it with, in one place. The optimizer
// (its collision checks and its final limit check), the benchmark pipeline (a run's verdict and metrics),
// `sarbench verify` (the dense re-check of stored trajectories) and missions (the check of the trajectory
// ahead on the vehicle's map) call these functions; none checks a trajectory its own way.

#include <cstddef>
#include <optional>

#include "sarbench/maps/bit_grid.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"

namespace sarbench::planners::trajopt {

struct EgoOptions;

/// The limits a trajectory is verified against.
struct VerificationLimits {
  double max_vel = 2.0, max_acc = 3.0;  ///< per axis, m/s and m/s^2
  double feasibility_tolerance = 0.05;  ///< within (1 + this) x the limit
  double endpoint_tolerance_m = 0.01;   ///< first and last positions within this of the start and goal
};
VerificationLimits verification_limits(const EgoOptions& o);

/// The first time whose chord from the previous sample (samples dt_s apart, the end included) crosses a
/// blocked voxel of `map` (exact voxel traversal); -1 when every chord is free.
double first_collision(const UniformBspline& b, const maps::CollisionMap& map, double dt_s);

/// The first sample time from from_s on (steps of step_s, up to the end) whose position is blocked in `map`;
/// -1 when none is.
double first_blocked_sample(const UniformBspline& b, const maps::CollisionMap& map, double from_s,
                            double step_s);

/// The convex-hull bound: every derivative control point within the limits (so is the whole curve).
bool hull_within_limits(const UniformBspline& b, const VerificationLimits& l);

/// What the verification measures on a trajectory (all at fine sampling).
struct TrajectoryMetrics {
  double duration_s = 0, length_m = 0, mean_speed_mps = 0;
  double max_speed = 0, max_acc = 0, max_jerk = 0;  ///< norms
  maps::Vec3 max_vel_axis = maps::Vec3::Zero(), max_acc_axis = maps::Vec3::Zero(),
             max_jerk_axis = maps::Vec3::Zero();
  double integrated_squared_jerk = 0;
  double min_clearance_m =
      0;  ///< to the nearest occupied voxel of the raw (uninflated) grid, centre distance, capped at 1 m
  bool collision_free_full = false;        ///< every sample and chord free in the planning (inflated) map
  bool collision_free_two_thirds = false;  ///< EGO's own criterion: the first 2/3 of the duration
  bool feasible = false;
  double first_collision_s = -1;
  /// Distance of the trajectory's first / last position from the start / goal it was planned for, m.
  double start_offset_m = 0, goal_offset_m = 0;
  bool endpoints_exact = true;  ///< both offsets within the endpoint tolerance
};

/// Samples the trajectory every `dt_s` and checks it against `map` (inflated; chords through the exact
/// voxel traversal) and `raw_occupied` (clearance, exact EDT), and its ends against `start` and `goal`
/// (when given).
TrajectoryMetrics evaluate_trajectory(const UniformBspline& traj, const maps::CollisionMap& map,
                                      const maps::BitGrid& raw_occupied, const VerificationLimits& limits,
                                      double dt_s, const std::optional<maps::Vec3>& start = std::nullopt,
                                      const std::optional<maps::Vec3>& goal = std::nullopt);

/// The same against the optimizer's limits (verification_limits(o)).
TrajectoryMetrics evaluate_trajectory(const UniformBspline& traj, const maps::CollisionMap& map,
                                      const maps::BitGrid& raw_occupied, const EgoOptions& o, double dt_s,
                                      const std::optional<maps::Vec3>& start = std::nullopt,
                                      const std::optional<maps::Vec3>& goal = std::nullopt);

/// A dense re-check by positions alone, independent of the chord traversal: samples no more than step_m
/// apart (the derivative control points bound the speed), each position's voxel in the inflated map and in
/// the raw grid (outside the grid counts as occupied there), the per-axis limits at the samples, the ends.
struct DenseCheck {
  std::size_t samples = 0;
  bool free_inflated = true, free_raw = true;
  double first_hit_inflated_s = -1, first_hit_raw_s = -1;
  maps::Vec3 max_vel_axis = maps::Vec3::Zero(), max_acc_axis = maps::Vec3::Zero();
  bool within_limits = true;
  double start_offset_m = 0, goal_offset_m = 0;
  bool endpoints_ok = true;
  bool success() const { return free_inflated && within_limits && endpoints_ok; }
};
DenseCheck check_dense(const UniformBspline& b, const maps::CollisionMap& map,
                       const maps::BitGrid& raw_occupied, const VerificationLimits& limits, double step_m,
                       const maps::Vec3& start, const maps::Vec3& goal);

}  // namespace sarbench::planners::trajopt
