#include "sarbench/sim/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/maps/collision_map.hpp"
#include "sarbench/planners/params.hpp"
#include "sarbench/planners/trajopt/bspline.hpp"
#include "sarbench/sim/clearance.hpp"
#include "sarbench/sim/tracking.hpp"
#include "sarbench/sim/vehicle_map.hpp"

namespace sarbench::sim {

using maps::Index3;
using maps::Vec3;
using Bspline = planners::trajopt::UniformBspline;

namespace {

double seconds(std::int64_t us) {
  return static_cast<double>(us) * 1e-6;
}
std::int64_t micros(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e6));
}
nlohmann::json v3(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

void validate_mission_options(const MissionOptions& o) {
  const auto range = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))  // NaN fails too
      throw UsageError(field, "expected a value in [" + planners::format_double(lo) + ", " +
                                  planners::format_double(hi) + "], got " + planners::format_double(v));
  };
  if (o.step_us < 100 || o.step_us > 1000000)
    throw UsageError("step_us", "expected 100 to 1000000 microseconds, got " + std::to_string(o.step_us));
  range("sense_rate_hz", o.sense_rate_hz, 1e-3, 1e6);
  range("check_rate_hz", o.check_rate_hz, 1e-3, 1e6);
  range("trace_rate_hz", o.trace_rate_hz, 1e-3, 1e6);
  // Timers fire on the simulation steps whose time is a multiple of their period: a period that is not a
  // whole number of steps would silently never fire.
  for (const auto& [field, hz] : {std::pair<const char*, double>{"sense_rate_hz", o.sense_rate_hz},
                                  {"check_rate_hz", o.check_rate_hz},
                                  {"trace_rate_hz", o.trace_rate_hz}}) {
    const std::int64_t period = micros(1.0 / hz);
    if (period < o.step_us || period % o.step_us != 0)
      throw UsageError(field, "its period (" + std::to_string(period) +
                                  " us) must be a whole multiple of the simulation step (" +
                                  std::to_string(o.step_us) + " us)");
  }
  range("replan_distance_m", o.replan_distance_m, 1e-3, 1e6);
  range("no_replan_goal_m", o.no_replan_goal_m, 0, 1e6);
  range("horizon_m", o.horizon_m, 0.1, 1e6);
  range("target_speed_fraction", o.target_speed_fraction, 0, 1);
  range("emergency_time_s", o.emergency_time_s, 0, 1e6);
  range("ceiling_m", o.ceiling_m, -1e6, 1e6);
  range("inflate_m", o.inflate_m, 0, 100);
  range("goal_tolerance_m", o.goal_tolerance_m, 1e-3, 1e6);
  range("radius_m", o.radius_m, 0, 100);
  range("safety_distance_m", o.safety_distance_m, 0, 1e6);
  if (o.timeout_s != -1) range("timeout_s", o.timeout_s, 1e-3, 1e9);
  range("stuck_window_s", o.stuck_window_s, 1e-3, 1e9);
  range("stuck_progress_m", o.stuck_progress_m, 0, 1e6);
  range("plan_time_limit_s", o.plan_time_limit_s, 1e-6, 1e6);
  range("pd_kp", o.pd_kp, 0, 1e6);
  range("pd_kv", o.pd_kv, 0, 1e6);
  range("pd_lag_s", o.pd_lag_s, 0, 10);
  range("wall_factor", o.latency.wall_factor, 0, 1e6);
  range("budget_s", o.latency.budget_s, 0, 1e6);
  if (o.max_failed_plans < 1) throw UsageError("max_failed_plans", "expected at least 1");
  if (o.max_emergency_stops < 0) throw UsageError("max_emergency_stops", "expected at least 0");
  range("sensor.hfov_deg", o.sensor.hfov_deg, 1e-3, 360);
  range("sensor.vfov_deg", o.sensor.vfov_deg, 1e-3, 180);
  range("sensor.min_range_m", o.sensor.min_range_m, 0, 1e6);
  range("sensor.max_range_m", o.sensor.max_range_m, std::max(1e-3, o.sensor.min_range_m), 1e6);
  range("sensor.ray_step_deg", o.sensor.ray_step_deg, 1e-3, 90);
  range("sensor.range_noise_m", o.sensor.range_noise_m, 0, 100);
  range("sensor.drop_probability", o.sensor.drop_probability, 0, 1);
}

