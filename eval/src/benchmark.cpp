#include "sarbench/eval/benchmark.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::eval {

using planners::Planner;
using planners::PlanResult;

namespace {

nlohmann::json vec(const maps::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// One problem and one termination for a run, with or without the optimizer: the run's seed, the suite's
// snap radius, time limit and expansion budget.
planners::PlanningProblem run_problem(const WorldRuns& w, const Query& q, std::uint64_t seed) {
  planners::PlanningProblem prob;
  prob.map = w.map;
  prob.start = q.start;
  prob.goal = q.goal;
  prob.snap_radius_m = w.options.snap_radius_m;
  prob.seed = seed;
  return prob;
}
planners::Termination run_termination(const WorldRuns& w, const PlannerConfig& c) {
  planners::Termination term = planners::Termination::after_seconds(w.options.time_limit_s);
  const std::int64_t budget = c.expansion_budget >= 0 ? c.expansion_budget : w.options.expansion_budget;
  if (budget >= 0) term.set_budget(budget);
  return term;
}

}  // namespace

std::unique_ptr<Planner> make_planner(const PlannerConfig& c) {
  auto p = c.planner_registry().create(c.name);
  // A sampling front end flies missions with its path simplified unless the configuration says otherwise:
  // raw RRT paths wander metres off the line, and the replanning vehicle chased them past the goal until it
  // was stuck. Set here, on the one construction path, so that the recorded parameters are the ones flown.
  if (c.mission() && p->spec().sampling && p->params().has("simplify")) {
    const std::string key = c.name + ".simplify=";
    if (std::none_of(c.settings.begin(), c.settings.end(),
                     [&](const std::string& s) { return s.rfind(key, 0) == 0; }))
      planners::apply_setting(*p, key + "true");
  }
  for (const std::string& s : c.settings)
    if (!planners::apply_setting(*p, s))
      throw UsageError(c.label + ": " + s, "the prefix names another planner than '" + c.name + "'");
  return p;
}

std::unique_ptr<planners::trajopt::EgoOptimizer> make_ego(const PlannerConfig& c) {
  auto e = std::make_unique<planners::trajopt::EgoOptimizer>(c.planner_registry());
  apply_ego_settings(*e, c.ego_settings);
  if (c.polynomial()) {
    // The configuration's planner is the segment search, with its parameters.
    if (!c.segment_search.empty() && c.segment_search != c.name)
      throw UsageError(c.label + ": segment_search", "with init polynomial the planner ('" + c.name +
                                                         "') is the segment search, not '" +
                                                         c.segment_search + "'");
    e->params().set("segment_search", c.name,
                    c.label + ": planner (the segment search with init polynomial)");
    for (const std::string& s : c.settings) planners::apply_setting(e->segment_search_planner(), s);
  } else if (!c.segment_search.empty()) {
    e->params().set("segment_search", c.segment_search, c.label + ": segment_search");
  }
  return e;
}

void validate_config(const PlannerConfig& c) {
  if (c.mission() && !c.ego()) throw UsageError(c.label + ": mode", "missions need optimizer ego");
  if (!c.ego() && (!c.ego_settings.empty() || !c.segment_search.empty() || c.polynomial()))
    throw UsageError(c.label, "optimizer settings (ego.*, segment_search, init) need optimizer ego");
  make_planner(c);
  if (c.ego()) make_ego(c);
}

nlohmann::json config_json(const PlannerConfig& c) {
  const auto p = make_planner(c);
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : p->params().values()) params[k] = v;
  nlohmann::json j = {
      {"label", c.label}, {"planner", c.name},         {"optimal", p->optimal_with_current_params()},
      {"params", params}, {"mode", to_string(c.mode)}, {"optimizer", nullptr}};
  if (c.expansion_budget >= 0) j["expansion_budget"] = c.expansion_budget;
  if (c.ego()) {
    const auto e = make_ego(c);
    nlohmann::json ep = nlohmann::json::object();
    for (const auto& [k, v] : e->params().values()) ep[k] = v;
    nlohmann::json sp = nlohmann::json::object();
    for (const auto& [k, v] : e->segment_search_planner().params().values()) sp[k] = v;
    j["optimizer"] = {
        {"name", "ego"}, {"init", to_string(c.init)}, {"params", ep}, {"segment_search_params", sp}};
  }
  return j;
}

std::uint64_t run_seed(std::uint64_t suite_seed, const std::string& world, int query,
                       const std::string& label, int trial) {
  std::uint64_t s = mix_seed(suite_seed, fnv1a(world));
  s = mix_seed(s, static_cast<std::uint64_t>(query));
  s = mix_seed(s, fnv1a(label));
  return mix_seed(s, static_cast<std::uint64_t>(trial));
}

bool matches_reference(double cost, double reference, double rounding, double relative) {
  return std::abs(cost - reference) <= std::max(relative * std::abs(reference), rounding);
}

