#pragma once
// Closed-loop missions in unknown worlds: a deterministic, headless simulator of EGO-Planner's loop
// (docs/missions.md; ../shared/docs/mission-reference.md). The vehicle starts knowing nothing, senses
// the TRUE world with a depth-camera model (sensor.hpp), builds its own map (vehicle_map.hpp), and replans
// with a front end into the EGO optimizer; compute latency is modelled (latency.hpp, by counted work by
// default), so a slow planner makes the vehicle wait; the vehicle follows its trajectory ideally or under a
// PD law (tracking.hpp). Same inputs and seed give the same trace, byte for byte.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarbench/maps/voxel_grid.hpp"
#include "sarbench/planners/planner.hpp"
#include "sarbench/planners/trajopt/ego_optimizer.hpp"
#include "sarbench/sim/latency.hpp"
#include "sarbench/sim/sensor.hpp"
#include "sarbench/sim/tracking.hpp"
#include "sarbench/sim/vehicle_map.hpp"

namespace sarbench::sim {

/// What the local target follows: line (EGO: the straight line to the goal, a target horizon_m ahead) or
/// frontend (the front end's path to the goal, cut at horizon_m).
enum class Guide { kLine, kFrontEnd };
inline constexpr Choices<Guide, 2> kGuides{{{{Guide::kLine, "line"}, {Guide::kFrontEnd, "frontend"}}}};
inline const char* to_string(Guide g) {
  return kGuides.name(g);
}

/// An emergency stop: instant (EGO: the vehicle holds its position) or brake (at a_max along the
/// velocity).
enum class EmergencyStop { kInstant, kBrake };
inline constexpr Choices<EmergencyStop, 2> kEmergencyStops{
    {{{EmergencyStop::kInstant, "instant"}, {EmergencyStop::kBrake, "brake"}}}};
inline const char* to_string(EmergencyStop e) {
  return kEmergencyStops.name(e);
}

/// How a mission ended.
enum class MissionStatus { kReached, kCollision, kTimeout, kStuck };
inline constexpr Choices<MissionStatus, 4> kMissionStatuses{{{{MissionStatus::kReached, "reached"},
                                                              {MissionStatus::kCollision, "collision"},
                                                              {MissionStatus::kTimeout, "timeout"},
                                                              {MissionStatus::kStuck, "stuck"}}}};
inline const char* to_string(MissionStatus s) {
  return kMissionStatuses.name(s);
}

struct MissionOptions {
  std::int64_t step_us = 10000;  ///< simulation step
  double sense_rate_hz = 20.0;   ///< sensing and map fusion
  double check_rate_hz = 20.0;   ///< collision check of the remaining trajectory
  SensorModel sensor;
  LatencyModel latency;
  Guide guide = Guide::kLine;
  double replan_distance_m = 1.5;  ///< replan once this far along the current trajectory
  double no_replan_goal_m = 2.0;   ///< no distance-triggered replanning this close to the goal
  double horizon_m = 7.5;          ///< local target distance along the guide
  double target_speed_fraction =
      1.0;                        ///< speed at a local target (not the goal) as a share of v_max (EGO: 1)
  double emergency_time_s = 1.0;  ///< a collision this soon ahead and no new plan: emergency stop
  double ceiling_m = 2.5;         ///< virtual ceiling of the vehicle's map (EGO)
  double inflate_m = 0.099;       ///< inflation of the vehicle's map for planning
  MapUpdate map_update = MapUpdate::kFirstHit;
  Tracking tracking = Tracking::kIdeal;
  double pd_kp = 5.8, pd_kv = 3.5, pd_lag_s = 1.0 / 30.0;  ///< PdTracker's gains and lag
  EmergencyStop emergency = EmergencyStop::kInstant;
  bool unknown_free = true;  ///< unknown voxels are free for planning (EGO)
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

/// Checks every numeric option of `o` against its range, and that the timers' periods are whole numbers of
/// simulation steps; throws UsageError naming the field. run_mission calls it; suites and the command
/// line call it to report their own names.
void validate_mission_options(const MissionOptions& o);

/// Every option as JSON, the one form mission reports and suites record (docs/missions.md "Options"):
/// sensor, latency (with the work profile in use) and pd as objects, choices by name.
nlohmann::json to_json(const MissionOptions& o);
nlohmann::json to_json(const SensorModel& s);

/// Loads a work profile named by a file in the JSON (relative to whatever the caller resolves against);
/// `where` is the field's path for messages.
using ProfileLoader = std::function<nlohmann::json(const std::string& file, const std::string& where)>;

/// Reads what to_json writes, starting from `defaults`: every key optional, an unknown key, a wrong type or
/// a value out of range an InputError at `where`.key. "sensor" may be a preset's name or an object (the
/// preset's fields, then the given ones), "latency" a mode's name or an object; a profile given as a file
/// needs `load`. Also reads the flat keys of earlier suites (ray_step_deg, range_noise_m,
/// drop_probability, wall_factor, budget_s, profile).
MissionOptions mission_options_from_json(const nlohmann::json& j, const std::string& where,
                                         const MissionOptions& defaults = {},
                                         const ProfileLoader& load = nullptr);

struct MissionResult {
  MissionStatus status = MissionStatus::kStuck;
  std::string message;
  nlohmann::json
      metrics;  ///< mission_time_s, flight_time_s, distance_m, average_speed_mps, ... (docs/missions.md)
  nlohmann::json trace;  ///< with MissionOptions::trace
};

/// A mission in flight, one simulation step at a time (run_mission steps one to its end). An embedding
/// program can step it and look at the vehicle and its map between steps. `truth`, `front` and `ego` must
/// outlive it; the options are copied (and validated: UsageError naming the field).
class MissionState {
 public:
  MissionState(const maps::VoxelGrid& truth, const maps::Vec3& start, const maps::Vec3& goal,
               planners::Planner* front, planners::trajopt::EgoOptimizer& ego, const MissionOptions& o);
  ~MissionState();
  MissionState(const MissionState&) = delete;
  MissionState& operator=(const MissionState&) = delete;

  /// One simulation step: switch to a finished plan, move, record, check for the end, sense, check the
  /// trajectory ahead, replan. The outcome once the mission has ended; no step after that.
  std::optional<MissionStatus> step();
  /// Simulated time of the current step, microseconds.
  std::int64_t time_us() const;
  /// The vehicle's state at the last step.
  const KinematicState& vehicle() const;
  /// What the vehicle knows of the world.
  const VehicleMap& vehicle_map() const;
  /// The outcome, metrics and trace; only once step() has returned an outcome.
  MissionResult result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Flies from start to goal (at rest) in `truth`. `front` is the front end (nullptr: EGO's polynomial
/// initialisation); `ego` the optimizer with its parameters.
MissionResult run_mission(const maps::VoxelGrid& truth, const maps::Vec3& start, const maps::Vec3& goal,
                          planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                          const MissionOptions& o);

}  // namespace sarbench::sim
