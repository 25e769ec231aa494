// MissionOptions as JSON: the one form mission reports and suites record, and its strict reader.
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <type_traits>

#include "sarbench/core/error.hpp"
#include "sarbench/sim/mission.hpp"

namespace sarbench::sim {

namespace {

// Strict reads of one JSON object: every key read at most once, a wrong type or an unread key an
// InputError naming the field's path.
// The choice a JSON string names.
template <class E, std::size_t N>
E named(const nlohmann::json& x, const std::string& where, const Choices<E, N>& choices) {
  if (!x.is_string()) throw InputError(where, "expected " + choices.list());
  return choices.template parse<InputError>(x.get<std::string>(), where);
}

class Object {
 public:
  Object(const nlohmann::json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) throw InputError(where_, "expected an object");
  }
  bool has(const char* k) const { return j_.contains(k) && !j_.at(k).is_null(); }
  /// Marks k read; whether it has a value.
  bool take(const char* k) {
    used(k);
    return has(k);
  }
  std::string path(const std::string& k) const { return where_ + "." + k; }
  const nlohmann::json& raw(const char* k) {
    used_.insert(k);
    return j_.at(k);
  }
  void number(const char* k, double& v) {
    if (!has(k)) return used(k);
    const auto& x = raw(k);
    if (!x.is_number() || !std::isfinite(x.get<double>())) throw InputError(path(k), "expected a number");
    v = x.get<double>();
  }
  template <class I>
  void integer(const char* k, I& v) {
    if (!has(k)) return used(k);
    const auto& x = raw(k);
    if (!x.is_number_integer()) throw InputError(path(k), "expected an integer");
    if constexpr (std::is_unsigned_v<I>) {
      if (x.is_number_unsigned())
        v = x.get<I>();
      else if (x.get<std::int64_t>() >= 0)
        v = static_cast<I>(x.get<std::int64_t>());
      else
        throw InputError(path(k), "expected a non-negative integer");
    } else {
      if (x.is_number_unsigned() && x.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
        throw InputError(path(k), "expected an integer");
      const std::int64_t w = x.get<std::int64_t>();
      if (w < std::numeric_limits<I>::min() || w > std::numeric_limits<I>::max())
        throw InputError(path(k), "out of range");
      v = static_cast<I>(w);
    }
  }
  void boolean(const char* k, bool& v) {
    if (!has(k)) return used(k);
    const auto& x = raw(k);
    if (!x.is_boolean()) throw InputError(path(k), "expected true or false");
    v = x.get<bool>();
  }
  template <class E, std::size_t N>
  void choice(const char* k, E& v, const Choices<E, N>& choices) {
    if (!has(k)) return used(k);
    v = named(raw(k), path(k), choices);
  }
  void done() const {
    for (const auto& [k, v] : j_.items())
      if (!used_.count(k)) throw InputError(path(k), "unknown key");
  }

 private:
  void used(const char* k) { used_.insert(k); }
  const nlohmann::json& j_;
  std::string where_;
  std::set<std::string> used_;
};

void read_sensor_fields(Object& f, SensorModel& s) {
  f.boolean("occlusion", s.occlusion);
  f.number("hfov_deg", s.hfov_deg);
  f.number("vfov_deg", s.vfov_deg);
  f.number("min_range_m", s.min_range_m);
  f.number("max_range_m", s.max_range_m);
  f.number("ray_step_deg", s.ray_step_deg);
  f.boolean("half_space", s.half_space);
  f.number("max_dz_m", s.max_dz_m);
  f.number("range_noise_m", s.range_noise_m);
  f.number("drop_probability", s.drop_probability);
}

// "sensor": a preset's name, or {"preset": name, field: value, ...} (the preset's fields, then these).
void read_sensor(Object& f, SensorModel& s) {
  if (!f.take("sensor")) return;
  const nlohmann::json& j = f.raw("sensor");
  if (j.is_string()) {
    s = sensor_preset(named(j, f.path("sensor"), kSensorPresets));
    return;
  }
  Object o(j, f.path("sensor"));
  SensorPreset preset = SensorPreset::kD435i;
  o.choice("preset", preset, kSensorPresets);
  s = sensor_preset(preset);
  read_sensor_fields(o, s);
  o.done();
}

void read_profile(const nlohmann::json& j, const std::string& where, LatencyModel& m,
                  const ProfileLoader& load) {
  if (j.is_object()) {
    check_work_profile(j, where);
    m.profile = j;
  } else if (j.is_string() && load) {
    m.profile = load(j.get<std::string>(), where);
  } else {
    throw InputError(where, load ? "expected a work profile: a file or an object (sarbench calibrate)"
                                 : "expected a work profile object (sarbench calibrate)");
  }
}

// "latency": a mode's name, or {"mode", "wall_factor", "budget_s", "profile"}.
void read_latency(Object& f, LatencyModel& m, const ProfileLoader& load) {
  if (!f.take("latency")) return;
  const nlohmann::json& j = f.raw("latency");
  if (j.is_string()) {
    m.mode = named(j, f.path("latency"), kLatencyModes);
    return;
  }
  Object o(j, f.path("latency"));
  o.choice("mode", m.mode, kLatencyModes);
  o.number("wall_factor", m.wall_factor);
  o.number("budget_s", m.budget_s);
  if (o.take("profile")) read_profile(o.raw("profile"), o.path("profile"), m, load);
  o.done();
}

}  // namespace

nlohmann::json to_json(const SensorModel& s) {
  return {{"preset", to_string(s.preset)},
          {"occlusion", s.occlusion},
          {"hfov_deg", s.hfov_deg},
          {"vfov_deg", s.vfov_deg},
          {"min_range_m", s.min_range_m},
          {"max_range_m", s.max_range_m},
          {"ray_step_deg", s.ray_step_deg},
          {"half_space", s.half_space},
          {"max_dz_m", s.max_dz_m},
          {"range_noise_m", s.range_noise_m},
          {"drop_probability", s.drop_probability}};
}

nlohmann::json to_json(const MissionOptions& o) {
  return {{"step_us", o.step_us},
          {"sense_rate_hz", o.sense_rate_hz},
          {"check_rate_hz", o.check_rate_hz},
          {"trace_rate_hz", o.trace_rate_hz},
          {"sensor", to_json(o.sensor)},
          {"latency",
           {{"mode", to_string(o.latency.mode)},
            {"wall_factor", o.latency.wall_factor},
            {"budget_s", o.latency.budget_s},
            {"profile", o.latency.profile.is_null() ? default_work_profile() : o.latency.profile}}},
          {"guide", to_string(o.guide)},
          {"replan_distance_m", o.replan_distance_m},
          {"no_replan_goal_m", o.no_replan_goal_m},
          {"horizon_m", o.horizon_m},
          {"target_speed_fraction", o.target_speed_fraction},
          {"emergency_time_s", o.emergency_time_s},
          {"ceiling_m", o.ceiling_m},
          {"inflate_m", o.inflate_m},
          {"map_update", to_string(o.map_update)},
          {"tracking", to_string(o.tracking)},
          {"pd", {{"kp", o.pd_kp}, {"kv", o.pd_kv}, {"lag_s", o.pd_lag_s}}},
          {"emergency", to_string(o.emergency)},
          {"unknown_free", o.unknown_free},
          {"goal_tolerance_m", o.goal_tolerance_m},
          {"radius_m", o.radius_m},
          {"safety_distance_m", o.safety_distance_m},
          {"timeout_s", o.timeout_s},
          {"stuck_window_s", o.stuck_window_s},
          {"stuck_progress_m", o.stuck_progress_m},
          {"max_failed_plans", o.max_failed_plans},
          {"max_emergency_stops", o.max_emergency_stops},
          {"plan_time_limit_s", o.plan_time_limit_s},
          {"trace", o.trace},
          {"seed", o.seed}};
}

MissionOptions mission_options_from_json(const nlohmann::json& j, const std::string& where,
                                         const MissionOptions& defaults, const ProfileLoader& load) {
  MissionOptions o = defaults;
  Object f(j, where);
  f.integer("step_us", o.step_us);
  f.number("sense_rate_hz", o.sense_rate_hz);
  f.number("check_rate_hz", o.check_rate_hz);
  f.number("trace_rate_hz", o.trace_rate_hz);
  read_sensor(f, o.sensor);
  read_latency(f, o.latency, load);
  // The flat keys of suites written before the sensor and latency objects (sarbench 0.1 of 2026-12-21).
  f.number("ray_step_deg", o.sensor.ray_step_deg);
  f.number("range_noise_m", o.sensor.range_noise_m);
  f.number("drop_probability", o.sensor.drop_probability);
  f.number("wall_factor", o.latency.wall_factor);
  f.number("budget_s", o.latency.budget_s);
  if (f.take("profile")) read_profile(f.raw("profile"), f.path("profile"), o.latency, load);
  f.choice("guide", o.guide, kGuides);
  f.number("replan_distance_m", o.replan_distance_m);
  f.number("no_replan_goal_m", o.no_replan_goal_m);
  f.number("horizon_m", o.horizon_m);
  f.number("target_speed_fraction", o.target_speed_fraction);
  f.number("emergency_time_s", o.emergency_time_s);
  f.number("ceiling_m", o.ceiling_m);
  f.number("inflate_m", o.inflate_m);
  f.choice("map_update", o.map_update, kMapUpdates);
  f.choice("tracking", o.tracking, kTrackings);
  if (f.take("pd")) {
    Object pd(f.raw("pd"), f.path("pd"));
    pd.number("kp", o.pd_kp);
    pd.number("kv", o.pd_kv);
    pd.number("lag_s", o.pd_lag_s);
    pd.done();
  }
  f.choice("emergency", o.emergency, kEmergencyStops);
  f.boolean("unknown_free", o.unknown_free);
  f.number("goal_tolerance_m", o.goal_tolerance_m);
  f.number("radius_m", o.radius_m);
  f.number("safety_distance_m", o.safety_distance_m);
  f.number("timeout_s", o.timeout_s);
  f.number("stuck_window_s", o.stuck_window_s);
  f.number("stuck_progress_m", o.stuck_progress_m);
  f.integer("max_failed_plans", o.max_failed_plans);
  f.integer("max_emergency_stops", o.max_emergency_stops);
  f.number("plan_time_limit_s", o.plan_time_limit_s);
  f.boolean("trace", o.trace);
  f.integer("seed", o.seed);
  f.done();
  try {
    validate_mission_options(o);
  } catch (const UsageError& e) {
    throw InputError(where + "." + e.where(), e.what());
  }
  return o;
}

}  // namespace sarbench::sim
