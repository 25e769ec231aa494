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
    for (const nlohmann::json* rp : it->second) {
      const nlohmann::json& r = *rp;
      TrajectoryCheck c;
      c.run = r.value("run", std::size_t{0});
      const std::string rw = where + ": run " + std::to_string(c.run);
      c.world = spec.name;
      c.config = r.value("config", "");
      c.recorded_status = r.value("status", "");
      c.recorded_success = r.value("success", false);
      // The optimizer's successes, verified or rejected by the verifier.
      c.compared =
          c.recorded_status == planners::trajopt::to_string(planners::trajopt::EgoStatus::kSuccess) ||
          kRejections.find(c.recorded_status).has_value();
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
      planners::trajopt::VerificationLimits limits;
      limits.max_vel = vmax;
      limits.max_acc = amax;
      limits.feasibility_tolerance = tol;
      limits.endpoint_tolerance_m = end_tol;
      c.dense = planners::trajopt::check_dense(b, map, raw, limits, o.step_m, start, goal);
      c.verified_success = c.dense.success();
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
    free_raw += c.dense.free_raw;
    runs.push_back({{"run", c.run},
                    {"world", c.world},
                    {"config", c.config},
                    {"recorded_status", c.recorded_status},
                    {"recorded_success", c.recorded_success},
                    {"compared", c.compared},
                    {"samples", c.dense.samples},
                    {"free_inflated", c.dense.free_inflated},
                    {"free_raw", c.dense.free_raw},
                    {"first_hit_inflated_s", c.dense.first_hit_inflated_s},
                    {"first_hit_raw_s", c.dense.first_hit_raw_s},
                    {"max_vel_axis", vec3_json(c.dense.max_vel_axis)},
                    {"max_acc_axis", vec3_json(c.dense.max_acc_axis)},
                    {"within_limits", c.dense.within_limits},
                    {"start_offset_m", c.dense.start_offset_m},
                    {"goal_offset_m", c.dense.goal_offset_m},
                    {"endpoints_ok", c.dense.endpoints_ok},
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
