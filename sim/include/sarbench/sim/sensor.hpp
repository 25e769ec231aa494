#pragma once
// What the vehicle sees each frame: a depth camera (rays through the TRUE world, occlusion) or the
// reference simulators' sensed regions (everything within range, seen through walls), fused into the
// vehicle's map.

#include <cstdint>
#include <string>

#include "sarbench/core/choices.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/maps/voxel_grid.hpp"
#include "sarbench/sim/clearance.hpp"
#include "sarbench/sim/vehicle_map.hpp"

namespace sarbench::sim {

/// d435i (87 x 58 degrees, 0.2-5 m, occlusion), ego (a 120-degree cone, 5 m, |dz| <= 2.89 m, no
/// occlusion), fastplanner (the half space in front, 5 m, |dz| <= 1.34 m, no occlusion).
enum class SensorPreset { kD435i, kEgo, kFastPlanner };
inline constexpr Choices<SensorPreset, 3> kSensorPresets{{{{SensorPreset::kD435i, "d435i"},
                                                           {SensorPreset::kEgo, "ego"},
                                                           {SensorPreset::kFastPlanner, "fastplanner"}}}};
inline const char* to_string(SensorPreset p) {
  return kSensorPresets.name(p);
}

struct SensorModel {
  SensorPreset preset = SensorPreset::kD435i;  ///< the preset the fields below started from
  /// A depth camera (rays stop at the first occupied voxel of the TRUE world), or, without occlusion, the
  /// reference simulators' region seen through walls: a cone of full angle hfov_deg (EGO), or with
  /// half_space everything in front of the vehicle (Fast-Planner).
  bool occlusion = true;
  double hfov_deg = 87.0, vfov_deg = 58.0;  ///< the camera's field of view; a cone's angle is hfov_deg
  double min_range_m = 0.2, max_range_m = 5.0;
  double ray_step_deg = 0.5;      ///< angular spacing of the camera's rays
  bool half_space = false;        ///< (without occlusion)
  double max_dz_m = 1e9;          ///< only voxels within this height difference (without occlusion)
  double range_noise_m = 0.0;     ///< seeded Gaussian noise on each ray's hit distance (the camera)
  double drop_probability = 0.0;  ///< seeded dropped frames
};
/// The model of a preset.
SensorModel sensor_preset(SensorPreset p);

/// The largest depth image a frame may trace (2^22 pixels, about 4 M rays: the d435i model at 0.05 degrees
/// is 2.8 M).
inline constexpr std::int64_t kMaxDepthPixels = std::int64_t{1} << 22;
/// Pixels of the depth image of an occluding sensor (0 for the others).
std::int64_t depth_image_pixels(const SensorModel& s);

/// Checks every field of `s` against its range (a depth camera's field of view below 180 degrees and its
/// image at most kMaxDepthPixels); throws UsageError naming the field ("sensor.ray_step_deg").
void validate_sensor(const SensorModel& s);

/// One sensor frame from p looking along yaw (radians), fused into `map`. Occluding sensors: a depth image
/// (one ray per pixel, traced on `truth`'s clearance field), then every voxel of the frustum whose centre
/// lies in front of its pixel's depth (by half a voxel) is marked free, and each ray's hit voxel occupied;
/// free marking never clears an occupied voxel of the true world (the camera would have seen its surface).
/// Range noise is drawn from `rng` in pixel order; the result does not depend on the thread count.
void sense(const maps::VoxelGrid& truth, const Clearance& truth_clearance, VehicleMap& map,
           const maps::Vec3& p, double yaw, const SensorModel& s, Rng& rng);

/// `frames` sensor frames from p looking along yaw into an empty map: what the sensor sees of `truth`, as a
/// grid of the same geometry (unknown where unseen).
maps::VoxelGrid sense_frame(const maps::VoxelGrid& truth, const maps::Vec3& p, double yaw,
                            const SensorModel& s, std::uint64_t seed = 1,
                            MapUpdate map_update = MapUpdate::kFirstHit, int frames = 1);

}  // namespace sarbench::sim
