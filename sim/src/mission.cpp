#include "sarbench/sim/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "check_range.hpp"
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
// An embedding program may have set the optimizer's options directly: checked once per mission.
void check_optimizer(const planners::trajopt::EgoOptimizer& ego) {
  std::string why;
  if (!ego.options().validate(&why, ego.registry())) throw UsageError("optimizer", why);
}
const MissionOptions& checked(const MissionOptions& o) {
  validate_mission_options(o);
  return o;
}

// A path cut at arc length h.
std::vector<Vec3> cut_at_length(const std::vector<Vec3>& wp, double h) {
  std::vector<Vec3> cut = {wp.front()};
  double len = 0;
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
  return cut;
}

}  // namespace

void validate_mission_options(const MissionOptions& o) {
  const auto range = detail::check_range;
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
  range("pd.kp", o.pd_kp, 0, 1e6);
  range("pd.kv", o.pd_kv, 0, 1e6);
  range("pd.lag_s", o.pd_lag_s, 0, 10);
  range("latency.wall_factor", o.latency.wall_factor, 0, 1e6);
  range("latency.budget_s", o.latency.budget_s, 0, 1e6);
  if (o.max_failed_plans < 1) throw UsageError("max_failed_plans", "expected at least 1");
  if (o.max_emergency_stops < 0) throw UsageError("max_emergency_stops", "expected at least 0");
  validate_sensor(o.sensor);
}

// The state of a mission in flight and its step functions. The loop of one step: switch to a finished plan,
// move the vehicle, record the step's metrics, check for the end, sense, check the trajectory ahead, and
// replan when a trigger fires.
struct MissionState::Impl {
  Impl(const maps::VoxelGrid& truth_, const Vec3& start_, const Vec3& goal_, planners::Planner* front_,
       planners::trajopt::EgoOptimizer& ego_, const MissionOptions& o_)
      : wall0(std::chrono::steady_clock::now()),
        o(checked(o_)),
        truth(truth_),
        g(truth_.geometry()),
        start(start_),
        goal(goal_),
        front(front_),
        ego(ego_),
        rng(o.seed),
        vmap(g, o.ceiling_m, o.map_update),
        tracker(start, o.pd_kp, o.pd_kv, o.pd_lag_s),
        clearance(truth),
        vmax(ego.options().max_vel),
        distance0((goal - start).norm()),
        timeout_s(o.timeout_s > 0 ? o.timeout_s : 10.0 + 5.0 * distance0 / vmax),
        sense_us(micros(1.0 / o.sense_rate_hz)),
        check_us(micros(1.0 / o.check_rate_hz)),
        trace_us(micros(1.0 / o.trace_rate_hz)),
        unknown(o.unknown_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kOccupied),
        dt(seconds(o.step_us)),
        line_u(distance0 > 0 ? Vec3((goal - start) / distance0) : Vec3::UnitX()),
        yaw(std::atan2(goal.y() - start.y(), goal.x() - start.x())),
        best_dist(distance0),
        window_best(distance0) {
    inflation.radius_m = o.inflate_m;
    act.hover = start;
    prev = act.at(0);
  }

  std::optional<MissionStatus> step();
  MissionResult result() const;

  // Step phases, in the order step() runs them.
  void switch_to_pending();
  KinematicState move(const KinematicState& ref);
  void record(const KinematicState& s, double clearance_m);
  std::optional<MissionStatus> check_end(const KinematicState& s, double clearance_m);
  void sense_step(const KinematicState& s);
  void check_ahead();
  void maybe_replan(const KinematicState& s, const KinematicState& ref);

