// Mission options as JSON: the one form reports and suites record, read back strictly, and every option
// read reaching the flight.
#include <gtest/gtest.h>

#include "sarbench/core/error.hpp"
#include "sarbench/planners/registry.hpp"
#include "sarbench/sim/mission.hpp"
#include "tests/sim/test_world.hpp"

namespace sarbench::sim {
namespace {

using maps::Vec3;

std::string error_of(const nlohmann::json& j) {
  try {
    mission_options_from_json(j, "m");
  } catch (const InputError& e) {
    return e.where() + ": " + e.what();
  }
  return "no error";
}

// Options far from the defaults, every field changed.
MissionOptions unusual() {
  MissionOptions o;
  o.step_us = 5000;
  o.sense_rate_hz = 10;
  o.check_rate_hz = 40;
  o.trace_rate_hz = 5;
  o.sensor = sensor_preset(SensorPreset::kEgo);
  o.sensor.max_range_m = 4.0;
  o.sensor.drop_probability = 0.1;
  o.latency.mode = LatencyMode::kBudget;
  o.latency.budget_s = 0.2;
  o.latency.wall_factor = 2.0;
  o.guide = Guide::kFrontEnd;
  o.replan_distance_m = 1.0;
  o.no_replan_goal_m = 1.0;
  o.horizon_m = 5.0;
  o.target_speed_fraction = 0.5;
  o.emergency_time_s = 0.5;
  o.ceiling_m = 2.0;
  o.inflate_m = 0.2;
  o.map_update = MapUpdate::kOctomap;
  o.tracking = Tracking::kPd;
  o.pd_kp = 4.0;
  o.pd_kv = 3.0;
  o.pd_lag_s = 0.05;
  o.emergency = EmergencyStop::kBrake;
  o.unknown_free = false;
  o.goal_tolerance_m = 0.2;
  o.radius_m = 0.1;
  o.safety_distance_m = 0.4;
  o.timeout_s = 50;
  o.stuck_window_s = 8;
  o.stuck_progress_m = 0.4;
  o.max_failed_plans = 10;
  o.max_emergency_stops = 3;
  o.plan_time_limit_s = 2.0;
  o.trace = true;
  o.seed = 77;
  return o;
}

TEST(MissionOptions, JsonRoundTripsEveryOption) {
  const nlohmann::json defaults = to_json(MissionOptions{});
  const nlohmann::json j = to_json(unusual());
  // Every key (and every sensor, latency and pd field) differs from the default: the test sees them all.
  for (const auto& [k, v] : j.items()) {
    if (k == "latency") {
      for (const char* f : {"mode", "wall_factor", "budget_s"}) EXPECT_NE(v[f], defaults[k][f]) << f;
    } else if (k == "sensor") {
      for (const char* f :
           {"preset", "occlusion", "min_range_m", "max_range_m", "max_dz_m", "drop_probability"})
        EXPECT_NE(v[f], defaults[k][f]) << f;
    } else {
      EXPECT_NE(v, defaults[k]) << k;
    }
  }
  EXPECT_EQ(to_json(mission_options_from_json(j, "m")), j);
  EXPECT_EQ(to_json(mission_options_from_json(nlohmann::json::object(), "m")), defaults);
}

TEST(MissionOptions, ShortFormsAndEarlierFlatKeys) {
  // A preset's name and a latency mode's name; an object starts from its preset.
  const MissionOptions a = mission_options_from_json({{"sensor", "fastplanner"}, {"latency", "zero"}}, "m");
  EXPECT_TRUE(a.sensor.half_space);
  EXPECT_EQ(a.latency.mode, LatencyMode::kZero);
  const MissionOptions b =
      mission_options_from_json({{"sensor", {{"preset", "ego"}, {"max_range_m", 3.0}}}}, "m");
  EXPECT_EQ(b.sensor.max_dz_m, 2.89);
  EXPECT_EQ(b.sensor.max_range_m, 3.0);
  // The flat keys of suites recorded before (reports replay from them).
  const MissionOptions c = mission_options_from_json(
      {{"sensor", "d435i"}, {"ray_step_deg", 1.0}, {"latency", "budget"}, {"budget_s", 0.3}}, "m");
  EXPECT_EQ(c.sensor.ray_step_deg, 1.0);
  EXPECT_EQ(c.latency.budget_s, 0.3);
}

TEST(MissionOptions, ErrorsNameTheField) {
  EXPECT_EQ(error_of({{"horizon", 3}}), "m.horizon: unknown key");
  EXPECT_EQ(error_of({{"sensor", {{"fov", 3}}}}), "m.sensor.fov: unknown key");
  EXPECT_EQ(error_of({{"sensor", "kinect"}}), "m.sensor: expected d435i, ego or fastplanner, got 'kinect'");
  EXPECT_EQ(error_of({{"guide", "spline"}}), "m.guide: expected line or frontend, got 'spline'");
  EXPECT_EQ(error_of({{"step_us", 0.5}}), "m.step_us: expected an integer");
  EXPECT_EQ(error_of({{"seed", -1}}), "m.seed: expected a non-negative integer");
  EXPECT_EQ(error_of({{"pd", {{"kp", "high"}}}}), "m.pd.kp: expected a number");
  EXPECT_EQ(error_of({{"pd", {{"kp", -1}}}}), "m.pd.kp: expected a value in [0, 1e+06], got -1");
  EXPECT_EQ(error_of({{"latency", {{"budget_s", -1}}}}),
            "m.latency.budget_s: expected a value in [0, 1e+06], got -1");
  EXPECT_EQ(error_of({{"latency", {{"profile", "p.json"}}}}),
            "m.latency.profile: expected a work profile object (sarbench calibrate)");
  EXPECT_EQ(error_of({{"latency", {{"profile", {{"front_end", 1}}}}}}).substr(0, 30),
            "m.latency.profile: front_end: ");
  EXPECT_EQ(
      error_of({{"sensor", {{"max_dz_m", 2}}}}),
      "m.sensor.max_dz_m: applies to sensors without occlusion only (the depth camera sees its frustum)");
  EXPECT_EQ(error_of({{"sensor", {{"preset", "ego"}, {"range_noise_m", 0.1}}}}),
            "m.sensor.range_noise_m: applies to the depth camera (occlusion) only");
  EXPECT_EQ(error_of({{"sensor", {{"hfov_deg", 179}}}}),
            "m.sensor.hfov_deg: expected a value in [0.001, 170], got 179");
  EXPECT_NE(error_of({{"sensor", {{"ray_step_deg", 0.01}}}}).find("over the limit"), std::string::npos);
  EXPECT_EQ(error_of({{"sense_rate_hz", 30}}).substr(0, 15), "m.sense_rate_hz");
}

// What the reader reads is what flies: options that were only in the mission report before (the step, the
// rates, the target speed, the sensor's range) change the flight when set in JSON.
TEST(MissionOptions, EveryReadOptionReachesTheFlight) {
  const auto w = test::world(7.0);
  const auto fly = [&](const nlohmann::json& j) {
    auto front = planners::default_registry().create("astar");
    planners::trajopt::EgoOptimizer ego;
    const MissionOptions o = mission_options_from_json(j, "m", {}, nullptr);
    return run_mission(w, Vec3(1, 2, 1), Vec3(19, 2, 1), front.get(), ego, o).metrics;
  };
  const nlohmann::json base = {{"sensor", {{"preset", "d435i"}, {"ray_step_deg", 2.0}}}};
  const nlohmann::json m0 = fly(base);
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"step_us", 25000}, {"sense_rate_hz", 10.0}, {"target_speed_fraction", 0.5}, {"horizon_m", 4.0}}) {
    nlohmann::json j = base;
    j[key] = value;
    EXPECT_NE(fly(j)["mission_duration_s"], m0["mission_duration_s"]) << key;
  }
  nlohmann::json j = base;
  j["sensor"]["max_range_m"] = 3.0;
  EXPECT_NE(fly(j)["known_voxels"], m0["known_voxels"]);
}

}  // namespace
}  // namespace sarbench::sim