nlohmann::json plan_result_json(const PlanResult& r, bool with_path) {
  nlohmann::json j = {
      {"status", planners::to_string(r.status)},
      {"message", r.message},
      {"cost", r.solved() ? nlohmann::json(r.cost) : nlohmann::json(nullptr)},
      {"length_m", r.solved() ? nlohmann::json(r.length_m) : nlohmann::json(nullptr)},
      {"wall_seconds", r.wall_seconds},
      {"counters",
       {{"expansions", r.counters.expansions},
        {"generated", r.counters.generated},
        {"reexpansions", r.counters.reexpansions},
        {"peak_open", r.counters.peak_open},
        {"peak_memory_bytes", r.counters.peak_memory_bytes},
        {"iterations", r.counters.iterations}}},
      {"start_used", vec(r.start_used)},
      {"goal_used", vec(r.goal_used)},
      {"start_snapped", r.start_snapped},
      {"goal_snapped", r.goal_snapped},
  };
  if (r.trajectory_duration_s > 0) j["trajectory_duration_s"] = r.trajectory_duration_s;
  if (r.raw_length_m > 0) {
    j["raw_length_m"] = r.raw_length_m;
    j["simplify_seconds"] = r.simplify_seconds;
  }
  if (with_path) {
    nlohmann::json wp = nlohmann::json::array();
    for (const auto& p : r.waypoints) wp.push_back(vec(p));
    j["waypoints"] = wp;
    if (!r.voxels.empty()) {
      nlohmann::json vx = nlohmann::json::array();
      for (const auto& v : r.voxels) vx.push_back({v.x(), v.y(), v.z()});
      j["voxels"] = vx;
    }
    if (!r.trajectory.empty()) {
      nlohmann::json tr = nlohmann::json::array();
      for (const auto& s : r.trajectory)
        tr.push_back({{"t", s.t}, {"p", vec(s.p)}, {"v", vec(s.v)}, {"a", vec(s.a)}});
      j["trajectory"] = tr;
    }
  }
  return j;
}

namespace {

// A mission from the query's start to its goal: the record's status, success, message and metrics.
void fly_mission(const WorldRuns& w, const PlannerConfig& cfg, const Query& q, std::uint64_t seed,
                 Planner& planner, planners::trajopt::EgoOptimizer& ego, nlohmann::json& rec) {
  sim::MissionOptions mo = *w.mission;
  mo.seed = seed;
  mo.inflate_m = w.inflate_m;
  const sim::MissionResult mr =
      sim::run_mission(*w.truth, q.start, q.goal, cfg.polynomial() ? nullptr : &planner, ego, mo);
  rec["status"] = to_string(mr.status);
  rec["success"] = mr.status == sim::MissionStatus::kReached;
  rec["message"] = mr.message;
  nlohmann::json metrics = mr.metrics;
  metrics["time_s"] = mr.metrics["simulation_wall_seconds"];
  rec["metrics"] = metrics;
}

// The optimizer's counters and, for a trajectory, its verified figures and the paper's mission times.
void optimizer_metrics(const PipelineResult& pr, double vmax, nlohmann::json& metrics) {
  const auto& st = pr.ego.stats;
  metrics["optimizer_time_s"] = st.total_s;
  metrics["verification_time_s"] = pr.verification_s;
  metrics["iterations"] = st.iterations;
  metrics["evaluations"] = st.evaluations;
  metrics["rebounds"] = st.rebounds;
  metrics["restarts"] = st.restarts;
  metrics["segment_expansions"] = st.segment_expansions;
  if (pr.ego.trajectory.size() < 4) return;
  const auto& m = pr.metrics;
  metrics["duration_s"] = m.duration_s;
  metrics["trajectory_length_m"] = m.length_m;
  metrics["mean_speed_mps"] = m.mean_speed_mps;
  metrics["max_speed_mps"] = m.max_speed;
  metrics["max_acc_mps2"] = m.max_acc;
  metrics["integrated_squared_jerk"] = m.integrated_squared_jerk;
  metrics["min_clearance_m"] = m.min_clearance_m;
  // Mission figures of the paper's Table II (mission-reference.md): the vehicle waits for the first plan,
  // then flies the trajectory; the kinematic time counts the flight as L / v_max.
  metrics["mission_time_s"] = pr.total_s + m.duration_s;
  metrics["kinematic_mission_time_s"] = pr.total_s + m.length_m / vmax;
}

// The front end's result, counters and cost, and its gap to the query's reference cost.
void front_end_record(const WorldRuns& w, const Query& q, PlanResult front, nlohmann::json& rec,
                      nlohmann::json& metrics) {
  if (!w.options.save_paths) {
    front.voxels.clear();
    front.trajectory.clear();
    front.waypoints.clear();
  }
  rec["result"] = plan_result_json(front, w.options.save_paths);
  metrics["expansions"] = front.counters.expansions;
  metrics["generated"] = front.counters.generated;
  metrics["reexpansions"] = front.counters.reexpansions;
  metrics["peak_open"] = front.counters.peak_open;
  metrics["peak_memory_bytes"] = front.counters.peak_memory_bytes;
  if (front.solved()) {
    metrics["cost"] = front.cost;
    metrics["length_m"] = front.length_m;
    if (front.trajectory_duration_s > 0) metrics["front_end_duration_s"] = front.trajectory_duration_s;
  }
  if (q.reference_cost) {
    rec["reference_cost"] = *q.reference_cost;
    if (front.solved()) {
      metrics["relative_gap"] = (front.cost - *q.reference_cost) / std::max(*q.reference_cost, 1e-300);
      rec["matches_reference"] =
          matches_reference(front.cost, *q.reference_cost, q.reference_rounding, w.options.optimal_tolerance);
    }
  }
}

}  // namespace