  // Replanning.
  const maps::CollisionMap& planning_map();
  double horizon() const;
  Vec3 local_target(const Vec3& p) const;
  Vec3 seen_target(const Vec3& t, const maps::CollisionMap& map) const;
  /// One replan's problem and outcome.
  struct Leg {
    planners::trajopt::EgoProblem prob;
    Vec3 end = Vec3::Zero();                                       ///< where the trajectory is to end
    std::optional<planners::PlanStatus> front_end_failed;          ///< the front end's status, if it failed
    std::optional<planners::trajopt::EgoStatus> optimizer_failed;  ///< the optimizer's, if it failed
    std::int64_t expansions = 0;
    nlohmann::json path = nlohmann::json::array();  ///< the front end's path (trace)
    planners::trajopt::EgoResult result;
    bool ok() const { return !front_end_failed && !optimizer_failed; }
    /// ok, front_end_<the planner's status> or optimizer_<the EGO status> (once: "optimizer_failed").
    std::string status() const {
      if (front_end_failed) return std::string("front_end_") + planners::to_string(*front_end_failed);
      if (!optimizer_failed) return "ok";
      const std::string why = planners::trajopt::to_string(*optimizer_failed);
      return why.rfind("optimizer_", 0) == 0 ? why : "optimizer_" + why;
    }
  };
  bool replan(const char* reason);
  void guide_by_front_end(const KinematicState& s0, const Vec3& target, Leg& leg);
  void optimize(const KinematicState& s0, Leg& leg);
  void trace_replan(const char* reason, const KinematicState& s0, const Leg& leg, double latency);
  void emergency_stop(const KinematicState& ref);

  // The setting.
  std::chrono::steady_clock::time_point wall0;
  const MissionOptions o;
  const maps::VoxelGrid& truth;
  const maps::GridGeometry& g;
  Vec3 start, goal;
  planners::Planner* front;
  planners::trajopt::EgoOptimizer& ego;

  // The world, the vehicle and what it knows.
  Rng rng;
  VehicleMap vmap;
  PdTracker tracker;  // the tracked vehicle (tracking pd)
  const Clearance clearance;
  const double vmax, distance0, timeout_s;
  const std::int64_t sense_us, check_us, trace_us;
  maps::InflationOptions inflation;
  const maps::UnknownPolicy unknown;
  std::optional<maps::CollisionMap> plan_map;
  const double dt;
  const Vec3 line_u;

  // The clock and the flown reference.
  std::int64_t t_us = 0, steps = 0;
  Reference act;
  struct Pending {  // a plan being computed: flown from t0 once ready
    Bspline traj;
    std::int64_t t0_us, ready_us;
  };
  std::optional<Pending> pending;
  double yaw;
  bool blocked_ahead = false;
  double blocked_in_s = 1e9;
  std::int64_t last_replan_us = -1;
  int consecutive_failures = 0;

  // Metrics.
  KinematicState prev;
  double last_latency_s = 0.0, modelled_total = 0.0, wall_planning = 0.0, first_latency = -1.0,
         max_jump = 0.0;
  int replans = 0, failed = 0, emergencies = 0;
  double distance = 0.0, int_jerk = 0.0, int_acc = 0.0, min_clear = 1e9, sum_clear = 0.0, unsafe_s = 0.0;
  std::int64_t first_motion_us = -1;
  double best_dist, window_best;
  std::int64_t window_start_us = 0;
  std::optional<MissionStatus> outcome;
  std::string message;
  nlohmann::json states = nlohmann::json::array(), events = nlohmann::json::array();
};

std::optional<MissionStatus> MissionState::Impl::step() {
  switch_to_pending();
  const KinematicState ref = act.at(t_us);
  const KinematicState s = move(ref);
  const double c = clearance.at_point(s.p);  // to the nearest occupied voxel of the true world
  record(s, c);
  if ((outcome = check_end(s, c))) return outcome;
  sense_step(s);
  check_ahead();
  maybe_replan(s, ref);
  t_us += o.step_us;
  ++steps;
  return std::nullopt;
}

// Switch to a finished plan once its computation has ended and its start time has come.
void MissionState::Impl::switch_to_pending() {
  if (!pending || t_us < std::max(pending->ready_us, pending->t0_us)) return;
  const KinematicState before = act.at(t_us);
  act.traj = pending->traj;
  act.brake.reset();
  act.t0_us = pending->t0_us;
  act.start_pos = pending->traj.position(0);
  pending.reset();
  max_jump = std::max(max_jump, (act.at(t_us).p - before.p).norm());
}

KinematicState MissionState::Impl::move(const KinematicState& ref) {
  return o.tracking == Tracking::kPd ? tracker.step(ref, dt, steps == 0) : ref;
}

