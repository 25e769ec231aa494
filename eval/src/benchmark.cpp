#include "sarbench/eval/benchmark.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/planners/registry.hpp"

namespace sarbench::eval {

using planners::Planner;
using planners::PlanResult;

std::uint64_t run_seed(std::uint64_t seed, int query, const std::string& label, int trial) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the label
  for (const unsigned char c : label) h = (h ^ c) * 1099511628211ULL;
  return mix_seed(mix_seed(mix_seed(seed, static_cast<std::uint64_t>(query)), h), static_cast<std::uint64_t>(trial));
}

namespace {

std::unique_ptr<Planner> make_planner(const PlannerConfig& c) {
  auto p = planners::default_registry().create(c.name);
  for (const std::string& s : c.settings)
    if (!planners::apply_setting(*p, s))
      throw UsageError("--param " + s, "the prefix names another planner than '" + c.name + "'");
  return p;
}

nlohmann::json vec(const maps::Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::vector<RunRecord> run_benchmark(const maps::CollisionMap& map, const std::vector<Query>& queries,
                                     const BenchmarkOptions& options, const ProgressFn& progress) {
  for (const PlannerConfig& c : options.planners) make_planner(c);  // validate names and settings up front
  const std::size_t np = options.planners.size(), nq = queries.size(), nt = static_cast<std::size_t>(options.trials);
  const std::size_t total = nq * np * nt;
  std::vector<RunRecord> runs(total);
  struct PlannerSet {
    std::vector<std::unique_ptr<Planner>> planners;
    std::vector<std::unique_ptr<planners::trajopt::EgoOptimizer>> egos;
  };
  auto make_ego = [&](const PlannerConfig& c) {
    auto e = std::make_unique<planners::trajopt::EgoOptimizer>();
    apply_ego_settings(*e, options.ego_settings);
    if (options.polynomial_init)
      e->params().set("segment_search", c.name, "--planners " + c.name);
    else if (!options.segment_search.empty())
      e->params().set("segment_search", options.segment_search, "--segment-search");
    return e;
  };
  if (options.ego) {
    if (!options.raw_occupied) throw UsageError("bench", "the EGO pipeline needs the raw occupancy");
    for (const PlannerConfig& c : options.planners) make_ego(c);
  }
  tbb::enumerable_thread_specific<PlannerSet> per_thread([&] {
    PlannerSet s;
    for (const PlannerConfig& c : options.planners) {
      s.planners.push_back(make_planner(c));
      if (options.ego) s.egos.push_back(make_ego(c));
    }
    return s;
  });
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(std::max(1, options.jobs)));
  tbb::parallel_for(std::size_t{0}, total, [&](std::size_t i) {
    const std::size_t q = i / (np * nt), p = (i / nt) % np, t = i % nt;
    const PlannerConfig& cfg = options.planners[p];
    RunRecord& rec = runs[i];
    rec.index = i;
    rec.query = static_cast<int>(q);
    rec.planner = cfg.label.empty() ? cfg.name : cfg.label;
    rec.trial = static_cast<int>(t);
    rec.seed = run_seed(options.seed, rec.query, rec.planner, rec.trial);
    rec.start = queries[q].start;
    rec.goal = queries[q].goal;
    rec.reference_cost = queries[q].reference_cost;
    rec.reference_rounding = queries[q].reference_rounding;
    planners::PlanningProblem prob;
    prob.map = &map;
    prob.start = queries[q].start;
    prob.goal = queries[q].goal;
    prob.snap_radius_m = options.snap_radius_m;
    prob.seed = rec.seed;
    planners::Termination term = planners::Termination::after_seconds(options.time_limit_s);
    if (options.expansion_budget >= 0) term.set_budget(options.expansion_budget);
    PlannerSet& set = per_thread.local();
    if (options.ego) {
      rec.pipeline = run_pipeline(options.polynomial_init ? nullptr : set.planners[p].get(), *set.egos[p], map,
                                  *options.raw_occupied, queries[q].start, queries[q].goal, options.time_limit_s);
      if (rec.pipeline->front) rec.result = *rec.pipeline->front;
      rec.result.status = rec.pipeline->success ? planners::PlanStatus::kSolved : planners::PlanStatus::kError;
      rec.result.message = rec.pipeline->status;
      rec.result.wall_seconds = rec.pipeline->total_s;
    } else {
      rec.result = set.planners[p]->solve(prob, term);
    }
    if (!options.save_paths) {
      rec.result.voxels.clear();
      rec.result.voxels.shrink_to_fit();
      rec.result.trajectory.clear();
      rec.result.trajectory.shrink_to_fit();
      rec.result.waypoints.clear();
      rec.result.waypoints.shrink_to_fit();
    }
    const std::size_t d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(d, total);
    }
  });
  return runs;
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
        {"peak_memory_bytes", r.counters.peak_memory_bytes}}},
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
      for (const auto& s : r.trajectory) tr.push_back({{"t", s.t}, {"p", vec(s.p)}, {"v", vec(s.v)}, {"a", vec(s.a)}});
      j["trajectory"] = tr;
    }
  }
  return j;
}