nlohmann::json run_one(const WorldRuns& w, const RunKey& key, Planner& planner,
                       planners::trajopt::EgoOptimizer* ego) {
  const PlannerConfig& cfg = (*w.configs)[static_cast<std::size_t>(key.config)];
  const Query& q = (*w.queries)[static_cast<std::size_t>(key.query)];
  const std::uint64_t seed = run_seed(w.suite_seed, w.world, key.query, cfg.label, key.trial);
  nlohmann::json rec = {{"run", key.index},    {"world", w.world},      {"query", key.query},
                        {"config", cfg.label}, {"planner", cfg.name},   {"trial", key.trial},
                        {"seed", seed},        {"start", vec(q.start)}, {"goal", vec(q.goal)}};
  if (cfg.mission()) {
    fly_mission(w, cfg, q, seed, planner, *ego, rec);
    return rec;
  }
  nlohmann::json metrics = nlohmann::json::object();
  std::optional<PlanResult> front;
  if (ego) {
    const PipelineResult pr = run_pipeline(cfg.polynomial() ? nullptr : &planner, *ego,
                                           run_problem(w, q, seed), *w.raw_occupied, run_termination(w, cfg));
    front = pr.front;
    rec["status"] = pr.status();
    rec["success"] = pr.success;
    rec["message"] = pr.ego.message;
    rec["optimizer"] = pipeline_json(pr, 0.0, w.options.save_trajectories);
    metrics["time_s"] = pr.total_s;
    metrics["plan_time_s"] = pr.total_s;
    if (front) metrics["front_end_time_s"] = pr.front_s;
    if (pr.ran_optimizer) optimizer_metrics(pr, ego->options().max_vel, metrics);
  } else {
    front = planner.solve(run_problem(w, q, seed), run_termination(w, cfg));
    rec["status"] = planners::to_string(front->status);
    rec["success"] = front->solved();
    rec["message"] = front->message;
    metrics["time_s"] = front->wall_seconds;
    metrics["front_end_time_s"] = front->wall_seconds;
  }
  if (front) front_end_record(w, q, std::move(*front), rec, metrics);
  rec["metrics"] = metrics;
  return rec;
}

std::size_t run_world(const WorldRuns& w, const std::vector<RunKey>& keys, int jobs,
                      const std::function<void(nlohmann::json&&)>& done, const std::atomic<bool>* stop) {
  const std::vector<PlannerConfig>& configs = *w.configs;
  for (const PlannerConfig& c : configs) validate_config(c);
  if (std::any_of(configs.begin(), configs.end(), [](const PlannerConfig& c) { return c.ego(); }) &&
      !w.raw_occupied)
    throw UsageError("bench", "the EGO pipeline needs the raw occupancy");
  struct PlannerSet {
    std::vector<std::unique_ptr<Planner>> planners;
    std::vector<std::unique_ptr<planners::trajopt::EgoOptimizer>> egos;
  };
  tbb::enumerable_thread_specific<PlannerSet> per_thread([&] {
    PlannerSet s;
    for (const PlannerConfig& c : configs) {
      s.planners.push_back(make_planner(c));
      s.egos.push_back(c.ego() ? make_ego(c) : nullptr);
    }
    return s;
  });
  // Runs of planners that fork (OMPL's isolation) go last: after a fork this process's pages are
  // copy-on-write and its next writes fault, which would land in the timings of the runs that follow (as
  // measured on the optimizer's first writes after a fork: results/measurements/ego.md). Results are recorded
  // by run index, so only timings depend on the order.
  std::vector<char> forks(configs.size());
  for (std::size_t c = 0; c < configs.size(); ++c) forks[c] = per_thread.local().planners[c]->forks_per_run();
  std::vector<RunKey> order = keys;
  std::stable_partition(order.begin(), order.end(),
                        [&](const RunKey& k) { return !forks[static_cast<std::size_t>(k.config)]; });
  std::mutex mutex;
  std::size_t count = 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(std::max(1, jobs)));
  // One run per task (grain 1): runs take from microseconds to seconds.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, order.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          if (stop && stop->load()) return;
          PlannerSet& set = per_thread.local();
          const auto c = static_cast<std::size_t>(order[i].config);
          nlohmann::json rec = run_one(w, order[i], *set.planners[c], set.egos[c].get());
          std::lock_guard<std::mutex> lock(mutex);
          ++count;
          done(std::move(rec));
        }
      },
      tbb::simple_partitioner());
  return count;
}

}  // namespace sarbench::eval