void MissionState::Impl::record(const KinematicState& s, double c) {
  if (steps > 0) {
    distance += (s.p - prev.p).norm();
    int_acc += s.a.squaredNorm() * dt;
    int_jerk += s.j.squaredNorm() * dt;
  }
  if (first_motion_us < 0 && s.v.norm() > 1e-3) first_motion_us = t_us;
  min_clear = std::min(min_clear, c);
  sum_clear += c;
  if (c < o.safety_distance_m) unsafe_s += dt;
  prev = s;
  if (s.v.head<2>().norm() > 0.1) yaw = std::atan2(s.v.y(), s.v.x());
  if (o.trace && t_us % trace_us == 0)
    states.push_back({{"t_s", seconds(t_us)}, {"p", v3(s.p)}, {"v", v3(s.v)}});
}

std::optional<MissionStatus> MissionState::Impl::check_end(const KinematicState& s, double c) {
  const double dgoal = (s.p - goal).norm();
  if (c < o.radius_m) {
    message = "within " + std::to_string(c) +
              " m of an occupied voxel at t = " + std::to_string(seconds(t_us)) + " s";
    return MissionStatus::kCollision;
  }
  if (dgoal <= o.goal_tolerance_m) return MissionStatus::kReached;
  if (seconds(t_us) > timeout_s) {
    message = "not at the goal after " + std::to_string(timeout_s) + " s";
    return MissionStatus::kTimeout;
  }
  best_dist = std::min(best_dist, dgoal);
  if (t_us - window_start_us >= micros(o.stuck_window_s)) {
    if (window_best - best_dist < o.stuck_progress_m) {
      message = "under " + std::to_string(o.stuck_progress_m) + " m of progress in " +
                std::to_string(o.stuck_window_s) + " s";
      return MissionStatus::kStuck;
    }
    window_best = best_dist;
    window_start_us = t_us;
  }
  if (failed >= o.max_failed_plans || emergencies >= o.max_emergency_stops) {
    message = std::to_string(failed) + " failed plans, " + std::to_string(emergencies) + " emergency stops";
    return MissionStatus::kStuck;
  }
  return std::nullopt;
}

// Sensing and map fusion, unless the frame is dropped.
void MissionState::Impl::sense_step(const KinematicState& s) {
  if (t_us % sense_us == 0 && !(o.sensor.drop_probability > 0 && rng.uniform() < o.sensor.drop_probability))
    sense(truth, clearance, vmap, s.p, yaw, o.sensor, rng);
}

// Collision check of the rest of the current trajectory on the vehicle's map.
void MissionState::Impl::check_ahead() {
  if (t_us % check_us != 0) return;
  blocked_ahead = false;
  blocked_in_s = 1e9;
  if (!act.traj) return;
  const double hit = planners::trajopt::first_blocked_sample(*act.traj, planning_map(),
                                                             std::max(0.0, seconds(t_us - act.t0_us)), 0.05);
  if (hit >= 0) {
    blocked_ahead = true;
    blocked_in_s = hit - seconds(t_us - act.t0_us);
  }
}

// Replanning (one computation at a time), and EGO's emergency stop when a collision is close ahead and the
// new plan failed.
void MissionState::Impl::maybe_replan(const KinematicState& s, const KinematicState& ref) {
  if (pending || t_us % check_us != 0) return;
  const double dgoal = (s.p - goal).norm();
  const auto ends_short = [&] { return (act.traj->position(act.traj->duration()) - goal).norm() > 1e-6; };
  const char* reason = nullptr;
  if (!act.traj)
    reason = act.brake || emergencies > 0 ? "after_stop" : "start";
  else if (blocked_ahead)
    reason = "collision_ahead";
  else if ((s.p - act.start_pos).norm() >= o.replan_distance_m && dgoal > o.no_replan_goal_m && ends_short())
    reason = "distance";
  else if (seconds(t_us - act.t0_us) >= act.traj->duration() && ends_short())
    reason = "target_reached";  // a shortened plan ended short of the goal
  if (!reason || last_replan_us == t_us) return;
  last_replan_us = t_us;
  const bool ok = replan(reason);
  if (!ok && blocked_ahead && blocked_in_s < o.emergency_time_s) emergency_stop(ref);
}