MissionResult run_mission(const maps::VoxelGrid& truth, const Vec3& start, const Vec3& goal,
                          planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                          const MissionOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  validate_mission_options(o);
  const maps::GridGeometry& g = truth.geometry();
  MissionResult out;
  Rng rng(o.seed);
  VehicleMap vmap(g, o.ceiling_m, o.map_update);
  PdTracker tracker(start, o.pd_kp, o.pd_kv, o.pd_lag_s);  // the tracked vehicle (tracking pd)
  const Clearance clearance(truth);
  const double vmax = ego.options().max_vel;
  const double distance0 = (goal - start).norm();
  const double timeout_s = o.timeout_s > 0 ? o.timeout_s : 10.0 + 5.0 * distance0 / vmax;
  const std::int64_t sense_us = micros(1.0 / o.sense_rate_hz), check_us = micros(1.0 / o.check_rate_hz),
                     trace_us = micros(1.0 / o.trace_rate_hz);
  maps::InflationOptions inflation;
  inflation.radius_m = o.inflate_m;
  const maps::UnknownPolicy unknown =
      o.unknown_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kOccupied;
  std::optional<maps::CollisionMap> plan_map;
  const auto planning_map = [&]() -> const maps::CollisionMap& {
    if (!plan_map || vmap.dirty()) {
      plan_map.emplace(vmap.grid(), inflation, unknown);
      vmap.clean();
    }
    return *plan_map;
  };

  Reference act;
  act.hover = start;
  struct Pending {
    Bspline traj;
    std::int64_t t0_us, ready_us;
  };
  std::optional<Pending> pending;
  double yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  double last_latency_s = 0.0, modelled_total = 0.0, wall_planning = 0.0, first_latency = -1.0,
         max_jump = 0.0;
  int replans = 0, failed = 0, emergencies = 0;
  double distance = 0.0, int_jerk = 0.0, int_acc = 0.0, min_clear = 1e9, sum_clear = 0.0, unsafe_s = 0.0;
  std::int64_t steps = 0, first_motion_us = -1;
  bool blocked_ahead = false;
  double blocked_in_s = 1e9;
  KinematicState prev = act.at(0);
  nlohmann::json states = nlohmann::json::array(), events = nlohmann::json::array();
  double best_dist = distance0, window_best = distance0;
  std::int64_t window_start_us = 0;
  const double dt = seconds(o.step_us);
  const Vec3 line_u = distance0 > 0 ? Vec3((goal - start) / distance0) : Vec3::UnitX();

  int consecutive_failures = 0;
  // EGO's retries vary the problem; here a failed plan halves the horizon of the next one (down to 1 m).
  const auto horizon = [&] {
    return std::max(1.0, o.horizon_m * std::pow(0.5, std::min(consecutive_failures, 8)));
  };
  const auto local_target = [&](const Vec3& p) {
    const double h = horizon();
    if ((goal - p).norm() <= h) return goal;
    const double s0 = (p - start).dot(line_u);
    const Vec3 foot = start + s0 * line_u;
    const double dperp = (p - foot).norm();
    if (dperp >= h) return Vec3(p + (foot - p).normalized() * h);  // back towards the line
    const double s = std::min(distance0, s0 + std::sqrt(h * h - dperp * dperp));
    return Vec3(start + s * line_u);
  };

  // After a failed plan, a local target the vehicle has not seen free (often the unseen inside of an obstacle
  // on the line, which no plan can reach) moves to the nearest voxel seen free and not blocked within 1 m.
  const auto seen_target = [&](const Vec3& t, const maps::CollisionMap& map) {
    const Index3 c = g.index_of(t);
    if (!g.in_bounds(c) || (vmap.seen_free(c) && !map.blocked(c.x(), c.y(), c.z()))) return t;
    const int r = static_cast<int>(std::ceil(1.0 / g.resolution));
    double best = std::numeric_limits<double>::infinity();
    Vec3 moved = t;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const Index3 i = c + Index3(dx, dy, dz);
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 >= best || d2 > r * r || !g.in_bounds(i) || !vmap.seen_free(i) ||
              map.blocked(i.x(), i.y(), i.z()))
            continue;
          best = d2;
          moved = g.center(i);
        }
    return moved;
  };

  // One replan from the state predicted at now + the last latency. Returns false when it failed.
  const auto replan = [&](std::int64_t now_us, const char* reason) {
    const std::int64_t t0_us = now_us + micros(last_latency_s);
    const KinematicState s0 = act.at(t0_us);
    const maps::CollisionMap& map = planning_map();
    Vec3 target = o.guide == Guide::kFrontEnd ? goal : local_target(s0.p);
    if (consecutive_failures > 0 && target != goal) target = seen_target(target, map);
    const auto wt = std::chrono::steady_clock::now();
    planners::trajopt::EgoProblem prob;
    prob.map = &map;
    prob.start = s0.p;
    prob.start_vel = s0.v;
    prob.start_acc = s0.a;
    std::int64_t expansions = 0;
    nlohmann::json path = nlohmann::json::array();
    std::string status = "ok";
    Vec3 end = target;
    // After a failed plan every other attempt uses EGO's own polynomial initialisation (EGO's retries).
    const bool use_front = front && consecutive_failures % 2 == 0;
    if (use_front) {
      planners::PlanningProblem pp;
      pp.map = &map;
      pp.start = s0.p;
      pp.goal = target;
      pp.start_velocity = s0.v;
      pp.start_acceleration = s0.a;
      pp.snap_radius_m = 1.0;
      pp.seed = mix_seed(o.seed, static_cast<std::uint64_t>(replans + failed));
      const planners::PlanResult fr =
          front->solve(pp, planners::Termination::after_seconds(o.plan_time_limit_s));
      expansions = fr.counters.expansions;
      if (!fr.solved()) {
        status = std::string("front_end_") + planners::to_string(fr.status);
      } else {
        std::vector<Vec3> wp = fr.waypoints;
        if (o.guide == Guide::kFrontEnd) {  // cut the path at horizon_m of arc length
          std::vector<Vec3> cut = {wp.front()};
          double len = 0;
          const double h = horizon();
          for (std::size_t k = 1; k < wp.size() && len < h; ++k) {
            const double seg = (wp[k] - wp[k - 1]).norm();
            if (len + seg >= h) {
              cut.push_back(wp[k - 1] + (wp[k] - wp[k - 1]) * ((h - len) / seg));
              len = h;
            } else {
              cut.push_back(wp[k]);
              len += seg;
            }
          }
          wp = cut;
        }
        wp.front() = s0.p;
        end = wp.back();
        if (fr.goal_snapped && o.guide != Guide::kFrontEnd) end = fr.goal_used;
        for (const auto& q : wp) path.push_back(v3(q));
        if (!fr.trajectory.empty() && o.guide != Guide::kFrontEnd)
          prob.guide_trajectory = fr.trajectory;
        else
          prob.guide = wp;
      }
    }
    planners::trajopt::EgoResult er;
    if (status == "ok") {
      prob.goal = end;
      const bool final_leg = (end - goal).norm() < 1e-6;
      // EGO's local target: at rest at the goal, else moving on at v_max along the guide; after a failed
      // plan, at rest there too (an easier problem: from rest it is rest to rest, where a time stretch is
      // exact).
      if (!final_leg && consecutive_failures == 0) {
        const Vec3 before = prob.guide.size() >= 2 ? prob.guide[prob.guide.size() - 2] : s0.p;
        const Vec3 d = end - before;
        prob.goal_vel =
            d.norm() > 1e-9 ? Vec3(d.normalized() * vmax * o.target_speed_fraction) : Vec3::Zero();
      }
      er = ego.optimize(prob, planners::Termination::after_seconds(o.plan_time_limit_s));
      if (!er.ok()) {  // "optimizer_" + the EGO status, which may already say it ("optimizer_failed")
        const std::string why = planners::trajopt::to_string(er.status);
        status = why.rfind("optimizer_", 0) == 0 ? why : "optimizer_" + why;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wt).count();
    PlanWork work;
    work.front_end_ran = use_front;
    if (use_front) work.front_end = front->spec().name;
    work.expansions = expansions;
    work.optimizer_ran = status.rfind("front_end_", 0) != 0;
    work.evaluations = er.stats.evaluations;
    work.segment_expansions = er.stats.segment_expansions;
    work.wall_s = wall;
    const double latency = modelled_latency(o.latency, work);
    modelled_total += latency;
    wall_planning += wall;
    if (first_latency < 0) first_latency = latency;
    last_latency_s = latency;
    const bool ok = status == "ok";
    if (o.trace) {
      nlohmann::json cps = nlohmann::json::array();
      if (ok)
        for (int k = 0; k < er.trajectory.size(); ++k)
          cps.push_back(v3(er.trajectory.control_points().row(k).transpose()));
      events.push_back({{"t_s", seconds(now_us)},
                        {"reason", reason},
                        {"status", status},
                        {"message", status == "ok" ? "" : er.message},
                        {"latency_s", latency},
                        {"start", v3(s0.p)},
                        {"target", v3(end)},
                        {"expansions", expansions},
                        {"evaluations", er.stats.evaluations},
                        {"front_end_path", path},
                        {"control_points", cps}});
    }
    if (!ok) {
      ++failed;
      ++consecutive_failures;
      return false;
    }
    consecutive_failures = 0;
    ++replans;
    pending = Pending{er.trajectory, t0_us, now_us + micros(latency)};
    return true;
  };

  MissionStatus status = MissionStatus::kStuck;
  std::int64_t t_us = 0;
  std::int64_t last_replan_us = -1;
  for (;; t_us += o.step_us, ++steps) {
    // Switch to a finished plan once its computation has ended and its start time has come.
    if (pending && t_us >= std::max(pending->ready_us, pending->t0_us)) {
      const KinematicState before = act.at(t_us);
      act.traj = pending->traj;
      act.brake.reset();
      act.t0_us = pending->t0_us;
      act.start_pos = pending->traj.position(0);
      pending.reset();
      max_jump = std::max(max_jump, (act.at(t_us).p - before.p).norm());
    }
    const KinematicState ref = act.at(t_us);
    KinematicState s = ref;
    if (o.tracking == Tracking::kPd) s = tracker.step(ref, dt, steps == 0);
    // Metrics of this step.
    if (steps > 0) {
      distance += (s.p - prev.p).norm();
      int_acc += s.a.squaredNorm() * dt;
      int_jerk += s.j.squaredNorm() * dt;
    }
    if (first_motion_us < 0 && s.v.norm() > 1e-3) first_motion_us = t_us;
    const double c = clearance.at_point(s.p);
    min_clear = std::min(min_clear, c);
    sum_clear += c;
    if (c < o.safety_distance_m) unsafe_s += dt;
    prev = s;
    if (s.v.head<2>().norm() > 0.1) yaw = std::atan2(s.v.y(), s.v.x());
    if (o.trace && t_us % trace_us == 0)
      states.push_back({{"t_s", seconds(t_us)}, {"p", v3(s.p)}, {"v", v3(s.v)}});
    // Termination.
    const double dgoal = (s.p - goal).norm();
    if (c < o.radius_m) {
      status = MissionStatus::kCollision;
      out.message = "within " + std::to_string(c) +
                    " m of an occupied voxel at t = " + std::to_string(seconds(t_us)) + " s";
      break;
    }
    if (dgoal <= o.goal_tolerance_m) {
      status = MissionStatus::kReached;
      break;
    }
    if (seconds(t_us) > timeout_s) {
      status = MissionStatus::kTimeout;
      out.message = "not at the goal after " + std::to_string(timeout_s) + " s";
      break;
    }
    best_dist = std::min(best_dist, dgoal);
    if (t_us - window_start_us >= micros(o.stuck_window_s)) {
      if (window_best - best_dist < o.stuck_progress_m) {
        status = MissionStatus::kStuck;
        out.message = "under " + std::to_string(o.stuck_progress_m) + " m of progress in " +
                      std::to_string(o.stuck_window_s) + " s";
        break;
      }
      window_best = best_dist;
      window_start_us = t_us;
    }
    if (failed >= o.max_failed_plans || emergencies >= o.max_emergency_stops) {
      status = MissionStatus::kStuck;
      out.message =
          std::to_string(failed) + " failed plans, " + std::to_string(emergencies) + " emergency stops";
      break;
    }
    // Sensing and map fusion.
    if (t_us % sense_us == 0 && !(o.sensor.drop_probability > 0 && rng.uniform() < o.sensor.drop_probability))
      sense(truth, clearance, vmap, s.p, yaw, o.sensor, rng);
    // Collision check of the rest of the current trajectory on the vehicle's map.
    if (t_us % check_us == 0) {
      blocked_ahead = false;
      blocked_in_s = 1e9;
      if (act.traj) {
        const maps::CollisionMap& map = planning_map();
        const double T = act.traj->duration();
        for (double t = std::max(0.0, seconds(t_us - act.t0_us)); t <= T; t += 0.05)
          if (map.blocked_at(act.traj->position(t))) {
            blocked_ahead = true;
            blocked_in_s = t - seconds(t_us - act.t0_us);
            break;
          }
      }
    }
    // Replanning (one computation at a time).
    if (!pending && t_us % check_us == 0) {
      const char* reason = nullptr;
      if (!act.traj)
        reason = act.brake || emergencies > 0 ? "after_stop" : "start";
      else if (blocked_ahead)
        reason = "collision_ahead";
      else if ((s.p - act.start_pos).norm() >= o.replan_distance_m && dgoal > o.no_replan_goal_m &&
               (act.traj->position(act.traj->duration()) - goal).norm() > 1e-6)
        reason = "distance";
      else if (seconds(t_us - act.t0_us) >= act.traj->duration() &&
               (act.traj->position(act.traj->duration()) - goal).norm() > 1e-6)
        reason = "target_reached";  // a shortened plan ended short of the goal
      if (reason && last_replan_us != t_us) {
        last_replan_us = t_us;
        const bool ok = replan(t_us, reason);
        if (!ok && blocked_ahead && blocked_in_s < o.emergency_time_s) {  // EGO's emergency stop
          act.traj.reset();
          act.hover = ref.p;
          if (o.emergency == EmergencyStop::kBrake)
            act.brake = Brake{ref.p, ref.v, t_us, ego.options().max_acc};
          else
            act.brake.reset();
          ++emergencies;
          if (o.trace)
            events.push_back({{"t_s", seconds(t_us)}, {"reason", "emergency_stop"}, {"status", "stopped"}});
        }
      }
    }
  }
  out.status = status;
  const double T = seconds(t_us);
  out.metrics = {{"mission_duration_s", T},
                 {"flight_duration_s", first_motion_us < 0 ? 0.0 : T - seconds(first_motion_us)},
                 {"hover_before_motion_s", first_motion_us < 0 ? T : seconds(first_motion_us)},
                 {"distance_m", distance},
                 {"straight_distance_m", distance0},
                 {"average_speed_mps", T > 0 ? distance / T : 0.0},
                 {"replans", replans},
                 {"failed_plans", failed},
                 {"emergency_stops", emergencies},
                 {"modelled_planning_s", modelled_total},
                 {"first_plan_latency_s", std::max(0.0, first_latency)},
                 {"wall_planning_seconds", wall_planning},
                 {"min_clearance_m", min_clear},
                 {"mean_clearance_m", steps ? sum_clear / static_cast<double>(steps + 1) : min_clear},
                 {"unsafe_fraction", T > 0 ? unsafe_s / T : 0.0},
                 {"integrated_squared_jerk", int_jerk},
                 {"integrated_squared_acc", int_acc},
                 {"max_switch_jump_m", max_jump},
                 {"max_tracking_error_m", tracker.max_error()},
                 {"known_voxels", vmap.known()},
                 {"simulation_wall_seconds",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()}};
  if (o.trace) {
    nlohmann::json occ = nlohmann::json::array();
    const auto& vg = vmap.grid();
    const int ceiling_z =
        std::clamp(static_cast<int>(std::floor((o.ceiling_m - g.origin.z()) / g.resolution)), 0, g.size.z());
    for (int z = 0; z < ceiling_z; ++z)
      for (int y = 0; y < g.size.y(); ++y)
        for (int x = 0; x < g.size.x(); ++x)
          if (vg.occupied(Index3(x, y, z))) occ.push_back({x, y, z});
    out.trace = {{"states", states},
                 {"events", events},
                 {"sensed_occupied_voxels", occ},
                 {"geometry",
                  {{"origin", v3(g.origin)},
                   {"resolution", g.resolution},
                   {"size", {g.size.x(), g.size.y(), g.size.z()}}}}};
  }
  return out;
}

}  // namespace sarbench::sim
