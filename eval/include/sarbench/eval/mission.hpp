#pragma once
// Closed-loop missions in unknown worlds: a deterministic, headless simulator of EGO-Planner's loop
// (docs/missions.md; ../shared/docs/mission-reference.md). The vehicle starts knowing nothing, senses
// the TRUE world with a depth-camera model, builds its own map, and replans with a front end into the EGO
// optimizer; compute latency is modelled (by counted work by default), so a slow planner makes the
// vehicle wait. Same inputs and seed give the same trace, byte for byte.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/maps/voxel_grid.hpp"
#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"

namespace sarbench::eval {

/// What the vehicle sees each frame.
struct SensorModel {
  std::string preset = "d435i";
  double hfov_deg = 87.0, vfov_deg = 58.0;  ///< a frustum (d435i) or a cone (ego: hfov = full cone angle)
  double min_range_m = 0.2, max_range_m = 5.0;
  double ray_step_deg = 0.5;   ///< angular spacing of the rays (occluding presets)
  bool occlusion = true;       ///< rays stop at the first occupied voxel of the TRUE world (3-D DDA)
  bool cone = false;           ///< round field of view of angle hfov (EGO's simulator) instead of a frustum
  bool half_space = false;     ///< everything in front of the vehicle (Fast-Planner's simulator)
  double max_dz_m = 1e9;       ///< only voxels within this height difference
  double range_noise_m = 0.0;  ///< seeded Gaussian noise on each ray's hit distance
  double drop_probability = 0.0;  ///< seeded dropped frames
};
/// d435i (default), ego (a 120-degree cone, 5 m, |dz| <= 2.89 m, no occlusion), fastplanner (the half
/// space in front, 5 m, |dz| <= 1.34 m, no occlusion). Throws UsageError for other names.
SensorModel sensor_preset(const std::string& name);

/// One sensor frame from p looking along yaw (radians): what the sensor sees of `truth`, as a grid of the
/// same geometry (unknown where unseen).
maps::VoxelGrid sense_frame(const maps::VoxelGrid& truth, const maps::Vec3& p, double yaw,
                            const SensorModel& s, std::uint64_t seed = 1,
                            const std::string& map_update = "first_hit", int frames = 1);

/// Compute latency: time = counted work x per-unit costs (`work`), measured wall time x factor (`wall`),
/// zero, or a fixed budget.
struct LatencyModel {
  std::string mode = "work";  ///< work, wall, zero, budget
  double wall_factor = 1.0;
  double budget_s = 0.1;
  /// Per-unit costs (seconds): per front end, a fixed cost and a cost per expansion; the optimizer's
  /// fixed cost, per cost evaluation and per segment-search expansion.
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

struct MissionOptions {
  std::int64_t step_us = 10000;  ///< simulation step
  double sense_rate_hz = 20.0;   ///< sensing and map fusion
  double check_rate_hz = 20.0;   ///< collision check of the remaining trajectory
  SensorModel sensor;
  LatencyModel latency;
  std::string guide = "line";      ///< line (EGO: straight to the goal) or frontend (the front end's path)
  double replan_distance_m = 1.5;  ///< replan once this far along the current trajectory
  double no_replan_goal_m = 2.0;   ///< no distance-triggered replanning this close to the goal
  double horizon_m = 7.5;          ///< local target distance along the guide
  double target_speed_fraction =
      1.0;                        ///< speed at a local target (not the goal) as a share of v_max (EGO: 1)
  double emergency_time_s = 1.0;  ///< a collision this soon ahead and no new plan: emergency stop
  double ceiling_m = 2.5;         ///< virtual ceiling of the vehicle's map (EGO)
  double inflate_m = 0.099;       ///< inflation of the vehicle's map for planning
  /// first_hit (one hit marks a voxel occupied), ego (EGO's log-odds: hit 0.65, miss 0.35, clamp
  /// 0.12/0.90, occupied above 0.80) or octomap (0.7/0.4, clamp 0.1192/0.971, above 0.5).
  std::string map_update = "first_hit";
  /// ideal (the vehicle is where its trajectory says) or pd (a point mass, position gain 5.8, velocity
  /// gain 3.5, a 1/30 s acceleration lag: EGO's SO(3) controller simplified).
  std::string tracking = "ideal";
  double pd_kp = 5.8, pd_kv = 3.5, pd_lag_s = 1.0 / 30.0;
  std::string emergency = "instant";  ///< instant (EGO) or brake (at a_max along the velocity)
  bool unknown_free = true;           ///< unknown voxels are free for planning (EGO)
  double goal_tolerance_m = 0.3;
  double radius_m = 0.15;          ///< collision: within this of a TRUE occupied voxel centre
  double safety_distance_m = 0.3;  ///< reported: share of time closer than this to the true map
  double timeout_s = -1;           ///< -1: 10 s + 5 x distance / v_max
  double stuck_window_s = 10.0, stuck_progress_m = 0.5;
  int max_failed_plans = 20, max_emergency_stops = 5;
  double plan_time_limit_s = 5.0;  ///< wall-clock limit of one front-end search
  double trace_rate_hz = 20.0;
  bool trace = false;  ///< record the trace (states, replans, the sensed map)
  std::uint64_t seed = 1;
};

/// Checks the named choices of `o` (latency, guide, map_update, tracking, emergency); throws UsageError
/// naming the field. run_mission calls it; suites and the command line call it to report their own names.
void validate_mission_options(const MissionOptions& o);

struct MissionResult {
  std::string status;  ///< reached, collision, timeout, stuck
  std::string message;
  nlohmann::json
      metrics;  ///< mission_time_s, flight_time_s, distance_m, average_speed_mps, ... (docs/missions.md)
  nlohmann::json trace;  ///< with MissionOptions::trace
};

/// Flies from start to goal (at rest) in `truth`. `front` is the front end (nullptr: EGO's polynomial
/// initialisation); `ego` the optimizer with its parameters.
MissionResult run_mission(const maps::VoxelGrid& truth, const maps::Vec3& start, const maps::Vec3& goal,
                          planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                          const MissionOptions& o);

}  // namespace sarbench::eval