void MissionState::Impl::emergency_stop(const KinematicState& ref) {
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

const maps::CollisionMap& MissionState::Impl::planning_map() {
  if (!plan_map || vmap.dirty()) {
    plan_map.emplace(vmap.grid(), inflation, unknown);
    vmap.clean();
  }
  return *plan_map;
}

// EGO's retries vary the problem; here a failed plan halves the horizon of the next one (down to 1 m).
double MissionState::Impl::horizon() const {
  return std::max(1.0, o.horizon_m * std::pow(0.5, std::min(consecutive_failures, 8)));
}

// The local target on the straight line to the goal, a horizon ahead of p's foot on the line.
Vec3 MissionState::Impl::local_target(const Vec3& p) const {
  const double h = horizon();
  if ((goal - p).norm() <= h) return goal;
  const double s0 = (p - start).dot(line_u);
  const Vec3 foot = start + s0 * line_u;
  const double dperp = (p - foot).norm();
  if (dperp >= h) return Vec3(p + (foot - p).normalized() * h);  // back towards the line
  const double s = std::min(distance0, s0 + std::sqrt(h * h - dperp * dperp));
  return Vec3(start + s * line_u);
}

// After a failed plan, a local target the vehicle has not seen free (often the unseen inside of an obstacle
// on the line, which no plan can reach) moves to the nearest voxel seen free and not blocked within 1 m.
Vec3 MissionState::Impl::seen_target(const Vec3& t, const maps::CollisionMap& map) const {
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
}

// The front end's search from s0 to the target: the optimizer's guide (the path, or the front end's own
// trajectory) and the leg's end in `leg`.
void MissionState::Impl::guide_by_front_end(const KinematicState& s0, const Vec3& target, Leg& leg) {
  planners::PlanningProblem pp;
  pp.map = leg.prob.map;
  pp.start = s0.p;
  pp.goal = target;
  pp.start_velocity = s0.v;
  pp.start_acceleration = s0.a;
  pp.snap_radius_m = 1.0;
  pp.seed = mix_seed(o.seed, static_cast<std::uint64_t>(replans + failed));
  const planners::PlanResult fr = front->solve(pp, planners::Termination::after_seconds(o.plan_time_limit_s));
  leg.expansions = fr.counters.expansions;
  if (!fr.solved()) {
    leg.front_end_failed = fr.status;
    return;
  }
  std::vector<Vec3> wp = fr.waypoints;
  if (o.guide == Guide::kFrontEnd) wp = cut_at_length(wp, horizon());
  wp.front() = s0.p;
  leg.end = wp.back();
  if (fr.goal_snapped && o.guide != Guide::kFrontEnd) leg.end = fr.goal_used;
  for (const auto& q : wp) leg.path.push_back(v3(q));
  if (!fr.trajectory.empty() && o.guide != Guide::kFrontEnd)
    leg.prob.guide_trajectory = fr.trajectory;
  else
    leg.prob.guide = wp;
}

// The EGO optimizer on the leg, to its end.
void MissionState::Impl::optimize(const KinematicState& s0, Leg& leg) {
  planners::trajopt::EgoProblem& prob = leg.prob;
  prob.goal = leg.end;
  const bool final_leg = (leg.end - goal).norm() < 1e-6;
  // EGO's local target: at rest at the goal, else moving on at v_max along the guide; after a failed
  // plan, at rest there too (an easier problem: from rest it is rest to rest, where a time stretch is
  // exact).
  if (!final_leg && consecutive_failures == 0) {
    const Vec3 before = prob.guide.size() >= 2 ? prob.guide[prob.guide.size() - 2] : s0.p;
    const Vec3 d = leg.end - before;
    prob.goal_vel = d.norm() > 1e-9 ? Vec3(d.normalized() * vmax * o.target_speed_fraction) : Vec3::Zero();
  }
  leg.result = ego.optimize(prob, planners::Termination::after_seconds(o.plan_time_limit_s));
  if (!leg.result.ok()) leg.optimizer_failed = leg.result.status;
}

void MissionState::Impl::trace_replan(const char* reason, const KinematicState& s0, const Leg& leg,
                                      double latency) {
  const planners::trajopt::EgoResult& er = leg.result;
  nlohmann::json cps = nlohmann::json::array();
  if (leg.ok())
    for (int k = 0; k < er.trajectory.size(); ++k)
      cps.push_back(v3(er.trajectory.control_points().row(k).transpose()));
  events.push_back({{"t_s", seconds(t_us)},
                    {"reason", reason},
                    {"status", leg.status()},
                    {"message", leg.ok() ? "" : er.message},
                    {"latency_s", latency},
                    {"start", v3(s0.p)},
                    {"target", v3(leg.end)},
                    {"expansions", leg.expansions},
                    {"evaluations", er.stats.evaluations},
                    {"front_end_path", leg.path},
                    {"control_points", cps}});
}

// One replan from the state predicted at now + the last latency: the front end (or EGO's polynomial
// initialisation), the optimizer, the modelled latency; a success becomes the pending plan. Returns false
// when it failed.
bool MissionState::Impl::replan(const char* reason) {
  const std::int64_t t0_us = t_us + micros(last_latency_s);
  const KinematicState s0 = act.at(t0_us);
  const maps::CollisionMap& map = planning_map();
  Vec3 target = o.guide == Guide::kFrontEnd ? goal : local_target(s0.p);
  if (consecutive_failures > 0 && target != goal) target = seen_target(target, map);
  const auto wt = std::chrono::steady_clock::now();
  Leg leg;
  leg.prob.map = &map;
  leg.prob.start = s0.p;
  leg.prob.start_vel = s0.v;
  leg.prob.start_acc = s0.a;
  leg.end = target;
  // After a failed plan every other attempt uses EGO's own polynomial initialisation (EGO's retries).
  const bool use_front = front && consecutive_failures % 2 == 0;
  if (use_front) guide_by_front_end(s0, target, leg);
  if (leg.ok()) optimize(s0, leg);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wt).count();
  PlanWork work;
  work.front_end_ran = use_front;
  if (use_front) work.front_end = front->spec().name;
  work.expansions = leg.expansions;
  work.optimizer_ran = !leg.front_end_failed;
  work.evaluations = leg.result.stats.evaluations;
  work.segment_expansions = leg.result.stats.segment_expansions;
  work.wall_s = wall;
  const double latency = modelled_latency(o.latency, work);
  modelled_total += latency;
  wall_planning += wall;
  if (first_latency < 0) first_latency = latency;
  last_latency_s = latency;
  if (o.trace) trace_replan(reason, s0, leg, latency);
  if (!leg.ok()) {
    ++failed;
    ++consecutive_failures;
    return false;
  }
  consecutive_failures = 0;
  ++replans;
  pending = Pending{leg.result.trajectory, t0_us, t_us + micros(latency)};
  return true;
}

