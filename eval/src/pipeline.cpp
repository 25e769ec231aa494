#include "sarbench/eval/pipeline.hpp"

#include <chrono>

#include "sarbench/core/error.hpp"
#include "sarbench/eval/benchmark.hpp"

namespace sarbench::eval {

using planners::trajopt::EgoProblem;
using planners::trajopt::EgoStatus;

PipelineResult run_pipeline(planners::Planner* front, planners::trajopt::EgoOptimizer& ego,
                            const planners::PlanningProblem& problem, const maps::BitGrid& raw,
                            const planners::Termination& term, double verify_dt_s) {
  const auto t0 = std::chrono::steady_clock::now();
  PipelineResult out;
  out.polynomial_init = front == nullptr;
  out.start_used = problem.start;
  out.goal_used = problem.goal;
  const maps::CollisionMap& map = *problem.map;
  EgoProblem prob;
  prob.map = &map;
  prob.start = problem.start;
  prob.goal = problem.goal;
  auto fail_front = [&](const std::string& message) {
    out.ego.status = EgoStatus::kFrontEndFailed;
    out.ego.message = message;
    out.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (front) {
    // The whole problem reaches the front end: seed, snap radius, and the termination with its budget.
    out.front = front->solve(problem, term);
    out.front_s = out.front->wall_seconds;
    if (!out.front->solved()) return fail_front(out.front->message);
    // A snapped endpoint is where the plan starts or ends (the front end's result says it moved); otherwise
    // the query's own point (a grid front end's start_used is its voxel's centre).
    if (out.front->start_snapped) prob.start = out.front->start_used;
    if (out.front->goal_snapped) prob.goal = out.front->goal_used;
    if (!out.front->trajectory.empty()) {
      prob.guide_trajectory = out.front->trajectory;
    } else {
      prob.guide = out.front->waypoints;
      prob.guide.front() = prob.start;  // grid paths join voxel centres: keep the exact endpoints
      prob.guide.back() = prob.goal;
    }
  } else if (problem.snap_radius_m > 0) {
    planners::PlanResult ends;
    if (!planners::resolve_endpoints(problem, ends)) return fail_front(ends.message);
    if (ends.start_snapped) prob.start = ends.start_used;
    if (ends.goal_snapped) prob.goal = ends.goal_used;
    out.start_snapped = ends.start_snapped;
    out.goal_snapped = ends.goal_snapped;
  }
  out.start_used = prob.start;
  out.goal_used = prob.goal;
  out.ran_optimizer = true;
  out.ego = ego.optimize(prob, term);
  out.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto tv = std::chrono::steady_clock::now();
  if (out.ego.trajectory.size() >= 4) {
    out.metrics = planners::trajopt::evaluate_trajectory(
        out.ego.trajectory, map, raw, planners::trajopt::verification_limits(ego.options()), verify_dt_s,
        prob.start, prob.goal);
    if (out.ego.ok()) {
      if (!out.metrics.collision_free_full)
        out.rejection = Rejection::kCollides;
      else if (!out.metrics.feasible)
        out.rejection = Rejection::kInfeasible;
      else if (!out.metrics.endpoints_exact)
        out.rejection = Rejection::kEndpointOffset;
      out.success = out.metrics.collision_free_full && out.metrics.feasible && out.metrics.endpoints_exact;
    }
  }
  out.verification_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
  return out;
}

void apply_ego_settings(planners::trajopt::EgoOptimizer& ego, const std::vector<std::string>& settings) {
  for (const std::string& s : settings) {
    if (s.rfind("ego.", 0) != 0) continue;
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw UsageError("--param " + s, "expected ego.name=value");
    ego.params().set(s.substr(4, eq - 4), s.substr(eq + 1), "--param " + s);
  }
}

nlohmann::json vec3_json(const maps::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json trajectory_json(const planners::trajopt::UniformBspline& b) {
  nlohmann::json cps = nlohmann::json::array();
  for (int i = 0; i < b.size(); ++i) cps.push_back(vec3_json(b.control_points().row(i).transpose()));
  return {{"degree", 3}, {"knot_span_s", b.dt()}, {"duration_s", b.duration()}, {"control_points", cps}};
}

planners::trajopt::UniformBspline trajectory_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || j.value("degree", 0) != 3 || !j.contains("knot_span_s") ||
      !j["knot_span_s"].is_number() || !(j["knot_span_s"].get<double>() > 0) ||
      !j.contains("control_points") || !j["control_points"].is_array() || j["control_points"].size() < 4)
    throw InputError(
        where, "expected a trajectory {degree 3, knot_span_s > 0, control_points: 4 or more [x, y, z]}");
  const auto& cps = j["control_points"];
  planners::trajopt::ControlPoints q(static_cast<Eigen::Index>(cps.size()), 3);
  for (std::size_t i = 0; i < cps.size(); ++i) {
    if (!cps[i].is_array() || cps[i].size() != 3)
      throw InputError(where + ".control_points[" + std::to_string(i) + "]", "expected [x, y, z]");
    for (int k = 0; k < 3; ++k) {
      if (!cps[i][static_cast<std::size_t>(k)].is_number())
        throw InputError(where + ".control_points[" + std::to_string(i) + "]", "expected numbers");
      q(static_cast<Eigen::Index>(i), k) = cps[i][static_cast<std::size_t>(k)].get<double>();
    }
  }
  return planners::trajopt::UniformBspline(std::move(q), j["knot_span_s"].get<double>());
}

nlohmann::json pipeline_json(const PipelineResult& r, double rate, bool with_trajectory) {
  const auto& st = r.ego.stats;
  const auto& m = r.metrics;
  nlohmann::json j = {
      {"status", r.status()},
      {"success", r.success},
      {"message", r.ego.message},
      {"init", r.polynomial_init ? "polynomial" : "frontend"},
      {"start_used", vec3_json(r.start_used)},
      {"goal_used", vec3_json(r.goal_used)},
      {"times_s",
       {{"front_end", r.front_s},
        {"init", st.init_s},
        {"rebound", st.rebound_s},
        {"refine", st.refine_s},
        {"optimizer", st.total_s},
        {"segment_search", st.segment_search_s},
        {"total", r.total_s},
        {"verification", r.verification_s}}},
      {"counters",
       {{"iterations", st.iterations},
        {"evaluations", st.evaluations},
        {"rebounds", st.rebounds},
        {"restarts", st.restarts},
        {"refined", st.refined},
        {"refine_retries", st.refine_retries},
        {"stretch_fallback", st.stretch_fallback},
        {"path_fallback", st.path_fallback},
        {"segment_searches", st.segment_searches},
        {"segment_expansions", st.segment_expansions},
        {"control_points", st.control_points}}},
      {"final_costs",
       {{"smoothness", st.final_smoothness},
        {"collision", st.final_collision},
        {"feasibility", st.final_feasibility},
        {"fitness", st.final_fitness}}},
  };
  if (r.front) j["front_end"] = plan_result_json(*r.front, rate > 0);  // the path too, with the trajectory
  if (r.ran_optimizer && r.ego.trajectory.size() >= 4) {
    j["metrics"] = {{"duration_s", m.duration_s},
                    {"length_m", m.length_m},
                    {"mean_speed_mps", m.mean_speed_mps},
                    {"max_speed_mps", m.max_speed},
                    {"max_acc_mps2", m.max_acc},
                    {"max_jerk_mps3", m.max_jerk},
                    {"max_vel_axis", vec3_json(m.max_vel_axis)},
                    {"max_acc_axis", vec3_json(m.max_acc_axis)},
                    {"max_jerk_axis", vec3_json(m.max_jerk_axis)},
                    {"integrated_squared_jerk", m.integrated_squared_jerk},
                    {"min_clearance_m", m.min_clearance_m},
                    {"start_offset_m", m.start_offset_m},
                    {"goal_offset_m", m.goal_offset_m},
                    {"endpoints_exact", m.endpoints_exact},
                    {"collision_free_full", m.collision_free_full},
                    {"collision_free_first_two_thirds", m.collision_free_two_thirds},
                    {"feasible", m.feasible}};
  }
  if ((rate > 0 || with_trajectory) && r.ego.trajectory.size() >= 4) {
    const auto& b = r.ego.trajectory;
    j["trajectory"] = trajectory_json(b);
    if (rate > 0) {
      nlohmann::json samples = nlohmann::json::array();
      const double T = b.duration();
      for (double t = 0; t <= T + 1e-12; t += 1.0 / rate)
        samples.push_back({{"t", t},
                           {"p", vec3_json(b.position(t))},
                           {"v", vec3_json(b.velocity(t))},
                           {"a", vec3_json(b.acceleration(t))},
                           {"j", vec3_json(b.jerk(t))}});
      j["trajectory"]["samples"] = samples;
    }
  }
  return j;
}

}  // namespace sarbench::eval
