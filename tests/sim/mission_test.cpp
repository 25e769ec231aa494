// The closed-loop mission simulator: determinism, sensing, map building, replanning, termination, latency.
#include "sarbench/sim/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>

#include <tbb/global_control.h>

#include "sarbench/core/error.hpp"
#include "sarbench/planners/registry.hpp"
#include "tests/sim/test_world.hpp"

namespace sarbench::sim {
namespace {

using maps::Index3;
using maps::Vec3;
using maps::VoxelState;
using test::world;

MissionResult fly(const maps::VoxelGrid& w, const std::string& planner, MissionOptions o,
                  Vec3 start = Vec3(1, 2, 1), Vec3 goal = Vec3(19, 2, 1)) {
  auto front = planners::default_registry().create(planner);
  planners::trajopt::EgoOptimizer ego;
  return run_mission(w, start, goal, front.get(), ego, o);
}

// A timer whose period is not a whole number of simulation steps would never fire (timers fire on
// t % period == 0): such options, and values out of range, are refused with the option named.
TEST(Mission, OptionsOutOfRangeOrOffTheStepAreRefused) {
  MissionOptions o;
  EXPECT_NO_THROW(validate_mission_options(o));
  const auto refused = [](MissionOptions m, const std::string& field) {
    try {
      validate_mission_options(m);
    } catch (const UsageError& e) {
      EXPECT_EQ(e.where(), field) << e.what();
      return true;
    }
    return false;
  };
  MissionOptions m = o;
  m.sense_rate_hz = 30;  // 33,333 us: not a multiple of the 10,000 us step
  EXPECT_TRUE(refused(m, "sense_rate_hz"));
  m = o;
  m.check_rate_hz = 200;  // 5,000 us: shorter than the step
  EXPECT_TRUE(refused(m, "check_rate_hz"));
  m.step_us = 5000;
  EXPECT_FALSE(refused(m, "check_rate_hz"));
  m = o;
  m.horizon_m = -1;
  EXPECT_TRUE(refused(m, "horizon_m"));
  m = o;
  m.goal_tolerance_m = std::nan("");
  EXPECT_TRUE(refused(m, "goal_tolerance_m"));
  m = o;
  m.sensor.drop_probability = 1.5;
  EXPECT_TRUE(refused(m, "sensor.drop_probability"));
}

TEST(Mission, SameSeedSameTraceByteForByte) {
  const auto w = world(7.0);
  MissionOptions o;
  o.trace = true;
  o.sensor.ray_step_deg = 2.0;
  const MissionResult a = fly(w, "astar", o), b = fly(w, "astar", o);
  // Whatever the outcome (this flight rounds the wall's end with coarse 2-degree rays; it ends in
  // `reached` or, after some optimizer changes, `collision` with that end unseen), it is the same twice.
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  ASSERT_GE(a.metrics["replans"].get<int>(), 5) << to_string(a.status) << " " << a.message;  // a real flight
  nlohmann::json ma = a.metrics, mb = b.metrics;
  for (auto* m : {&ma, &mb}) m->erase("wall_planning_seconds"), m->erase("simulation_wall_seconds");
  EXPECT_EQ(a.trace.dump(), b.trace.dump());
  EXPECT_EQ(ma.dump(), mb.dump());
}

TEST(Mission, TheDepthImageDoesNotDependOnTheThreadCount) {
  // The rays of a frame are traced in parallel (oneTBB); one thread gives the same flight bit for bit.
  const auto w = world(7.0);
  MissionOptions o;
  o.trace = true;
  o.sensor.ray_step_deg = 1.0;
  const MissionResult many = fly(w, "astar", o);
  MissionResult one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = fly(w, "astar", o);
  }
  EXPECT_EQ(many.trace.dump(), one.trace.dump());
  EXPECT_EQ(many.metrics["distance_m"], one.metrics["distance_m"]);
}

// Stepping a mission by hand is run_mission: the same outcome and trace; the clock advances by the step;
// the vehicle's map grows as it senses; no step after the end.
TEST(Mission, SteppingByHandIsRunMission) {
  const auto w = world(7.0);
  MissionOptions o;
  o.trace = true;
  o.sensor.ray_step_deg = 2.0;
  const MissionResult whole = fly(w, "astar", o);
  auto front = planners::default_registry().create("astar");
  planners::trajopt::EgoOptimizer ego;
  MissionState m(w, Vec3(1, 2, 1), Vec3(19, 2, 1), front.get(), ego, o);
  std::optional<MissionStatus> end;
  std::int64_t steps = 0, known_before = 0;
  bool map_grew = false;
  while (!(end = m.step())) {
    ++steps;
    EXPECT_EQ(m.time_us(), steps * o.step_us);
    map_grew = map_grew || m.vehicle_map().known() > known_before;
    known_before = m.vehicle_map().known();
  }
  EXPECT_TRUE(map_grew);
  EXPECT_EQ(*end, whole.status);
  const MissionResult r = m.result();
  EXPECT_EQ(r.trace.dump(), whole.trace.dump());
  EXPECT_EQ(r.metrics["distance_m"], whole.metrics["distance_m"]);
  EXPECT_EQ(r.metrics["mission_duration_s"].get<double>(), static_cast<double>(m.time_us()) * 1e-6);
  EXPECT_THROW(m.step(), std::logic_error);
}

TEST(Mission, EmptyWorldIsCrossedNearMaxSpeed) {
  MissionOptions o;
  o.sensor.ray_step_deg = 2.0;
  const MissionResult r = fly(world(), "bidir_astar", o);
  ASSERT_EQ(r.status, MissionStatus::kReached) << r.message;
  EXPECT_GT(r.metrics["average_speed_mps"].get<double>(), 1.3);  // 18 m from rest to rest at v_max 2, a_max 3
  EXPECT_EQ(r.metrics["failed_plans"], 0);
  EXPECT_GT(r.metrics["min_clearance_m"].get<double>(), 0.5);
}

TEST(Mission, AWallUnknownAtTheStartIsDiscoveredAndPassed) {
  const auto w = world(7.0);  // gap at y 7-10 m
  MissionOptions o;
  o.trace = true;
  o.sensor.ray_step_deg = 1.0;
  const MissionResult r = fly(w, "astar", o);
  ASSERT_EQ(r.status, MissionStatus::kReached) << r.message;
  EXPECT_GT(r.metrics["distance_m"].get<double>(), 20.0);  // around the wall, not through it
  std::set<std::string> reasons;
  for (const auto& e : r.trace["events"]) reasons.insert(e["reason"].get<std::string>());
  EXPECT_TRUE(reasons.count("start"));
  EXPECT_TRUE(reasons.count("distance"));
  EXPECT_TRUE(reasons.count("collision_ahead")) << r.trace["events"].dump().substr(0, 500);
  EXPECT_GT(r.metrics["min_clearance_m"].get<double>(), 0.15);
}

TEST(Mission, FailedPlansNameTheOptimizerOnce) {
  const auto w = world(7.0);
  MissionOptions o;
  o.trace = true;
  o.sensor.ray_step_deg = 2.0;
  o.timeout_s = 20.0;
  auto front = planners::default_registry().create("astar");
  planners::trajopt::EgoOptimizer ego;  // no rebound and no fallback: plans through the found wall fail
  ego.options().max_rebounds = 0;
  ego.options().path_fallback = false;
  const MissionResult r = run_mission(w, Vec3(1, 2, 1), Vec3(19, 2, 1), front.get(), ego, o);
  std::set<std::string> statuses;
  for (const auto& e : r.trace["events"])
    if (e.contains("status")) statuses.insert(e["status"].get<std::string>());
  EXPECT_TRUE(statuses.count("optimizer_failed")) << r.trace["events"].dump().substr(0, 500);
  for (const std::string& st : statuses) EXPECT_EQ(st.find("optimizer_optimizer"), std::string::npos) << st;
}

TEST(Mission, TimeoutAndStuckAreDetected) {
  MissionOptions o;
  o.sensor.ray_step_deg = 2.0;
  o.timeout_s = 3.0;
  EXPECT_EQ(fly(world(), "astar", o).status, MissionStatus::kTimeout);
  o.timeout_s = 60.0;
  const MissionResult blocked = fly(world(10.0), "astar", o);  // a wall from side to side
  EXPECT_EQ(blocked.status, MissionStatus::kStuck) << blocked.message;
}

TEST(Mission, LatencyModelMakesASlowerFrontEndWait) {
  MissionOptions o;
  o.sensor.ray_step_deg = 2.0;
  const MissionResult fast = fly(world(7.0), "astar", o), slow = fly(world(7.0), "dijkstra", o);
  // The latencies compared below do not depend on how the flights end (see SameSeedSameTraceByteForByte).
  ASSERT_GE(fast.metrics["replans"].get<int>(), 5) << to_string(fast.status) << " " << fast.message;
  ASSERT_GE(slow.metrics["replans"].get<int>(), 5) << to_string(slow.status) << " " << slow.message;
  EXPECT_GT(slow.metrics["first_plan_latency_s"].get<double>(),
            fast.metrics["first_plan_latency_s"].get<double>());
  // Per plan (the totals also depend on how many replans each flight needed): 0.089 s vs 0.024 s.
  const auto per_plan = [](const MissionResult& r) {
    return r.metrics["modelled_planning_s"].get<double>() / r.metrics["replans"].get<double>();
  };
  EXPECT_GT(per_plan(slow), 3 * per_plan(fast));
  EXPECT_GT(slow.metrics["hover_before_motion_s"].get<double>(),
            fast.metrics["hover_before_motion_s"].get<double>());
  // With a fixed budget the front ends wait the same.
  o.latency.mode = LatencyMode::kBudget;
  o.latency.budget_s = 0.5;
  const MissionResult b = fly(world(), "astar", o);
  EXPECT_NEAR(b.metrics["first_plan_latency_s"].get<double>(), 0.5, 1e-12);
  EXPECT_GE(b.metrics["hover_before_motion_s"].get<double>(), 0.5);
}

TEST(Mission, PdTrackingFollowsTheTrajectoryClosely) {
  MissionOptions o;
  o.sensor.ray_step_deg = 2.0;
  o.tracking = Tracking::kPd;
  const MissionResult r = fly(world(7.0), "astar", o);
  ASSERT_EQ(r.status, MissionStatus::kReached) << r.message;
  EXPECT_GT(r.metrics["max_tracking_error_m"].get<double>(), 0.0);
  EXPECT_LT(r.metrics["max_tracking_error_m"].get<double>(), 0.3);
}

TEST(Mission, DroppedFramesAreSeeded) {
  MissionOptions o;
  o.sensor.ray_step_deg = 2.0;
  o.sensor.drop_probability = 0.5;
  o.seed = 9;
  const MissionResult a = fly(world(7.0), "astar", o), b = fly(world(7.0), "astar", o);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.metrics["known_voxels"], b.metrics["known_voxels"]);
  o.sensor.drop_probability = 0.0;
  EXPECT_NE(fly(world(7.0), "astar", o).metrics["known_voxels"], a.metrics["known_voxels"]);
}

}  // namespace
}  // namespace sarbench::sim
