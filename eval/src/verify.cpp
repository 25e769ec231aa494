#include "sarbench/eval/verify.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/pipeline.hpp"
#include "sarbench/eval/replay.hpp"

namespace sarbench::eval {

namespace {

using maps::Vec3;

Vec3 vec_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw InputError(where, "expected [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// A number of a configuration's recorded optimizer parameters (values are text).
double param_of(const nlohmann::json& config, const char* name, const std::string& where) {
  const auto& p = config.contains("optimizer") && config["optimizer"].is_object()
                      ? config["optimizer"].value("params", nlohmann::json::object())
                      : nlohmann::json::object();
  if (!p.contains(name) || !p[name].is_string())
    throw InputError(where + ".optimizer.params." + name, "expected the recorded value");
  try {
    return std::stod(p[name].get<std::string>());
  } catch (const std::logic_error&) {
    throw InputError(where + ".optimizer.params." + name, "expected a number");
  }
}

}  // namespace

VerifyResult verify_report(const nlohmann::json& report, const std::string& where, const VerifyOptions& o) {
  if (!(o.step_m > 0)) throw UsageError("--step", "expected a positive distance");
  const Suite suite = replay_suite(report, where);
  VerifyResult out;
  out.step_m = o.step_m;
  std::map<std::string, const nlohmann::json*> configs;
  for (const auto& c : report["suite"]["planners"]) configs[c.value("label", "")] = &c;
  std::map<std::string, std::vector<const nlohmann::json*>> by_world;
  for (const auto& r : report["runs"]) {
    if (r.contains("optimizer") && r["optimizer"].is_object() && r["optimizer"].contains("trajectory"))
      by_world[r.value("world", "")].push_back(&r);
    else if (r.contains("optimizer") && r["optimizer"].is_object())
      ++out.runs_without_trajectory;
  }
  if (by_world.empty())
    throw InputError(where, "the report stores no trajectory: run the suite with bench --save-trajectories");
  for (const WorldSpec& spec : suite.worlds) {
    const auto it = by_world.find(spec.name);
    if (it == by_world.end()) continue;
    const LoadedSuiteWorld world = load_suite_world(spec);
    const maps::CollisionMap& map = *world.map;
    const maps::BitGrid& raw = world.world.grid.occupied_bits();
    const maps::GridGeometry& g = map.geometry();
    for (const nlohmann::json* rp : it->second) {
      const nlohmann::json& r = *rp;
      TrajectoryCheck c;
      c.run = r.value("run", std::size_t{0});
      const std::string rw = where + ": run " + std::to_string(c.run);
      c.world = spec.name;
      c.config = r.value("config", "");
      c.recorded_status = r.value("status", "");
      c.recorded_success = r.value("success", false);
      c.compared = c.recorded_status == "success" || c.recorded_status == "collides" ||
                   c.recorded_status == "infeasible" || c.recorded_status == "endpoint_offset";
      const auto cit = configs.find(c.config);
      if (cit == configs.end())
        throw InputError(rw, "its configuration '" + c.config + "' is not in the suite");
      const std::string cw = where + ": suite.planners[" + c.config + "]";
      const double vmax = param_of(*cit->second, "max_vel", cw), amax = param_of(*cit->second, "max_acc", cw),
                   tol = param_of(*cit->second, "feasibility_tolerance", cw),
                   end_tol = param_of(*cit->second, "endpoint_tolerance", cw);
      const auto& opt = r["optimizer"];
      const planners::trajopt::UniformBspline b = trajectory_from_json(opt["trajectory"], rw + ".trajectory");
      const Vec3 start = vec_of(opt.contains("start_used") ? opt["start_used"] : r["start"], rw + ".start");
      const Vec3 goal = vec_of(opt.contains("goal_used") ? opt["goal_used"] : r["goal"], rw + ".goal");
      // Samples no more than step_m apart: the derivative control points bound the speed.
      const double vbound = std::max(b.derivative_points(1).rowwise().norm().maxCoeff(), 1e-9);
      const double T = b.duration();
      const auto n = static_cast<std::size_t>(std::ceil(T * vbound / o.step_m)) + 1;
      for (std::size_t k = 0; k <= n; ++k) {
        const double t = T * static_cast<double>(k) / static_cast<double>(n);
        const Vec3 p = b.position(t);
        const maps::Index3 v = g.index_of(p);
        if (map.blocked(v) && c.free_inflated) {
          c.free_inflated = false;
          c.first_hit_inflated_s = t;
        }
        if ((!g.in_bounds(v) || raw.get(v)) && c.free_raw) {
          c.free_raw = false;
          c.first_hit_raw_s = t;
        }
        c.max_vel_axis = c.max_vel_axis.cwiseMax(b.velocity(t).cwiseAbs());
        c.max_acc_axis = c.max_acc_axis.cwiseMax(b.acceleration(t).cwiseAbs());
      }
      c.samples = n + 1;
      c.within_limits =
          c.max_vel_axis.maxCoeff() <= vmax * (1 + tol) && c.max_acc_axis.maxCoeff() <= amax * (1 + tol);
      c.start_offset_m = (b.position(0) - start).norm();
      c.goal_offset_m = (b.position(T) - goal).norm();
      c.endpoints_ok = c.start_offset_m <= end_tol && c.goal_offset_m <= end_tol;
      c.verified_success = c.free_inflated && c.within_limits && c.endpoints_ok;
      c.agrees = !c.compared || c.verified_success == c.recorded_success;
      out.compared += c.compared;
      out.disagreements += !c.agrees;
      out.checks.push_back(c);
    }
  }
  return out;
}

nlohmann::json verify_json(const VerifyResult& r) {
  nlohmann::json runs = nlohmann::json::array();
  std::size_t free_raw = 0;
  for (const TrajectoryCheck& c : r.checks) {
    free_raw += c.free_raw;
    runs.push_back({{"run", c.run},
                    {"world", c.world},
                    {"config", c.config},
                    {"recorded_status", c.recorded_status},
                    {"recorded_success", c.recorded_success},
                    {"compared", c.compared},
                    {"samples", c.samples},
                    {"free_inflated", c.free_inflated},
                    {"free_raw", c.free_raw},
                    {"first_hit_inflated_s", c.first_hit_inflated_s},
                    {"first_hit_raw_s", c.first_hit_raw_s},
                    {"max_vel_axis", vec3_json(c.max_vel_axis)},
                    {"max_acc_axis", vec3_json(c.max_acc_axis)},
                    {"within_limits", c.within_limits},
                    {"start_offset_m", c.start_offset_m},
                    {"goal_offset_m", c.goal_offset_m},
                    {"endpoints_ok", c.endpoints_ok},
                    {"verified_success", c.verified_success},
                    {"agrees", c.agrees}});
  }
  return {{"schema_version", 1},
          {"kind", "verify"},
          {"step_m", r.step_m},
          {"trajectories", r.checks.size()},
          {"compared", r.compared},
          {"free_raw", free_raw},
          {"disagreements", r.disagreements},
          {"runs_without_trajectory", r.runs_without_trajectory},
          {"runs", runs}};
}

}  // namespace sarbench::eval
