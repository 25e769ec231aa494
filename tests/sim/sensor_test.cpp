// The sensor models: occlusion, the reference simulators' regions, map update models, seeded noise.
#include "sarbench/sim/sensor.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <optional>
#include <vector>

#include "sarbench/core/error.hpp"
#include "sim/src/ray_tracer.hpp"
#include "tests/sim/test_world.hpp"

namespace sarbench::sim {
namespace {

using maps::Index3;
using maps::Vec3;
using maps::VoxelState;
using test::world;

TEST(Sensor, AWallHidesWhatIsBehindIt) {
  maps::VoxelGrid w = world(10.0);  // a full wall at x = 10..10.3 m
  for (int y = 40; y < 60; ++y)     // and a pillar behind it
    for (int z = 0; z < 30; ++z) w.set_state(Index3(125, y, z), VoxelState::kOccupied);
  const Vec3 p(8.0, 5.0, 1.0);
  const maps::VoxelGrid seen = sense_frame(w, p, 0.0, sensor_preset(SensorPreset::kD435i));
  EXPECT_EQ(seen.state(Index3(100, 50, 10)), VoxelState::kOccupied);  // the wall's face
  EXPECT_EQ(seen.state(Index3(95, 50, 10)), VoxelState::kFree);       // in front of it
  EXPECT_EQ(seen.state(Index3(125, 50, 10)), VoxelState::kUnknown);   // the pillar behind it
  EXPECT_EQ(seen.state(Index3(115, 50, 10)), VoxelState::kUnknown);
  EXPECT_EQ(seen.state(Index3(70, 50, 10)), VoxelState::kUnknown);  // behind the camera
  // EGO's simulator sees through walls.
  const maps::VoxelGrid cone = sense_frame(w, p, 0.0, sensor_preset(SensorPreset::kEgo));
  EXPECT_EQ(cone.state(Index3(115, 50, 10)), VoxelState::kFree);
  EXPECT_EQ(cone.state(Index3(125, 50, 10)), VoxelState::kOccupied);
}

TEST(Sensor, LogOddsNeedsRepeatedHits) {
  maps::VoxelGrid w = world(10.0);
  const Vec3 p(8.0, 5.0, 1.0);
  const Index3 face(100, 50, 10), before(95, 50, 10);
  const SensorModel s = sensor_preset(SensorPreset::kD435i);
  EXPECT_EQ(sense_frame(w, p, 0.0, s, 1, MapUpdate::kFirstHit, 1).state(face), VoxelState::kOccupied);
  // EGO's log-odds: one hit (0.62) stays under the occupancy threshold (1.39); three hits pass it.
  EXPECT_EQ(sense_frame(w, p, 0.0, s, 1, MapUpdate::kEgo, 1).state(face), VoxelState::kFree);
  EXPECT_EQ(sense_frame(w, p, 0.0, s, 1, MapUpdate::kEgo, 3).state(face), VoxelState::kOccupied);
  EXPECT_EQ(sense_frame(w, p, 0.0, s, 1, MapUpdate::kEgo, 3).state(before), VoxelState::kFree);
  // OctoMap's: one hit (0.85) is over its threshold (0).
  EXPECT_EQ(sense_frame(w, p, 0.0, s, 1, MapUpdate::kOctomap, 1).state(face), VoxelState::kOccupied);
}

TEST(Sensor, RangeNoiseIsSeeded) {
  const maps::VoxelGrid w = world(10.0);
  SensorModel s = sensor_preset(SensorPreset::kD435i);
  s.ray_step_deg = 1.0;
  s.range_noise_m = 0.2;
  const Vec3 p(8.0, 5.0, 1.0);
  EXPECT_TRUE(sense_frame(w, p, 0.0, s, 3) == sense_frame(w, p, 0.0, s, 3));
  EXPECT_FALSE(sense_frame(w, p, 0.0, s, 3) == sense_frame(w, p, 0.0, s, 4));
  s.range_noise_m = 0.0;
  EXPECT_FALSE(sense_frame(w, p, 0.0, s, 3) ==
               sense_frame(w, p, 0.0, sensor_preset(SensorPreset::kD435i), 3));  // ray spacing
}

// The ray tracer's sphere steps and voxel walk against an exact oracle: the slab intersection of the ray
// with every occupied voxel's cube, the nearest entry within range (or none), for rays in every direction.
TEST(Sensor, RayTracerFindsTheNearestOccupiedVoxelExactly) {
  maps::VoxelGrid w = world(7.0);
  for (int y = 30; y < 40; ++y)  // a post in front of the wall
    for (int z = 0; z < 20; ++z) w.set_state(Index3(80, y, z), VoxelState::kOccupied);
  const Clearance field(w);
  const maps::GridGeometry& g = w.geometry();
  std::vector<Index3> occupied;
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x)
        if (w.occupied(Index3(x, y, z))) occupied.emplace_back(x, y, z);
  const Vec3 p(6.05, 3.53, 1.21);
  const double range = 6.0;
  const detail::RayTracer tracer(g, field, p, range);
  Rng rng(5);
  int hits = 0;
  for (int k = 0; k < 1000; ++k) {
    Vec3 d(rng.normal(), rng.normal(), 0.3 * rng.normal());
    d.normalize();
    std::optional<detail::RayHit> hit;
    tracer.trace(&d, 1, &hit);
    double best = std::numeric_limits<double>::infinity();
    for (const Index3& i : occupied) {  // slab test of the cube of voxel i
      const Vec3 lo = g.origin + i.cast<double>() * g.resolution, hi = lo + Vec3::Constant(g.resolution);
      double t0 = 0, t1 = range;
      for (int a = 0; a < 3; ++a) {
        const double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      if (t0 <= t1) best = std::min(best, t0);
    }
    // Whether a ray leaving the grid before the range hits nothing either way: the world's walls are open.
    if (!hit) {
      EXPECT_FALSE(best <= range - 1e-9) << k << ": missed an entry at " << best;
      continue;
    }
    ++hits;
    EXPECT_NEAR(hit->t, best, 1e-9) << k;
    EXPECT_TRUE(w.occupied(hit->voxel)) << k;
  }
  EXPECT_GT(hits, 150);  // the rays do meet the wall and the post
}

// Sixteen rays traced together give what each gives alone.
TEST(Sensor, RayGroupsEqualSingleRays) {
  const maps::VoxelGrid w = world(7.0);
  const Clearance field(w);
  const detail::RayTracer tracer(w.geometry(), field, Vec3(6.0, 3.0, 1.0), 5.0);
  std::vector<Vec3> dirs;
  for (int k = 0; k < detail::RayTracer::kGroup; ++k)
    dirs.push_back(Vec3(std::cos(0.1 * k - 0.8), std::sin(0.1 * k - 0.8), 0.02 * k).normalized());
  std::vector<std::optional<detail::RayHit>> group(dirs.size());
  tracer.trace(dirs.data(), static_cast<int>(dirs.size()), group.data());
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    std::optional<detail::RayHit> alone;
    tracer.trace(&dirs[k], 1, &alone);
    ASSERT_EQ(alone.has_value(), group[k].has_value()) << k;
    if (alone) {
      EXPECT_EQ(alone->voxel, group[k]->voxel);
      EXPECT_EQ(alone->t, group[k]->t);
    }
  }
}

TEST(Sensor, PresetsAreNamedOnce) {
  EXPECT_EQ(sensor_preset(SensorPreset::kEgo).max_dz_m, 2.89);
  EXPECT_FALSE(sensor_preset(SensorPreset::kFastPlanner).occlusion);
  EXPECT_EQ(sensor_preset(kSensorPresets.parse("fastplanner", "sensor")).preset, SensorPreset::kFastPlanner);
  try {
    kSensorPresets.parse("kinect", "sensor");
    ADD_FAILURE() << "kinect parsed";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.where(), "sensor");
    EXPECT_STREQ(e.what(), "expected d435i, ego or fastplanner, got 'kinect'");
  }
  for (const auto& e : kSensorPresets.entries) EXPECT_STREQ(to_string(e.value), e.name);
}

}  // namespace
}  // namespace sarbench::sim