nlohmann::json planner_configs_json(const BenchmarkOptions& options) {
  nlohmann::json out = nlohmann::json::array();
  for (const PlannerConfig& c : options.planners) {
    const auto p = make_planner(c);
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : p->params().values()) params[k] = v;
    out.push_back({{"label", c.label.empty() ? c.name : c.label},
                   {"planner", c.name},
                   {"optimal", p->optimal_with_current_params()},
                   {"params", params}});
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json benchmark_results_json(const std::vector<RunRecord>& runs, const BenchmarkOptions& options,
                                      const std::string& ratio_baseline) {
  nlohmann::json jr = nlohmann::json::array();
  for (const RunRecord& r : runs) {
    nlohmann::json j = {{"run", r.index},  {"query", r.query}, {"planner", r.planner},
                        {"trial", r.trial}, {"seed", r.seed},   {"start", vec(r.start)},
                        {"goal", vec(r.goal)}};
    j.update(plan_result_json(r.result, options.save_paths));
    if (r.pipeline) {
      j["status"] = r.pipeline->status;
      j["optimizer"] = pipeline_json(*r.pipeline, 0.0);
    }
    if (r.reference_cost) {
      j["reference_cost"] = *r.reference_cost;
      if (r.result.solved()) {
        const double gap = (r.result.cost - *r.reference_cost) / std::max(*r.reference_cost, 1e-300);
        j["relative_gap"] = gap;
        j["matches_reference"] =
            matches_reference(r.result.cost, *r.reference_cost, r.reference_rounding, options.optimal_tolerance);
      }
    }
    jr.push_back(j);
  }
  // Summaries per configuration, in configuration order.
  nlohmann::json summary = nlohmann::json::array();
  std::map<std::string, std::map<int, const RunRecord*>> by_label;  // label -> query -> first trial
  for (const PlannerConfig& c : options.planners) {
    const std::string label = c.label.empty() ? c.name : c.label;
    std::vector<double> times, exps, solved_times;
    std::int64_t n = 0, solved = 0, with_ref = 0, matched = 0, peak_memory = 0;
    std::map<std::string, std::int64_t> statuses;
    for (const RunRecord& r : runs) {
      if (r.planner != label) continue;
      ++n;
      ++statuses[planners::to_string(r.result.status)];
      if (r.trial == 0) by_label[label][r.query] = &r;
      times.push_back(r.result.wall_seconds);
      exps.push_back(static_cast<double>(r.result.counters.expansions));
      peak_memory = std::max(peak_memory, r.result.counters.peak_memory_bytes);
      if (r.result.solved()) {
        ++solved;
        solved_times.push_back(r.result.wall_seconds);
      }
      if (r.reference_cost) {
        ++with_ref;
        if (r.result.solved() &&
            matches_reference(r.result.cost, *r.reference_cost, r.reference_rounding, options.optimal_tolerance))
          ++matched;
      }
    }
    double mean_t = 0;
    for (const double t : times) mean_t += t;
    nlohmann::json s = {{"planner", label},
                        {"runs", n},
                        {"solved", solved},
                        {"success_rate", n ? double(solved) / double(n) : 0.0},
                        {"statuses", statuses},
                        {"time_s", {{"median", quantile(times, 0.5)}, {"p95", quantile(times, 0.95)}, {"mean", n ? mean_t / n : 0.0}}},
                        {"expansions", {{"median", quantile(exps, 0.5)}, {"p95", quantile(exps, 0.95)}}}};
    double total_exp = 0, total_t = 0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      total_exp += exps[k];
      total_t += times[k];
    }
    s["expansions_per_second"] = total_t > 0 ? total_exp / total_t : 0.0;
    if (options.ego) {
      std::vector<double> opt_t, tot_t, dur, speed, rebounds, evals, front_t;
      std::int64_t free_full = 0, free_23 = 0, ran = 0, refined = 0;
      std::map<std::string, std::int64_t> st;
      for (const RunRecord& r : runs) {
        if (r.planner != label || !r.pipeline) continue;
        const PipelineResult& pr = *r.pipeline;
        ++st[pr.status];
        if (pr.front) front_t.push_back(pr.front_s);
        if (!pr.ran_optimizer) continue;
        ++ran;
        opt_t.push_back(pr.ego.stats.total_s);
        tot_t.push_back(pr.total_s);
        rebounds.push_back(pr.ego.stats.rebounds);
        evals.push_back(static_cast<double>(pr.ego.stats.evaluations));
        refined += pr.ego.stats.refined;
        if (pr.ego.ok()) {
          free_full += pr.metrics.collision_free_full;
          free_23 += pr.metrics.collision_free_two_thirds;
        }
        if (pr.success) {
          dur.push_back(pr.metrics.duration_s);
          speed.push_back(pr.metrics.mean_speed_mps);
        }
      }
      s["statuses"] = st;
      s["optimizer"] = {{"runs", ran},
                        {"time_s", {{"median", quantile(opt_t, 0.5)}, {"p95", quantile(opt_t, 0.95)}}},
                        {"plan_time_s", {{"median", quantile(tot_t, 0.5)}, {"p95", quantile(tot_t, 0.95)}}},
                        {"front_end_time_s_median", quantile(front_t, 0.5)},
                        {"collision_free_full", free_full},
                        {"collision_free_first_two_thirds", free_23},
                        {"refined", refined},
                        {"rebounds_median", quantile(rebounds, 0.5)},
                        {"evaluations_median", quantile(evals, 0.5)},
                        {"duration_s_median", quantile(dur, 0.5)},
                        {"mean_speed_mps_median", quantile(speed, 0.5)}};
    }
    s["peak_memory_bytes_max"] = peak_memory;
    if (with_ref) s["matched_reference"] = double(matched) / double(with_ref);
    summary.push_back(s);
  }
  // Ratios to the baseline configuration, matched by query (runs solved by both).
  nlohmann::json ratios = nlohmann::json::array();
  if (by_label.count(ratio_baseline)) {
    const auto& base = by_label[ratio_baseline];
    for (const auto& [label, per_query] : by_label) {
      if (label == ratio_baseline) continue;
      std::vector<double> re, rt, rl;
      double log_e = 0, log_t = 0;
      for (const auto& [q, rec] : per_query) {
        const auto it = base.find(q);
        if (it == base.end() || !rec->result.solved() || !it->second->result.solved()) continue;
        const double e = double(std::max<std::int64_t>(1, rec->result.counters.expansions)) /
                         double(std::max<std::int64_t>(1, it->second->result.counters.expansions));
        const double t = rec->result.wall_seconds / std::max(1e-12, it->second->result.wall_seconds);
        re.push_back(e);
        rt.push_back(t);
        if (it->second->result.length_m > 0) rl.push_back(rec->result.length_m / it->second->result.length_m);
        log_e += std::log(e);
        log_t += std::log(t);
      }
      if (re.empty()) continue;
      const double m = static_cast<double>(re.size());
      ratios.push_back({{"planner", label},
                        {"baseline", ratio_baseline},
                        {"queries", re.size()},
                        {"expansions_ratio", {{"median", quantile(re, 0.5)}, {"geometric_mean", std::exp(log_e / m)}}},
                        {"time_ratio", {{"median", quantile(rt, 0.5)}, {"geometric_mean", std::exp(log_t / m)}}},
                        {"length_ratio", {{"median", quantile(rl, 0.5)}, {"p95", quantile(rl, 0.95)}}}});
    }
  }
  return {{"runs", jr}, {"summary", summary}, {"ratios", ratios}};
}

}  // namespace sarbench::eval