MissionResult MissionState::Impl::result() const {
  MissionResult out;
  out.status = outcome.value_or(MissionStatus::kStuck);
  out.message = message;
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

MissionState::MissionState(const maps::VoxelGrid& truth, const Vec3& start, const Vec3& goal,
                           planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                           const MissionOptions& o)
    : impl_((check_optimizer(ego), std::make_unique<Impl>(truth, start, goal, front, ego, o))) {}
MissionState::~MissionState() = default;

std::optional<MissionStatus> MissionState::step() {
  if (impl_->outcome) throw std::logic_error("MissionState::step after the mission ended");
  return impl_->step();
}
std::int64_t MissionState::time_us() const {
  return impl_->t_us;
}
const KinematicState& MissionState::vehicle() const {
  return impl_->prev;
}
const VehicleMap& MissionState::vehicle_map() const {
  return impl_->vmap;
}
MissionResult MissionState::result() const {
  if (!impl_->outcome) throw std::logic_error("MissionState::result before the mission ended");
  return impl_->result();
}

MissionResult run_mission(const maps::VoxelGrid& truth, const Vec3& start, const Vec3& goal,
                          planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                          const MissionOptions& o) {
  MissionState m(truth, start, goal, front, ego, o);
  while (!m.step()) {
  }
  return m.result();
}

}  // namespace sarbench::sim
